//! Marks the tests that need the shared model data as ignored where it is missing (outside CI).

#[path = "build-support/model_tests.rs"]
mod model_tests;

fn main() {
    model_tests::declare(".");
}
