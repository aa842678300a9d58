//! Compiles the C++ exception barrier for LiteRT calls (`src/litert/barrier.cpp`), and stops the
//! build with how to fetch LiteRT when its library is not in the folder litert-sys links it from
//! (`LITERT_LIB_DIR`, set in `.cargo/config.toml`), before the linker fails on it; marks the
//! tests that need the shared model data as ignored where it is missing (outside CI).

use std::path::Path;

#[path = "../../build-support/model_tests.rs"]
mod model_tests;

fn main() {
    model_tests::declare("../..");
    println!("cargo:rerun-if-changed=src/litert/barrier.cpp");
    cc::Build::new()
        .cpp(true)
        .file("src/litert/barrier.cpp")
        .compile("vswarm_litert_barrier");
    println!("cargo:rerun-if-env-changed=LITERT_LIB_DIR");
    let Some(dir) = std::env::var_os("LITERT_LIB_DIR") else {
        return;
    };
    let library = Path::new(&dir).join("libLiteRt.so");
    println!("cargo:rerun-if-changed={}", library.display());
    if !library.is_file() {
        println!(
            "cargo::error={} is missing: run scripts/fetch-litert (LiteRT 2.1.4 from PyPI) before \
             building",
            library.display()
        );
    }
}
