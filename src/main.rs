//! The `vswarm-twin` command: a thin layer over the workspace's library crates.
//!
//! Each subcommand lives in `commands/` with its options; `cli.rs` lists the subcommands and
//! `values.rs` holds the rules option values are parsed by. A command line clap cannot parse is
//! answered as `parse_errors.rs` says; every other error prints as one line on stderr. Bad input
//! exits with code 2, failures while running with code 1.

mod cli;
mod commands;
mod error;
mod parse_errors;
mod values;

use std::process::ExitCode;

/// mimalloc instead of glibc's malloc: the run loop allocates many small, short-lived buffers.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    let cli: cli::Cli = parse_errors::parse_or_exit();
    match cli.command.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}
