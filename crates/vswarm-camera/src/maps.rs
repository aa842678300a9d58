//! The onboard unwarp maps: for every pixel of the unwarped frame, where in the raw frame to sample.

use std::path::{Path, PathBuf};

use crate::FrameCamera;

/// A map entry for an unwarped pixel no raw pixel corresponds to.
pub const NO_SOURCE: f32 = -1.0e4;

/// Per-pixel source coordinates (`map1` = x, `map2` = y in OpenCV's terms), row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct UnwarpMaps {
    pub width: usize,
    pub height: usize,
    pub source_x: Vec<f32>,
    pub source_y: Vec<f32>,
}

/// A map file that cannot be used.
#[derive(Debug)]
pub struct MapsError {
    pub file: PathBuf,
    pub message: String,
}

impl std::fmt::Display for MapsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.file.display(), self.message)
    }
}

impl std::error::Error for MapsError {}

impl UnwarpMaps {
    /// Reads a robot's `.npz` with float32 arrays `map1` and `map2` of equal 2D shape.
    pub fn load_npz(path: &Path) -> Result<Self, MapsError> {
        let file = std::fs::File::open(path).map_err(|e| MapsError {
            file: path.to_path_buf(),
            message: format!("cannot open: {e}"),
        })?;
        Self::read_npz(std::io::BufReader::new(file), path)
    }

    /// [`load_npz`](Self::load_npz) from any reader; `path` names it in messages.
    pub fn read_npz(
        reader: impl std::io::Read + std::io::Seek,
        path: &Path,
    ) -> Result<Self, MapsError> {
        let fail = |message: String| MapsError {
            file: path.to_path_buf(),
            message,
        };
        let mut archive = npyz::npz::NpzArchive::new(reader)
            .map_err(|e| fail(format!("cannot open as .npz: {e}")))?;
        let mut read = |name: &str| -> Result<(Vec<u64>, Vec<f32>), MapsError> {
            let array = archive
                .by_name(name)
                .map_err(|e| fail(format!("cannot read `{name}`: {e}")))?
                .ok_or_else(|| fail(format!("no array `{name}` (expected map1 and map2)")))?;
            let shape = array.shape().to_vec();
            let data = array
                .into_vec::<f32>()
                .map_err(|e| fail(format!("`{name}` is not float32: {e}")))?;
            Ok((shape, data))
        };
        let (shape_x, source_x) = read("map1")?;
        let (shape_y, source_y) = read("map2")?;
        if shape_x.len() != 2 || shape_x != shape_y {
            return Err(fail(format!(
                "map1 {shape_x:?} and map2 {shape_y:?} must be 2D arrays of the same shape"
            )));
        }
        Ok(Self {
            width: shape_x[1] as usize,
            height: shape_x[0] as usize,
            source_x,
            source_y,
        })
    }

    /// The maps implied by camera models: each unwarped pixel's centre, seen through `unwarped`,
    /// projected through the raw lens `raw`.
    pub fn from_models(raw: &FrameCamera, unwarped: &FrameCamera) -> Self {
        let (width, height) = (unwarped.width as usize, unwarped.height as usize);
        let mut source_x = Vec::with_capacity(width * height);
        let mut source_y = Vec::with_capacity(width * height);
        for v in 0..height {
            for u in 0..width {
                let source = unwarped
                    .unproject([u as f64, v as f64])
                    .and_then(|ray| raw.project(ray));
                let [x, y] = source.map_or([NO_SOURCE; 2], |p| [p[0] as f32, p[1] as f32]);
                source_x.push(x);
                source_y.push(y);
            }
        }
        Self {
            width,
            height,
            source_x,
            source_y,
        }
    }

    /// Source coordinates of unwarped pixel `(u, v)`.
    pub fn source(&self, u: usize, v: usize) -> [f32; 2] {
        let i = v * self.width + u;
        [self.source_x[i], self.source_y[i]]
    }
}
