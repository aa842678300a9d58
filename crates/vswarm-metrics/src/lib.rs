//! The paper's swarm metrics, per time step and summarised over a window.
//!
//! Instantaneous metrics of one snapshot of the swarm (positions and headings) in a [`Space`]:
//! polarization, mean inter-individual distance, overlap, circularity of the convex hull and the
//! largest polarised cluster by Ward linkage; and, from two snapshots, the stand-off measure.
//! [`MetricSeries`] collects them step by step and
//! summarises a window after the transient; [`Metric`] names each summary metric once, for every
//! table, plot and report. Both the idealised model and the physics twin feed it;
//! this crate knows neither.

mod background;
mod cluster;
mod hypot;
mod metric;
mod space;
mod stand_off;
mod summary;
mod swarm;

pub use background::SeriesOnThread;
pub use cluster::{ClusterConfig, Dissimilarity, DistanceScale, WardInput, largest_cluster};
pub use hypot::{hypot, hypot_into};
pub use metric::{Better, Metric};
pub use space::Space;
pub use stand_off::{StandOffRule, StandOffSample, stand_off_percent};
pub use summary::{MetricSeries, Stat, SwarmSummary};
pub use swarm::{circularity, mean_distance, overlap_fraction, polarization};
