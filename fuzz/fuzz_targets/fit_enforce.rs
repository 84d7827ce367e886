#![no_main]
//! cargo fuzz target `fit_enforce`: see `fuzz/targets.rs`.

#[path = "../targets.rs"]
mod targets;

libfuzzer_sys::fuzz_target!(|data: &[u8]| targets::fit_enforce(data));
