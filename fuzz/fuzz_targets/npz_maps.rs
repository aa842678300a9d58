//! Fuzz target `npz_maps`: see `checks::npz_maps`.
#![no_main]

#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::npz_maps(data));
