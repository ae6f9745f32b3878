//! libFuzzer target: [`planscope_fuzz::problem_toml`] (`cargo fuzz run problem_toml --features libfuzzer`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| planscope_fuzz::problem_toml(data));
