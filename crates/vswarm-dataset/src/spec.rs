//! The dataset spec: how many frames, which image variants, how scenes and their appearance are
//! randomised, how frames are split, and which boxes are too small to learn from.

use std::path::Path;

use crate::error::DatasetError;
use serde::{Deserialize, Serialize};
use vswarm_spec::{Bound, Range as Allowed};

/// Which images of a scene are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// The unwarped frame, as the robots feed it to the detector.
    Unwarped,
    /// The raw fisheye frame.
    Raw,
}

impl Variant {
    pub fn name(self) -> &'static str {
        match self {
            Variant::Unwarped => "unwarped",
            Variant::Raw => "raw",
        }
    }
}

/// A closed range a value is drawn from, uniformly.
pub type Range = [f64; 2];

/// How each scene is laid out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SceneSpec {
    /// Other robots per scene, inclusive range.
    pub robots: [u32; 2],
    /// Distances of the other robots from the camera, m (drawn log-uniformly).
    pub distance_m: Range,
    /// The other robots lie within +-this of the camera's heading, degrees.
    pub bearing_deg: f64,
    /// People standing beyond the walls (their feet are the detector's second class), inclusive.
    pub people: [u32; 2],
}

impl Default for SceneSpec {
    fn default() -> Self {
        Self {
            robots: [1, 9],
            distance_m: [0.2, 7.0],
            bearing_deg: 110.0,
            people: [0, 8],
        }
    }
}

/// Ranges of the appearance randomisation, each drawn per frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AppearanceSpec {
    pub exposure: Range,
    /// Share of light reaching every surface regardless of orientation.
    pub ambient: Range,
    /// Sensor noise, grey levels.
    pub noise_sigma: Range,
    /// Horizontal motion blur, px.
    pub motion_blur_px: Range,
    /// Gaussian blur of lens and image processing, standard deviation, px.
    pub blur_sigma_px: Range,
    /// Factors on the floor's and the walls' colours (per channel within +-colour_jitter).
    pub floor_shade: Range,
    pub wall_shade: Range,
    pub colour_jitter: f64,
    /// Direction of the main light: elevation above the floor, degrees.
    pub light_elevation_deg: Range,
    /// The floor's texture: tile side, m, and shade of the joints (1: none).
    pub floor_tile_m: Range,
    pub floor_joint_shade: Range,
    /// Depth of the walls' vertical grain (0: plain).
    pub wall_grain: Range,
}

impl Default for AppearanceSpec {
    fn default() -> Self {
        Self {
            exposure: [0.8, 1.8],
            ambient: [0.02, 0.55],
            noise_sigma: [1.0, 3.0],
            motion_blur_px: [0.0, 3.0],
            blur_sigma_px: [0.6, 1.6],
            floor_shade: [0.8, 1.2],
            wall_shade: [0.8, 1.2],
            colour_jitter: 0.05,
            light_elevation_deg: [45.0, 85.0],
            floor_tile_m: [0.3, 1.0],
            floor_joint_shade: [0.7, 1.0],
            wall_grain: [0.0, 0.15],
        }
    }
}

/// A dataset spec.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetSpec {
    #[serde(default = "default_name")]
    pub name: String,
    #[serde(default)]
    pub seed: u64,
    /// Scenes rendered (one camera frame each, in every variant).
    pub frames: u64,
    #[serde(default = "default_variants")]
    pub variants: Vec<Variant>,
    /// Shares of scenes in train, val and test.
    #[serde(default = "default_split")]
    pub split: [f64; 3],
    /// Boxes narrower or shorter than this are labelled ignore, px.
    #[serde(default = "default_min_box")]
    pub min_box_px: f64,
    /// Which robots' cameras look (1-based robot numbers); empty: all calibrations.
    #[serde(default)]
    pub cameras: Vec<u32>,
    #[serde(default)]
    pub scene: SceneSpec,
    #[serde(default)]
    pub appearance: AppearanceSpec,
}

fn default_name() -> String {
    "dataset".into()
}

fn default_variants() -> Vec<Variant> {
    vec![Variant::Unwarped]
}

fn default_split() -> [f64; 3] {
    [0.8, 0.1, 0.1]
}

fn default_min_box() -> f64 {
    6.0
}

