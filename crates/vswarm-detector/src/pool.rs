//! Several interpreters, one per worker, to detect on many robots' frames in parallel.

use std::path::Path;
use std::sync::Mutex;

use image::RgbImage;
use vswarm_controller::Detection;

use crate::{Detector, DetectorError, DetectorOptions};

/// A fixed set of interpreters of one model, one per worker thread. Results do not depend on
/// which interpreter ran a frame, nor on how many there are: each runs deterministically.
pub struct DetectorPool {
    options: DetectorOptions,
    detectors: Vec<Mutex<Detector>>,
}

impl DetectorPool {
    /// `workers` interpreters of the model at `path` (at least one), each run as `options` say.
    pub fn load(
        path: &Path,
        options: &DetectorOptions,
        workers: usize,
    ) -> Result<Self, DetectorError> {
        let detectors = (0..workers.max(1))
            .map(|_| Detector::load(path, options).map(Mutex::new))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            options: *options,
            detectors,
        })
    }

    /// How the pool's interpreters run.
    pub fn options(&self) -> DetectorOptions {
        self.options
    }

    /// Interpreters in the pool.
    pub fn workers(&self) -> usize {
        self.detectors.len()
    }

    /// The raw detections of every frame, in the frames' order.
    pub fn detect_all(&self, frames: &[&RgbImage]) -> Result<Vec<Vec<Detection>>, DetectorError> {
        let mut results: Vec<Option<Result<Vec<Detection>, DetectorError>>> =
            (0..frames.len()).map(|_| None).collect();
        let workers = self.detectors.len().min(frames.len().max(1));
        let chunk = frames.len().div_ceil(workers).max(1);
        std::thread::scope(|scope| {
            for ((frames, results), detector) in frames
                .chunks(chunk)
                .zip(results.chunks_mut(chunk))
                .zip(&self.detectors)
            {
                scope.spawn(move || {
                    let mut detector = detector.lock().unwrap_or_else(|e| e.into_inner());
                    for (frame, slot) in frames.iter().zip(results.iter_mut()) {
                        *slot = Some(detector.detect(frame));
                    }
                });
            }
        });
        results
            .into_iter()
            .map(|r| r.expect("every frame was detected"))
            .collect()
    }
}
