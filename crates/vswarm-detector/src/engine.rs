//! The one interface both runtimes implement: a loaded model that takes the input bytes and gives
//! back its outputs dequantised. Everything before (frame preparation) and after (finding the
//! outputs' roles, decoding boxes) is the detector's own and shared.

/// An element type as the detector cares about it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Element {
    Uint8,
    Float32,
    /// Any other type (the detector reads none).
    Other,
}

impl Element {
    /// Bytes of one value; `None` for types the detector does not read.
    pub fn bytes(self) -> Option<usize> {
        match self {
            Element::Uint8 => Some(1),
            Element::Float32 => Some(4),
            Element::Other => None,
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

    /// The tensor's values as real numbers (dequantised) from its buffer's bytes, of which the
    /// layout's are read; the one decoding both runtimes use.
    pub(crate) fn values_from(&self, raw: &[u8]) -> Result<Vec<f32>, String> {
        let bytes = self
            .layout_bytes()
            .ok_or_else(|| format!("tensor '{}' is {:?}", self.name, self.element))?;
        let raw = raw.get(..bytes).ok_or_else(|| {
            format!(
                "tensor '{}' has {} bytes; its layout needs {bytes}",
                self.name,
                raw.len()
            )
        })?;
        Ok(match self.element {
            Element::Float32 => raw
                .chunks_exact(4)
                .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
                .collect(),
            _ => raw.iter().map(|&v| self.dequantize(v as f32)).collect(),
        })
    }

    fn dequantize(&self, raw: f32) -> f32 {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn tensor(element: Element, dims: &[usize], quantization: Option<(f32, i64)>) -> TensorInfo {
        TensorInfo {
            name: "t".into(),
            element,
            dims: dims.to_vec(),
            buffer_bytes: 0,
            quantization,
        }
    }

    #[test]
    fn bytes_decode_by_type_and_quantisation_and_short_buffers_are_refused() {
        let scores = tensor(Element::Uint8, &[1, 2], Some((0.5, 2)));
        assert_eq!(scores.values_from(&[4, 2, 99]), Ok(vec![1.0, 0.0]));
        let plain = tensor(Element::Uint8, &[2], None);
        assert_eq!(plain.values_from(&[7, 8]), Ok(vec![7.0, 8.0]));
        let floats = tensor(Element::Float32, &[1], None);
        assert_eq!(floats.values_from(&1.5f32.to_ne_bytes()), Ok(vec![1.5]));
        assert!(scores.values_from(&[1]).unwrap_err().contains("needs 2"));
        let other = tensor(Element::Other, &[1], None);
        assert!(other.values_from(&[0; 8]).is_err());
    }
}
