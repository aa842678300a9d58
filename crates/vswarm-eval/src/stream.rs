//! The measures' frames: random scenes (each seen by one robot's camera) drawn from one seed and
//! rendered in parallel batches. A seed gives the same frames in the same order whatever the
//! batch size.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vswarm_render::{LabelledView, Look, RobotCamera, Scene, render_labelled_view};
use vswarm_spec::Arena;

use crate::scenes::{EvalScene, random_scene};

/// Where frames come from: the arena, its scene, the robots' cameras and the look.
pub struct SceneStream<'a> {
    arena: &'a Arena,
    scene: &'a Scene,
    cameras: &'a [RobotCamera],
    look: &'a Look,
    rng: ChaCha8Rng,
}

/// One rendered frame and the robots it shows.
pub struct SceneFrame {
    pub view: LabelledView,
    pub layout: EvalScene,
    /// Index of the camera (in the stream's cameras) that saw it.
    pub camera: usize,
}

impl<'a> SceneStream<'a> {
    pub fn new(
        arena: &'a Arena,
        scene: &'a Scene,
        cameras: &'a [RobotCamera],
        look: &'a Look,
        seed: u64,
    ) -> Self {
        Self {
            arena,
            scene,
            cameras,
            look,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The cameras frames are seen by.
    pub fn cameras(&self) -> &'a [RobotCamera] {
        self.cameras
    }

    /// The next `n` frames, rendered on a thread each.
    pub fn next_batch(&mut self, n: usize) -> Vec<SceneFrame> {
        let jobs: Vec<_> = (0..n)
            .map(|_| {
                let others = self.rng.random_range(1..=9);
                let layout = random_scene(self.arena, others, &mut self.rng);
                let camera = self.rng.random_range(0..self.cameras.len());
                (layout, camera, self.rng.random::<u64>())
            })
            .collect();
        let (scene, cameras, look) = (self.scene, self.cameras, self.look);
        let views: Vec<LabelledView> = std::thread::scope(|s| {
            let handles: Vec<_> = jobs
                .iter()
                .map(|(layout, camera, noise)| {
                    s.spawn(move || {
                        render_labelled_view(
                            scene,
                            &layout.robots,
                            0,
                            &cameras[*camera],
                            look,
                            *noise,
                        )
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("renders"))
                .collect()
        });
        views
            .into_iter()
            .zip(jobs)
            .map(|(view, (layout, camera, _))| SceneFrame {
                view,
                layout,
                camera,
            })
            .collect()
    }
}
