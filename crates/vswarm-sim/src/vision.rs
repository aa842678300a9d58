//! Where a robot's boxes come from at each camera frame: geometry (oracle), or a rendered frame
//! whose ground truth (render+gt) or real detector output (render+detector) is handed on.

use image::RgbImage;
use rayon::prelude::*;
use vswarm_controller::Detection;
use vswarm_physics::Pose2;
use vswarm_render::{FloorPose, Instance, Look, RobotCamera, Scene, TruthBox, render_view};

/// What finds the robots in a batch of unwarped frames for `render+detector`: the real detector,
/// built by the command layer (so that the simulation links no detector runtime).
pub trait FrameDetector: Send + Sync {
    /// Each frame's detections, in the frames' order.
    fn detect_all(&self, frames: &[&RgbImage]) -> Result<Vec<Vec<Detection>>, String>;
}

/// The rendering side of a run: the scene, each robot's camera and, for `render+detector`, the
/// detector. Built by the caller, who knows where calibrations and models live.
pub struct RenderRig {
    pub scene: Scene,
    /// Camera of robot `i` is `cameras[i % cameras.len()]`.
    pub cameras: Vec<RobotCamera>,
    pub look: Look,
    /// The detector, for `render+detector`; `None` hands on the renderer's ground truth.
    pub detector: Option<Box<dyn FrameDetector>>,
}

/// One robot's rendered frame and what came of it.
pub struct RenderedFrame {
    /// The raw lens of the camera that took the frame.
    pub lens: vswarm_spec::Projection,
    pub raw: RgbImage,
    pub unwarped: RgbImage,
    /// Visible boxes in the unwarped frame (robots and feet).
    pub truth: Vec<TruthBox>,
    /// What the controller gets: the detector's raw output or the robots' true boxes.
    pub detections: Vec<Detection>,
}

impl RenderRig {
    /// Renders every listed robot's view (in parallel) and runs the detector on the frames.
    /// `seed` and the tick make each frame's sensor noise reproducible.
    pub fn capture(
        &self,
        poses: &[(usize, Pose2)],
        seed: u64,
        tick: u64,
    ) -> Result<Vec<RenderedFrame>, String> {
        let floor: Vec<FloorPose> = poses.iter().map(|(_, p)| [p.x, p.y, p.theta]).collect();
        let views: Vec<_> = poses
            .par_iter()
            .enumerate()
            .map(|(slot, &(id, _))| {
                let camera = &self.cameras[id % self.cameras.len()];
                let noise_seed = seed ^ (tick << 16) ^ (id as u64).wrapping_mul(0x9e37_79b9);
                render_view(&self.scene, &floor, slot, camera, &self.look, noise_seed)
            })
            .collect();
        let detections = match &self.detector {
            Some(detector) => {
                let frames: Vec<&RgbImage> = views.iter().map(|v| &v.unwarped).collect();
                detector.detect_all(&frames)?
            }
            None => views
                .iter()
                .map(|v| truth_detections(&v.boxes, v.unwarped.width(), v.unwarped.height()))
                .collect(),
        };
        Ok(views
            .into_iter()
            .zip(detections)
            .zip(poses)
            .map(|((v, detections), &(id, _))| RenderedFrame {
                lens: self.cameras[id % self.cameras.len()].raw.projection,
                raw: v.raw,
                unwarped: v.unwarped,
                truth: v.boxes,
                detections,
            })
            .collect())
    }
}

/// The robots' true boxes as class-0 detections of score 1, normalised to the frame.
fn truth_detections(truth: &[TruthBox], width: u32, height: u32) -> Vec<Detection> {
    let (w, h) = (width as f64, height as f64);
    truth
        .iter()
        .filter(|b| matches!(b.instance, Instance::Robot(_)))
        .map(|b| Detection {
            xmin: b.xmin / w,
            ymin: b.ymin / h,
            xmax: b.xmax / w,
            ymax: b.ymax / h,
            score: 1.0,
            class: 0,
        })
        .collect()
}
