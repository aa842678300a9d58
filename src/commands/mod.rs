//! One module per subcommand.

mod abm;
mod analyze;
mod calibrate;
mod conformance;
mod dataset;
mod detector_agreement;
pub mod export;
mod fault_report;
mod fit_detector;
mod outputs;
mod progress;
mod project_files;
mod recover;
mod render_rig;
mod run;
mod run_metadata;
mod sil;
mod summary_table;
mod sweep;
mod view;
mod vision_eval;
mod vision_params;

use crate::cli::{Cli, Command};
use crate::error::CliError;

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Abm(args) => abm::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Analyze(args) => analyze::run(&args),
        Command::Recover(args) => recover::run(&args),
        Command::Export(args) => export::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::VisionEval(args) => vision_eval::run(&args),
        Command::DetectorAgreement(args) => detector_agreement::run(&args),
        Command::FitDetector(args) => fit_detector::fit(&args),
        Command::PerceptionCheck(args) => fit_detector::check(&args),
        Command::Sil(args) => sil::run(&args),
        Command::View(args) => view::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Plot(args) => sweep::plot(&args),
        Command::Report(args) => sweep::report(&args),
        Command::PerceptionReport(args) => sweep::perception_report(&args),
        Command::Dataset(args) => dataset::run(&args),
        Command::Conformance(args) => conformance::run(&args),
    }
}
