//! libFuzzer target: [`planscope_fuzz::mesh`] (`cargo fuzz run mesh --features libfuzzer`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| planscope_fuzz::mesh(data));
