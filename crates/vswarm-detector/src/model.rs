//! The detector: a model in one runtime. The robots' SSD model (uint8 input, four outputs) gets the
//! onboard frame preparation, its outputs found by shape and content and decoded into boxes; a
//! YOLO model exported by Ultralytics (float32 input, one output) gets Ultralytics' preparation and
//! decoding (`yolo.rs`).

use std::path::{Path, PathBuf};

use image::RgbImage;
use vswarm_controller::Detection;

use crate::engine::{Element, Engine, TensorInfo};
use crate::litert::LitertEngine;
use crate::options::{DetectorOptions, Runtime};
use crate::preprocess::model_input;
use crate::tflite::TfliteEngine;
use crate::yolo::{Channels, Letterbox, YoloHead, decode};

/// A model that cannot be loaded or run.
#[derive(Debug)]
pub struct DetectorError {
    pub model: PathBuf,
    pub message: String,
}

impl std::fmt::Display for DetectorError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.model.display(), self.message)
    }
}

impl std::error::Error for DetectorError {}

/// Which output index holds which result; found from shapes and values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct OutputLayout {
    boxes: usize,
    scores: usize,
    classes: usize,
    count: usize,
}

/// One output tensor, dequantised.
struct Output {
    dims: Vec<usize>,
    values: Vec<f32>,
}

/// Which kind of detector a model is, from its input and outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Family {
    /// The robots' SSD MobileNet: uint8 BGR input, boxes, scores, classes and count out.
    Ssd,
    /// An Ultralytics YOLO export: float32 RGB input in 0-1, one output.
    Yolo(YoloHead, Channels),
}

/// The detector model in one interpreter of one runtime.
pub struct Detector {
    path: PathBuf,
    options: DetectorOptions,
    engine: Box<dyn Engine>,
    input_size: u32,
    family: Family,
    layout: Option<OutputLayout>,
}

impl Detector {
    /// Loads the model at `path` in the runtime `options` name and checks it is a detector, each
    /// tensor in a buffer exactly as large as its compiled layout: the robots' SSD (one uint8
    /// image [1, S, S, 3] in, four outputs (boxes, scores, classes, count) out) or an Ultralytics
    /// YOLO export (one float32 image [1, S, S, 3] or [1, 3, S, S] in, one output
    /// [1, 4 + classes, anchors] or [1, slots, 6]).
    pub fn load(path: &Path, options: &DetectorOptions) -> Result<Self, DetectorError> {
        let fail = |message: String| DetectorError {
            model: path.to_path_buf(),
            message,
        };
        options.check().map_err(fail)?;
        if !path.is_file() {
            return Err(fail("no such model file".into()));
        }
        let engine: Box<dyn Engine> = match options.runtime {
            Runtime::Litert => Box::new(LitertEngine::load(path, options).map_err(fail)?),
            Runtime::Tflitec => Box::new(TfliteEngine::load(path, options.threads).map_err(fail)?),
        };
        let input = engine.input();
        let dims = &input.dims;
        let channels = Channels::of(dims);
        let shapes: Vec<Vec<usize>> = engine.outputs().iter().map(|o| o.dims.clone()).collect();
        let (family, input_size) = match (input.element, channels, shapes.as_slice()) {
            (Element::Uint8, Some((Channels::Last, size)), _) => {
                if shapes.len() != 4 || roles_by_shape(&shapes).is_none() {
                    return Err(fail(format!(
                        "{} outputs of shapes {shapes:?}; expected 4: boxes [1, N, 4], scores and \
                         classes [1, N], count [1]",
                        shapes.len()
                    )));
                }
                (Family::Ssd, size)
            }
            (Element::Float32, Some((layout, size)), [one]) => match YoloHead::of(one) {
                Some(head) => (Family::Yolo(head, layout), size),
                None => {
                    return Err(fail(format!(
                        "a float32 input and one output of shape {one:?}; a YOLO export has \
                         [1, 4 + classes, anchors] or [1, slots, 6]"
                    )));
                }
            },
            _ => {
                return Err(fail(format!(
                    "input is {:?} {dims:?} with {} outputs; expected a uint8 image [1, S, S, 3] \
                     with 4 outputs (the robots' SSD) or a float32 one, [1, S, S, 3] or \
                     [1, 3, S, S], with 1 (a YOLO export)",
                    input.element,
                    shapes.len()
                )));
            }
        };
        for tensor in engine.outputs().iter().chain([engine.input()]) {
            if tensor.layout_bytes() != Some(tensor.buffer_bytes) {
                return Err(fail(format!(
                    "tensor '{}' ({:?} {:?}) has a buffer of {} bytes; its layout needs {:?}",
                    tensor.name,
                    tensor.element,
                    tensor.dims,
                    tensor.buffer_bytes,
                    tensor.layout_bytes()
                )));
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            options: *options,
            engine,
            input_size,
            family,
            layout: None,
        })
    }

