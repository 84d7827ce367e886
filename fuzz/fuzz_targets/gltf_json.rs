#![no_main]
//! cargo fuzz target `gltf_json`: see `fuzz/targets.rs`.

#[path = "../targets.rs"]
mod targets;

libfuzzer_sys::fuzz_target!(|data: &[u8]| targets::gltf_json(data));
