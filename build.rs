//! Marks the tests that need the shared model data as ignored where it is missing (outside CI),
//! and records the commit the binary is built from.

#[path = "build-support/model_tests.rs"]
mod model_tests;

#[path = "build-support/commit.rs"]
mod commit;

fn main() {
    model_tests::declare(".");
    let root = std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default();
    commit::declare(std::path::Path::new(&root));
}
