//! Parameter studies of the idealised model and the physics twin, side by side.
//!
//! A study file ([`Study`]) names the model, the fixed parameters, the swept ones, the run length
//! and the repetitions. [`Study::runs`] lays out every run with a seed derived from the study's
//! seed and the run's cell, so that any one run can be repeated alone. [`sweep`] executes runs on
//! all cores and keeps each finished one in a [`RunStore`], so an interrupted sweep resumes where
//! it stopped; [`shards`] splits the runs for a Slurm job array and merges what the array tasks
//! wrote. [`curve`] fits a sweep's curve for its optimum. [`tables`] writes the tidy results (CSV and Parquet) and their aggregate over
//! repetitions, [`plot`] draws them, and [`report`] tests whether each study's metric depends on the
//! swept gain, compares pre-registered contrasts and the optima between studies, with [`stats`]
//! doing every test and interval.

pub mod adaptive;
pub mod curve;
mod error;
pub mod execute;
mod hash;
pub mod params;
pub mod plot;
pub mod report;
pub mod screen;
pub mod screen_report;
pub mod shards;
pub mod stats;
pub mod store;
pub mod study;
pub mod sweep;
pub mod tables;
pub mod validation;
mod value;

pub use error::StudyError;
pub use execute::{RunOutcome, TwinBuilder};
pub use params::{RunSetup, TwinSetup};
pub use store::{RunRow, RunStore};
pub use study::{ModelKind, RunLength, RunSpec, Study};
pub use sweep::{SweepEnd, SweepOptions, SweepProgress, sweep};
