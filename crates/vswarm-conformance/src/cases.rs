//! The reference files' records, as their format describes them.

use std::collections::BTreeMap;

use serde::Deserialize;
use vswarm_controller::{ControllerConfig, Detection, VisionParams};

/// What the onboard post-processing received from the detector for one frame.
#[derive(Clone, Debug, Deserialize)]
pub struct DetectorOutput {
    pub boxes: Vec<[f64; 4]>,
    pub scores: Vec<f64>,
    pub classes: Vec<f64>,
    pub count: usize,
}

impl DetectorOutput {
    /// The first `count` entries as the controller's detections.
    pub fn detections(&self) -> Result<Vec<Detection>, String> {
        if self.boxes.len() < self.count
            || self.scores.len() < self.count
            || self.classes.len() < self.count
        {
            return Err(format!(
                "count {} but {} boxes, {} scores, {} classes",
                self.count,
                self.boxes.len(),
                self.scores.len(),
                self.classes.len()
            ));
        }
        (0..self.count)
            .map(|i| {
                let class = self.classes[i];
                if !(class >= 0.0 && class.fract() == 0.0 && class < u32::MAX as f64) {
                    return Err(format!("class {class}: expected a whole number >= 0"));
                }
                let [ymin, xmin, ymax, xmax] = self.boxes[i];
                Ok(Detection {
                    ymin,
                    xmin,
                    ymax,
                    xmax,
                    score: self.scores[i],
                    class: class as u32,
                })
            })
            .collect()
    }
}

/// The vision model's parameters under their onboard names (`KAP` only in timed files).
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "UPPERCASE")]
pub struct Params {
    pub gam: f64,
    pub v0: f64,
    pub alp0: f64,
    pub alp1: f64,
    pub bet0: f64,
    pub bet1: f64,
    #[serde(default = "unit")]
    pub kap: f64,
}

fn unit() -> f64 {
    1.0
}

impl Params {
    /// The controller's parameters.
    pub fn vision(&self) -> VisionParams {
        VisionParams {
            gam: self.gam,
            v0: self.v0,
            alp0: self.alp0,
            alp1: self.alp1,
            bet0: self.bet0,
            bet1: self.bet1,
            kap: self.kap,
        }
    }
}

/// The onboard controller configured as a case says: its parameters and its onboard environment.
pub fn controller_config(
    params: &Params,
    onboard: &BTreeMap<String, serde_json::Value>,
) -> Result<ControllerConfig, String> {
    let mut config = ControllerConfig {
        vision: params.vision(),
        ..ControllerConfig::default()
    };
    let lookup = |key: &str| {
        onboard.get(key).map(|v| match v {
            serde_json::Value::String(s) => s.clone(),
            other => other.to_string(),
        })
    };
    config.detection.apply_onboard_env(lookup)?;
    Ok(config)
}

/// The expected field and model outputs of one frame.
#[derive(Clone, Debug, Deserialize)]
pub struct VpfExpect {
    #[serde(rename = "V_runs")]
    pub v_runs: Vec<[usize; 2]>,
    #[serde(rename = "V_ones")]
    pub v_ones: usize,
    pub dv: f64,
    pub dpsi: f64,
}

/// A case of `vpf.jsonl` or `vpf_overlap.jsonl`.
#[derive(Clone, Debug, Deserialize)]
pub struct VpfCase {
    pub id: u64,
    #[serde(flatten)]
    pub output: DetectorOutput,
    pub v: f64,
    pub params: Params,
    #[serde(default)]
    pub onboard: BTreeMap<String, serde_json::Value>,
    pub expect: VpfExpect,
}

/// A frame of a timed file.
#[derive(Clone, Debug, Deserialize)]
pub struct TimedFrame {
    pub t_us: i64,
    #[serde(flatten)]
    pub output: DetectorOutput,
}

/// A command the behaviour process sent.
#[derive(Clone, Debug, Deserialize)]
pub struct Command {
    pub v: f64,
    pub dv: f64,
    pub dpsi: f64,
    pub left: f64,
    pub right: f64,
}

