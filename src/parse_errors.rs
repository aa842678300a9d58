//! How both programs (`vswarm-twin`, `vswarm-robot`) answer a command line clap cannot take:
//! help and version as clap prints them; a value outside its range as one line naming the
//! option, the value and what is allowed; anything else with clap's whole message (allowed
//! values, a similar option's name, the missing argument, the usage). Refusals exit with 2.

use clap::Parser;
use clap::error::ErrorKind;

/// The parsed command line, or the process ends as described above.
pub fn parse_or_exit<T: Parser>() -> T {
    match T::try_parse() {
        Ok(parsed) => parsed,
        Err(e)
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) =>
        {
            e.exit()
        }
        Err(e) if e.kind() == ErrorKind::ValueValidation => {
            let message = e.render().to_string();
            eprintln!("{}", message.lines().next().unwrap_or_default());
            std::process::exit(2)
        }
        Err(e) => {
            eprint!("{}", e.render());
            std::process::exit(2)
        }
    }
}