    /// Side of the model's square input, px.
    pub fn input_size(&self) -> u32 {
        self.input_size
    }

    /// How this detector runs.
    pub fn options(&self) -> &DetectorOptions {
        &self.options
    }

    /// The model's input tensor as compiled.
    pub fn input_tensor(&self) -> &TensorInfo {
        self.engine.input()
    }

    /// The model's output tensors as compiled, in the graph's order.
    pub fn output_tensors(&self) -> &[TensorInfo] {
        self.engine.outputs()
    }

    /// The model's raw detections (normalised boxes, every slot of the output, best first as
    /// the model orders them) for an unwarped RGB frame.
    pub fn detect(&mut self, unwarped: &RgbImage) -> Result<Vec<Detection>, DetectorError> {
        let fail = |message: String| DetectorError {
            model: self.path.clone(),
            message,
        };
        if let Family::Yolo(head, channels) = self.family {
            let letterbox = Letterbox::new(self.input_size, unwarped.width(), unwarped.height());
            let input = letterbox.input(unwarped, channels);
            let mut values = self.engine.run(&input).map_err(fail)?;
            return Ok(decode(head, channels, &values.swap_remove(0), &letterbox));
        }
        let input = model_input(unwarped, self.input_size);
        let values = self.engine.run(&input).map_err(fail)?;
        let outputs: Vec<Output> = self
            .engine
            .outputs()
            .iter()
            .zip(values)
            .map(|(info, values)| Output {
                dims: info.dims.clone(),
                values,
            })
            .collect();
        let layout = identify(&outputs, self.layout).ok_or_else(|| {
            let shapes: Vec<&Vec<usize>> = outputs.iter().map(|o| &o.dims).collect();
            fail(format!(
                "outputs {shapes:?} are not boxes [1,N,4], scores and classes [1,N], count [1]"
            ))
        })?;
        self.layout = Some(layout);
        let boxes = &outputs[layout.boxes].values;
        let scores = &outputs[layout.scores].values;
        let classes = &outputs[layout.classes].values;
        let count = (outputs[layout.count].values[0].round().max(0.0) as usize).min(scores.len());
        Ok((0..count)
            .map(|i| Detection {
                ymin: boxes[4 * i] as f64,
                xmin: boxes[4 * i + 1] as f64,
                ymax: boxes[4 * i + 2] as f64,
                xmax: boxes[4 * i + 3] as f64,
                score: scores[i] as f64,
                class: classes[i].round().max(0.0) as u32,
            })
            .collect())
    }
}

