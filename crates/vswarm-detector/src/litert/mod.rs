//! The LiteRT 2.1.4 runtime: `libLiteRt.so` opened at run time through litert-sys's C API.

mod api;
mod engine;
mod library;
mod probe;

pub(crate) use engine::LitertEngine;
pub use library::LIBRARY_VARIABLE;
