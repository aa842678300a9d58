//! The command's error type: a message for the user and the exit code it implies.

use std::fmt;
use std::process::ExitCode;

/// A failure of a subcommand, printed as one line.
#[derive(Debug)]
pub enum CliError {
    /// The user's input (arguments, files, settings) is wrong: exit code 2.
    BadInput(String),
    /// Something failed while running: exit code 1.
    Failed(String),
}

impl CliError {
    pub fn bad_input(message: impl Into<String>) -> Self {
        CliError::BadInput(message.into())
    }

    pub fn failed(message: impl Into<String>) -> Self {
        CliError::Failed(message.into())
    }

    pub fn exit_code(&self) -> ExitCode {
        match self {
            CliError::BadInput(_) => ExitCode::from(2),
            CliError::Failed(_) => ExitCode::from(1),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::BadInput(m) | CliError::Failed(m) => {
                // One line, whatever the underlying message was.
                write!(f, "{}", m.replace('\n', " "))
            }
        }
    }
}

/// The crates' errors of bad input (a file, key, value or setting that cannot be used): exit
/// code 2, with the crate's message.
macro_rules! bad_input_from {
    ($($error:ty),+ $(,)?) => {
        $(
            impl From<$error> for CliError {
                fn from(e: $error) -> Self {
                    CliError::BadInput(e.to_string())
                }
            }
        )+
    };
}

bad_input_from!(
    vswarm_spec::SpecError,
    vswarm_sim::SetupError,
    vswarm_record::RecordError,
    vswarm_study::StudyError,
    vswarm_dataset::DatasetError,
    vswarm_conformance::InputError,
    vswarm_abm::ConfigError,
    vswarm_sil::FleetError,
    vswarm_detector::DetectorError,
    vswarm_camera::MapsError,
);
