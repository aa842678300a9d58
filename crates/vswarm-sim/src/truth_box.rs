//! The box of one robot in another's unwarped frame, as geometry gives it: what the oracle
//! reports and what a fitted perception draws its detections from.

/// A ground-truth box of one robot as seen from another, in pixels of the unwarped frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OracleBox {
    pub robot: usize,
    pub xmin: f64,
    pub ymin: f64,
    pub xmax: f64,
    pub ymax: f64,
    /// Distance from the camera to the robot's axle, m.
    pub distance_m: f64,
    /// Whether the robot's box touches the frame's edge.
    pub truncated: bool,
    /// Share of the robot's columns in the frame that this box shows (nearer robots hide the
    /// rest).
    pub visible_fraction: f64,
}
