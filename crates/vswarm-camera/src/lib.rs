//! What a robot's camera does to directions and pixels: camera models for the raw fisheye frame and
//! the unwarped frame the onboard detector works on, the onboard unwarp maps and their bilinear
//! remap, and fitting camera models to a robot's maps.
//!
//! Not rendering (see `vswarm-render`) and not detection: only the geometry of the cameras.

pub mod camera;
pub mod fit;
pub mod maps;
pub mod remap;

pub use camera::{FrameCamera, Vec3};
pub use fit::{CalibrationFit, fit_calibration};
pub use maps::{MapsError, NO_SOURCE, UnwarpMaps};
pub use remap::{RemapPlan, remap};
