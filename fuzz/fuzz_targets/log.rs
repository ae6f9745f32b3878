//! libFuzzer target: [`planscope_fuzz::log`] (`cargo fuzz run log --features libfuzzer`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| planscope_fuzz::log(data));
