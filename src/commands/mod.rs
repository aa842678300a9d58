//! One module per subcommand, with its options (`XArgs`) and its `run`.

pub(crate) mod abm;
pub(crate) mod analyze;
pub(crate) mod calibrate;
pub(crate) mod conformance;
pub(crate) mod dataset;
pub(crate) mod detector_agreement;
pub mod export;
mod fault_report;
pub(crate) mod fit_detector;
mod outputs;
mod progress;
mod project_files;
pub(crate) mod recover;
pub(crate) mod render_rig;
pub(crate) mod run;
mod run_metadata;
pub(crate) mod sil;
mod summary_table;
pub(crate) mod sweep;
pub(crate) mod view;
pub(crate) mod vision_eval;
mod vision_params;
