//! libFuzzer target: [`planscope_fuzz::ompl_cfg`] (`cargo fuzz run ompl_cfg --features libfuzzer`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| planscope_fuzz::ompl_cfg(data));