impl DatasetSpec {
    /// Reads and checks the spec at `path`.
    pub fn load(path: &Path) -> Result<Self, DatasetError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| DatasetError(format!("dataset spec {}: {e}", path.display())))?;
        Self::parse(&text, path)
    }

    /// Parses and checks spec text; `path` names it in messages.
    pub fn parse(text: &str, path: &Path) -> Result<Self, DatasetError> {
        let at = |m: String| DatasetError(format!("dataset spec {}: {m}", path.display()));
        let spec: DatasetSpec =
            toml::from_str(text).map_err(|e| at(vswarm_spec::toml_error(text, &e)))?;
        spec.check().map_err(at)?;
        Ok(spec)
    }

    fn check(&self) -> Result<(), String> {
        if self.frames == 0 {
            return Err("key `frames` = 0: expected at least 1".into());
        }
        if self.variants.is_empty() {
            return Err("key `variants` is empty: give \"unwarped\", \"raw\" or both".into());
        }
        let split_sum: f64 = self.split.iter().sum();
        if self.split.iter().any(|s| !Allowed::UNIT.contains(*s)) || (split_sum - 1.0).abs() > 1e-6
        {
            return Err(format!(
                "key `split` = {:?}: expected three shares (train, val, test), each {}, summing to 1",
                self.split,
                Allowed::UNIT
            ));
        }
        number("min_box_px", self.min_box_px, Allowed::NON_NEGATIVE)?;
        let s = &self.scene;
        if s.robots[0] > s.robots[1] || s.people[0] > s.people[1] {
            return Err(
                "keys `scene.robots` and `scene.people`: expected [min, max] with min <= max"
                    .into(),
            );
        }
        pair("scene.distance_m", s.distance_m, Allowed::POSITIVE)?;
        number(
            "scene.bearing_deg",
            s.bearing_deg,
            Allowed::closed(0.0, 180.0),
        )?;
        let a = &self.appearance;
        let at_least = |lo: f64| Allowed::new(Bound::Closed(lo), Bound::Unbounded);
        for (key, r, allowed) in [
            ("exposure", a.exposure, at_least(1e-3)),
            ("ambient", a.ambient, Allowed::UNIT),
            ("noise_sigma", a.noise_sigma, Allowed::NON_NEGATIVE),
            ("motion_blur_px", a.motion_blur_px, Allowed::NON_NEGATIVE),
            ("blur_sigma_px", a.blur_sigma_px, Allowed::NON_NEGATIVE),
            ("floor_shade", a.floor_shade, Allowed::NON_NEGATIVE),
            ("wall_shade", a.wall_shade, Allowed::NON_NEGATIVE),
            (
                "light_elevation_deg",
                a.light_elevation_deg,
                Allowed::closed(0.0, 90.0),
            ),
            ("floor_tile_m", a.floor_tile_m, at_least(0.05)),
            ("floor_joint_shade", a.floor_joint_shade, Allowed::UNIT),
            ("wall_grain", a.wall_grain, Allowed::UNIT),
        ] {
            pair(&format!("appearance.{key}"), r, allowed)?;
        }
        number("appearance.colour_jitter", a.colour_jitter, Allowed::UNIT)?;
        Ok(())
    }
}

/// `value` of `key` checked by the shared rule for numbers.
fn number(key: &str, value: f64, allowed: Allowed) -> Result<(), String> {
    allowed
        .check(value)
        .map(|_| ())
        .map_err(|e| format!("key `{key}` = {value}: {e}"))
}

/// A `[min, max]` pair of `key`: each end allowed, and min <= max.
fn pair(key: &str, r: Range, allowed: Allowed) -> Result<(), String> {
    if allowed.contains(r[0]) && allowed.contains(r[1]) && r[0] <= r[1] {
        Ok(())
    } else {
        Err(format!(
            "key `{key}` = {r:?}: expected [min, max] with min <= max, each {allowed}"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_are_checked_naming_the_key() {
        let parse = |t: &str| DatasetSpec::parse(t, Path::new("d.toml"));
        let spec = parse("frames = 3\n").unwrap();
        assert_eq!(spec.variants, vec![Variant::Unwarped]);
        for (text, needle) in [
            ("frames = 0\n", "`frames` = 0"),
            ("frames = 3\ncolour = 1\n", "unknown field `colour`"),
            (
                "frames = 3\n[scene]\ndistance = 1\n",
                "unknown field `distance`",
            ),
            ("frames = 3\nsplit = [0.5, 0.5, 0.5]\n", "key `split`"),
            ("frames = 3\nvariants = []\n", "key `variants` is empty"),
            (
                "frames = 3\nvariants = [\"fisheye\"]\n",
                "unknown variant `fisheye`",
            ),
            (
                "frames = 3\n[appearance]\nexposure = [2, 1]\n",
                "appearance.exposure",
            ),
        ] {
            let err = parse(text).unwrap_err().to_string();
            assert!(
                err.starts_with("dataset spec d.toml: ") && err.contains(needle),
                "{text}: {err}"
            );
        }
    }
}
