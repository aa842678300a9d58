//! The one interface both runtimes implement: a loaded model that takes the input bytes and gives
//! back its outputs dequantised. Everything before (frame preparation) and after (finding the
//! outputs' roles, decoding boxes) is the detector's own and shared.

/// An element type as the detector cares about it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Element {
    Uint8,
    Float32,
    /// Any other type, by the runtime's name for it.
    Other(&'static str),
}

impl Element {
    /// Bytes of one value; `None` for types the detector does not read.
    pub fn bytes(self) -> Option<usize> {
        match self {
            Element::Uint8 => Some(1),
            Element::Float32 => Some(4),
            Element::Other(_) => None,
        }
    }
}

/// A model tensor as compiled: its layout and the size of the buffer the runtime writes it to.
#[derive(Clone, Debug, PartialEq)]
pub struct TensorInfo {
    pub name: String,
    pub element: Element,
    /// Dimensions of the compiled layout (not the model's declared signature shape).
    pub dims: Vec<usize>,
    /// Bytes of the buffer behind the tensor.
    pub buffer_bytes: usize,
    /// Dequantisation (scale, zero point) of a quantised tensor.
    pub quantization: Option<(f32, i64)>,
}

impl TensorInfo {
    /// Values in the layout.
    pub fn value_count(&self) -> usize {
        self.dims.iter().product()
    }

    /// Bytes the layout's values take, for a type the detector reads.
    pub fn layout_bytes(&self) -> Option<usize> {
        self.element.bytes().map(|b| b * self.value_count())
    }

    /// The stored value `raw` as a real number.
    pub fn dequantize(&self, raw: f32) -> f32 {
        match self.quantization {
            Some((scale, zero)) if scale != 0.0 => scale * (raw - zero as f32),
            _ => raw,
        }
    }
}

/// A loaded, ready model of one runtime.
pub(crate) trait Engine: Send {
    fn input(&self) -> &TensorInfo;
    fn outputs(&self) -> &[TensorInfo];
    /// Runs the model on `input` (exactly the input tensor's bytes) and returns each output's
    /// values dequantised, `outputs()[i].value_count()` of them for output `i`.
    fn run(&mut self, input: &[u8]) -> Result<Vec<Vec<f32>>, String>;
}
