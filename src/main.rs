//! The `vswarm-twin` command: a thin layer over the workspace's library crates.
//!
//! Each subcommand lives in `commands/` with its options; `cli.rs` lists the subcommands and
//! `values.rs` holds the rules option values are parsed by. A command line clap cannot parse
//! gets clap's own message (allowed values, suggestions, usage), a value outside its range one
//! line naming the option, the value and what is allowed; every other error prints as one line on
//! stderr. Bad input exits with code 2, failures while running with code 1.

mod cli;
mod commands;
mod error;
mod values;

use std::process::ExitCode;

use clap::Parser;
use clap::error::ErrorKind;

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            e.exit()
        }
        Err(e) if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
        Err(e) if e.kind() == ErrorKind::ValueValidation => {
            // A number outside its range: clap's first line names the option, the value and
            // what is allowed.
            let message = e.render().to_string();
            eprintln!("{}", message.lines().next().unwrap_or_default());
            return ExitCode::from(2);
        }
        Err(e) => {
            // clap's whole message: the allowed values, a similar option's name, the missing
            // argument, and the usage line.
            eprint!("{}", e.render());
            return ExitCode::from(2);
        }
    };
    match cli.command.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}
