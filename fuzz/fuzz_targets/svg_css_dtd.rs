#![no_main]
//! cargo fuzz target `svg_css_dtd`: see `fuzz/targets.rs`.

#[path = "../targets.rs"]
mod targets;

libfuzzer_sys::fuzz_target!(|data: &[u8]| targets::svg_css_dtd(data));