/// The expected field and command of one frame of a sequence.
#[derive(Clone, Debug, Deserialize)]
pub struct FrameExpect {
    #[serde(rename = "V_runs")]
    pub v_runs: Vec<[usize; 2]>,
    pub cmd: Option<Command>,
}

/// A case of `sequences.jsonl`.
#[derive(Clone, Debug, Deserialize)]
pub struct SequenceCase {
    pub seq: u64,
    pub params: Params,
    pub frames: Vec<TimedFrame>,
    pub expect: Vec<FrameExpect>,
}

/// A command's fate in an avoidance scenario: `[v, dpsi, fate]`.
#[derive(Clone, Debug, Deserialize)]
pub struct CommandFate(pub f64, pub f64, pub String);

/// One run-length entry of the per-step states: `[first_step, left, right, activity]`.
#[derive(Clone, Debug, Deserialize)]
pub struct StepRun(pub usize, pub Option<f64>, pub Option<f64>, pub String);

/// Where the script ran out.
#[derive(Clone, Debug, Deserialize)]
pub struct End {
    pub queue: String,
}

/// The expected outcome of an avoidance scenario.
#[derive(Clone, Debug, Deserialize)]
pub struct AvoidanceExpect {
    pub sentinel: String,
    pub commands: Vec<Option<CommandFate>>,
    pub sequence: Vec<String>,
    pub steps: Vec<StepRun>,
    pub end: End,
}

/// A case of `avoidance.jsonl`.
#[derive(Clone, Debug, Deserialize)]
pub struct AvoidanceCase {
    pub scenario: u64,
    pub params: Params,
    pub sample_period_us: i64,
    pub samples: Vec<[i32; 7]>,
    pub frames: Vec<TimedFrame>,
    pub expect: AvoidanceExpect,
}

/// Found missing by cargo-mutants (docs/testing.md): how a frame's detector output is read.
#[cfg(test)]
mod tests {
    use super::*;

    fn output(count: usize, classes: Vec<f64>) -> DetectorOutput {
        DetectorOutput {
            boxes: vec![[0.1, 0.2, 0.3, 0.4], [0.5, 0.6, 0.7, 0.8]],
            scores: vec![0.9, 0.8],
            classes,
            count,
        }
    }

    #[test]
    fn the_first_count_entries_become_detections_in_the_onboard_box_order() {
        // Entries beyond `count` are ignored.
        let one = output(1, vec![0.0, 1.0]).detections().unwrap();
        assert_eq!(one.len(), 1);
        let d = &one[0];
        assert_eq!([d.ymin, d.xmin, d.ymax, d.xmax], [0.1, 0.2, 0.3, 0.4]);
        assert_eq!((d.score, d.class), (0.9, 0));
        assert_eq!(output(2, vec![0.0, 1.0]).detections().unwrap()[1].class, 1);
    }

    #[test]
    fn a_count_beyond_any_list_or_a_class_that_is_no_index_is_refused() {
        let mut short = output(2, vec![0.0, 1.0]);
        short.boxes.pop();
        assert!(short.detections().unwrap_err().contains("1 boxes"));
        let mut short = output(2, vec![0.0, 1.0]);
        short.scores.pop();
        assert!(short.detections().unwrap_err().contains("1 scores"));
        assert!(
            output(2, vec![0.0])
                .detections()
                .unwrap_err()
                .contains("1 classes")
        );
        for class in [-1.0, 0.5, u32::MAX as f64, f64::NAN] {
            let err = output(1, vec![class, 0.0]).detections().unwrap_err();
            assert!(err.contains("expected a whole number"), "{class}: {err}");
        }
    }

    #[test]
    fn kap_is_one_where_a_file_does_not_give_it() {
        let p: Params = serde_json::from_str(
            r#"{"GAM": 0.1, "V0": 0.2, "ALP0": 0.3, "ALP1": 0.4, "BET0": 0.5, "BET1": 0.6}"#,
        )
        .unwrap();
        assert_eq!(p.kap, 1.0);
    }
}
