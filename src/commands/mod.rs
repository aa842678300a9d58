//! One module per subcommand.

mod abm;

use crate::cli::{Cli, Command};
use crate::error::CliError;

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Abm(args) => abm::run(&args),
    }
}
