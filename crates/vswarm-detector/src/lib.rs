//! The robots' object detector: the real SSD MobileNet TFLite model, run by LiteRT 2.1.4 (the
//! default) or TensorFlow Lite 2.6 through tflitec, with the onboard pre-processing (resize to the
//! model's input without keeping the aspect ratio, BGR order) and output decoding (tensors found
//! by shape and content, dequantised by their own parameters). The onboard post-processing
//! (top-9, threshold, scaling, clipping) is the controller's own,
//! `vswarm_controller::DetectionConfig::postprocess`. A detector trained with Ultralytics YOLO
//! (on the twin's frames, datasets/train.md) and exported to TFLite runs in its place, with
//! Ultralytics' own preparation and decoding.

#[cfg(feature = "clap")]
mod cli;
mod engine;
mod litert;
mod model;
mod options;
mod pool;
mod preprocess;
mod quiet;
mod tflite;
mod yolo;

#[cfg(feature = "clap")]
pub use cli::DetectorArgs;
pub use engine::{Element, TensorInfo};
pub use litert::LIBRARY_VARIABLE;
pub use model::{Detector, DetectorError};
pub use options::{Accelerator, DetectorOptions, Kernels, Runtime};
pub use pool::DetectorPool;
pub use preprocess::{model_input, resize_bilinear};
