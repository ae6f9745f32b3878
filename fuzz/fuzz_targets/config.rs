//! libFuzzer target: [`planscope_fuzz::config`] (`cargo fuzz run config --features libfuzzer`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| planscope_fuzz::config(data));
