//! Fuzz target `toml_files`: see `checks::toml_files`.
#![no_main]

#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::toml_files(data));
