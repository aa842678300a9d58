//! The TensorFlow Lite 2.6 runtime through tflitec 0.5.2 (the twin's first runtime, kept as the
//! second one to compare against).

use std::panic::AssertUnwindSafe;
use std::path::Path;

use tflitec::interpreter::{Interpreter, Options};
use tflitec::model::Model;
use tflitec::tensor::{DataType, Tensor};

use crate::engine::{Element, Engine, TensorInfo};
use crate::quiet::quietly;

pub(crate) struct TfliteEngine {
    interpreter: Interpreter,
    input: TensorInfo,
    outputs: Vec<TensorInfo>,
    // The interpreter holds the model's weights; keep the model for its lifetime too.
    _model: Model,
}

/// Checks that TensorFlow Lite can load the model at `path` (its reader verifies the flatbuffer,
/// its interpreter checks the tensors and operators against each other). LiteRT 2.1.4 does
/// neither as thoroughly: fuzzing found damaged models on which it read out of bounds and the
/// process died of SIGSEGV, one whose flatbuffer does not verify and one that verifies but whose
/// tensor sizes do not match (TensorFlow Lite refuses both). So every model goes through this
/// before LiteRT sees it, at the cost of one interpreter built and dropped per load. (Models that
/// pass and that LiteRT still rejects by throwing are caught by `litert/barrier.cpp`.)
pub(crate) fn verify_model_file(path: &Path) -> Result<(), String> {
    TfliteEngine::load(path, 1).map(drop)
}

impl TfliteEngine {
    /// The model at `path` in an interpreter of `threads` threads; TensorFlow Lite's own error
    /// lines, if any, are part of the error.
    pub(crate) fn load(path: &Path, threads: usize) -> Result<Self, String> {
        // tflitec 0.5.2 unwraps each tensor's name as UTF-8 (`Tensor::from_raw`): a damaged name
        // (the model fuzz target's sixth find) panics inside it. The panic is caught here, inside
        // the redirection, so that its message is dropped with the runtime's log and the load is
        // refused in one line.
        let (result, errors) =
            quietly(|| {
                std::panic::catch_unwind(AssertUnwindSafe(|| Self::load_logging(path, threads)))
                    .unwrap_or_else(|_| {
                        Err("TensorFlow Lite's reader failed on its tensors (a tensor name that is \
                         not UTF-8, or another damaged field)"
                        .to_string())
                    })
            });
        result.map_err(|e| match errors.is_empty() {
            true => e,
            false => format!("{e}; TensorFlow Lite says: {}", errors.join("; ")),
        })
    }

    fn load_logging(path: &Path, threads: usize) -> Result<Self, String> {
        let path_str = path.to_str().ok_or("path is not UTF-8")?;
        let model = Model::new(path_str).map_err(|e| format!("not a TFLite model: {e}"))?;
        let options = Options {
            thread_count: threads as i32,
        };
        let interpreter = Interpreter::new(&model, Some(options))
            .map_err(|e| format!("cannot create an interpreter: {e}"))?;
        interpreter
            .allocate_tensors()
            .map_err(|e| format!("cannot allocate tensors: {e}"))?;
        let input = interpreter
            .input(0)
            .map(|t| info(&t, "input"))
            .map_err(|e| format!("no input tensor: {e}"))?;
        let outputs = (0..interpreter.output_tensor_count())
            .map(|i| {
                interpreter
                    .output(i)
                    .map(|t| info(&t, &format!("output {i}")))
                    .map_err(|e| format!("no output {i}: {e}"))
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            interpreter,
            input,
            outputs,
            _model: model,
        })
    }
}

fn info(tensor: &Tensor, fallback_name: &str) -> TensorInfo {
    let element = match tensor.data_type() {
        DataType::Uint8 => Element::Uint8,
        DataType::Float32 => Element::Float32,
        _ => Element::Other,
    };
    let quantization = tensor
        .quantization_parameters()
        .map(|q| (q.scale, q.zero_point as i64))
        .filter(|(scale, _)| *scale != 0.0);
    let name = tensor.name();
    TensorInfo {
        name: if name.is_empty() {
            fallback_name.into()
        } else {
            name.into()
        },
        element,
        dims: tensor.shape().dimensions().clone(),
        buffer_bytes: tensor.data::<u8>().len(),
        quantization,
    }
}

impl Engine for TfliteEngine {
    fn input(&self) -> &TensorInfo {
        &self.input
    }

    fn outputs(&self) -> &[TensorInfo] {
        &self.outputs
    }

    fn run(&mut self, input: &[u8]) -> Result<Vec<Vec<f32>>, String> {
        self.interpreter
            .copy(input, 0)
            .map_err(|e| format!("cannot set the input: {e}"))?;
        self.interpreter
            .invoke()
            .map_err(|e| format!("inference failed: {e}"))?;
        self.outputs
            .iter()
            .enumerate()
            .map(|(i, info)| {
                let tensor = self
                    .interpreter
                    .output(i)
                    .map_err(|e| format!("no output {i}: {e}"))?;
                info.values_from(tensor.data::<u8>())
            })
            .collect()
    }
}