/// Finds the outputs by shape ([1,N,4] boxes, [1] count, two [1,N]) and tells scores from classes
/// by content: class ids are whole numbers, scores are sorted best first and are not all whole.
/// When the content cannot tell (e.g. every score 0), the previous frame's choice stands, then the
/// order of the graph.
fn identify(outputs: &[Output], previous: Option<OutputLayout>) -> Option<OutputLayout> {
    let dims: Vec<Vec<usize>> = outputs.iter().map(|o| o.dims.clone()).collect();
    let (boxes, count, [a, b]) = roles_by_shape(&dims)?;
    let whole = |i: usize| {
        outputs[i]
            .values
            .iter()
            .all(|v| (v - v.round()).abs() < 1e-4)
    };
    let sorted = |i: usize| outputs[i].values.windows(2).all(|w| w[0] >= w[1]);
    let (scores, classes) = match (whole(a), whole(b)) {
        (true, false) => (b, a),
        (false, true) => (a, b),
        _ => match (sorted(a), sorted(b), previous) {
            (true, false, _) => (a, b),
            (false, true, _) => (b, a),
            (_, _, Some(p)) => (p.scores, p.classes),
            _ => (a, b),
        },
    };
    Some(OutputLayout {
        boxes,
        scores,
        classes,
        count,
    })
}

/// The outputs' roles as far as shapes tell: the boxes [1,N,4], the count [1] and the two [1,N]
/// (scores and classes, in graph order); `None` unless exactly one output fits each.
fn roles_by_shape(dims: &[Vec<usize>]) -> Option<(usize, usize, [usize; 2])> {
    let find = |pred: &dyn Fn(&[usize]) -> bool| -> Vec<usize> {
        (0..dims.len()).filter(|&i| pred(&dims[i])).collect()
    };
    let boxes = find(&|d| d.len() == 3 && d[0] == 1 && d[2] == 4);
    let count = find(&|d| d.iter().product::<usize>() == 1);
    let n = dims.get(*boxes.first()?)?[1];
    let pairs = find(&|d| d.len() == 2 && d[0] == 1 && d[1] == n);
    match (boxes.as_slice(), count.as_slice(), pairs.as_slice()) {
        ([boxes], [count], [a, b]) => Some((*boxes, *count, [*a, *b])),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn output(dims: &[usize], values: &[f32]) -> Output {
        Output {
            dims: dims.to_vec(),
            values: values.to_vec(),
        }
    }

    #[test]
    fn outputs_are_told_apart_by_shape_and_content_whatever_their_order() {
        let scores = output(&[1, 3], &[0.9, 0.5, 0.1]);
        let classes = output(&[1, 3], &[0.0, 1.0, 0.0]);
        let boxes = output(&[1, 3, 4], &[0.0; 12]);
        let count = output(&[1], &[3.0]);
        let layout = identify(&[scores, boxes, count, classes], None).unwrap();
        assert_eq!(
            layout,
            OutputLayout {
                boxes: 1,
                scores: 0,
                classes: 3,
                count: 2
            }
        );
        // Classes first, and scores that happen to be sorted like classes: content decides.
        let classes = output(&[1, 3], &[1.0, 1.0, 0.0]);
        let scores = output(&[1, 3], &[0.75, 0.5, 0.5]);
        let boxes = output(&[1, 3, 4], &[0.0; 12]);
        let count = output(&[1], &[3.0]);
        let layout = identify(&[classes, boxes, scores, count], None).unwrap();
        assert_eq!((layout.scores, layout.classes), (2, 0));
    }

    #[test]
    fn ambiguous_content_keeps_the_previous_choice_and_wrong_shapes_are_refused() {
        let zeros = || output(&[1, 2], &[0.0, 0.0]);
        let boxes = output(&[1, 2, 4], &[0.0; 8]);
        let count = output(&[1], &[0.0]);
        let previous = OutputLayout {
            boxes: 2,
            scores: 1,
            classes: 0,
            count: 3,
        };
        let layout = identify(&[zeros(), zeros(), boxes, count], Some(previous)).unwrap();
        assert_eq!(layout, previous);
        let wrong = [
            zeros(),
            zeros(),
            output(&[1, 2, 3], &[0.0; 6]),
            output(&[1], &[0.0]),
        ];
        assert_eq!(identify(&wrong, None), None);
    }
}
