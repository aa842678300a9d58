//! Synthetic training data for the robots' detector.
//!
//! A [`DatasetSpec`] says how many scenes to render and how to randomise them (robots at every
//! distance, partly hidden or cut by the frame's edge, the camera robot and its calibration,
//! lighting, exposure, floor and wall colours, people beyond the walls, noise, motion blur).
//! [`generate`](generate::generate) renders them on all cores, resumably, labels every visible
//! object from the renderer's instance buffer (class, tight box, truncation, visible fraction,
//! ignore below a minimum size) and exports COCO, YOLO and TFRecord with a dataset card;
//! [`eval`](eval::eval_dataset) scores the real detector on a dataset COCO-style.

pub mod card;
pub mod coco;
pub mod cocoeval;
mod error;
pub mod eval;
pub mod frames;
pub mod generate;
pub mod spec;
pub mod tfrecord;
pub mod yolo;

pub use error::DatasetError;
pub use frames::{CLASSES, FrameRecord, ImageLabels, ObjectLabel, Split};
pub use generate::{DatasetCamera, End, Progress, Target, generate};
pub use spec::{DatasetSpec, Variant};
