//! Fuzz target `model`: see `checks::model`.
//!
//! The detector catches a panic inside tflitec (it unwraps tensor names as UTF-8) and refuses the
//! model; libFuzzer's panic hook would abort on it first, so this target restores the default
//! hook. A panic that escapes still aborts, through libfuzzer-sys's own catch. The detector
//! silences stderr while a runtime loads a model, so a crash there shows no report: run the
//! artifact under gdb for its stack.
#![no_main]

#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(
    init: {
        let _ = std::panic::take_hook();
    },
    |data: &[u8]| checks::model(data)
);
