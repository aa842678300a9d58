//! A perception model fitted to the real detector (`vswarm-twin fit-detector`): how likely the
//! detector finds a robot given its true box in the unwarped frame, where its box lies, how it
//! scores it, and which false positives it adds. The oracle draws its detections from it.
//!
//! Sizes are in pixels of the unwarped frame; box offsets and false-positive boxes on robots are
//! in units of the true box's size (x edges in its widths, y edges in its heights), so that a
//! box keeps its overlap with the robot whatever the robot's size.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{SpecError, check_range};

/// The file format this program reads and writes.
pub const FITTED_PERCEPTION_FORMAT: u32 = 1;

/// A fitted perception model, as its file holds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FittedPerception {
    /// [`FITTED_PERCEPTION_FORMAT`] of the program that wrote it.
    pub format: u32,
    pub provenance: Provenance,
    pub detection: DetectionTable,
    /// Per height bin (the detection table's `height_from_px`).
    pub by_height: Vec<HeightBin>,
    pub false_positives: FalsePositives,
}

/// Where the fit came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// Program and version that fitted it.
    pub program: String,
    /// File name of the detector model.
    pub model_file: String,
    pub model_sha256: String,
    /// The detector runtime and its settings.
    pub runtime: String,
    /// Rendered frames (one random scene each) and their seed.
    pub frames: usize,
    pub seed: u64,
    pub arena: String,
    /// Onboard selection the detections went through: top `max_detections`, then above
    /// `score_threshold`.
    pub score_threshold: f64,
    pub max_detections: usize,
    /// IoU with a true box from which a detection counts as finding it.
    pub iou_threshold: f64,
}

/// The probability that a true box is found, by its features.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionTable {
    /// Lower edges of the height bins, px, ascending from 0; the last bin is open.
    pub height_from_px: Vec<f64>,
    /// Lower edges of the width-over-height bins, ascending from 0; the last is open.
    pub aspect_from: Vec<f64>,
    /// Lower edges of the visible-fraction bins (the box's share of the robot's columns in the
    /// frame that nearer robots leave visible), ascending from 0.
    pub visible_from: Vec<f64>,
    /// One cell per combination, truncated (touching the frame's edge) outermost, then visible
    /// fraction, height and aspect.
    pub cells: Vec<DetectionCell>,
}

/// The detection probability of one combination of features.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectionCell {
    pub truncated: bool,
    pub visible_from: f64,
    pub height_from_px: f64,
    pub aspect_from: f64,
    /// True boxes of the fit in this cell.
    pub boxes: usize,
    /// Probability that a detection (either class) matches the box: the cell's rate, pulled
    /// towards its height bin's rate when it holds few boxes.
    pub found: f64,
}

/// What depends on the true box's height only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeightBin {
    pub height_from_px: f64,
    /// True boxes and, of them, the share found as robots (class 0): the fitted recall.
    pub boxes: usize,
    pub recall: f64,
    /// Matched detections the offsets and scores come from.
    pub matched: usize,
    /// Share of matched detections of the second class (feet).
    pub feet: f64,
    /// False positives misplaced on a robot whose true box is in this bin, per true box.
    pub misplaced: f64,
    /// Mean and standard deviation of each edge's offset (detection minus truth), xmin, ymin,
    /// xmax, ymax, x in true box widths and y in heights.
    pub offset_mean: [f64; 4],
    pub offset_sd: [f64; 4],
    /// Quantiles of the matched detections' scores at 0, 0.1, ..., 1.
    pub score_quantiles: Vec<f64>,
}

/// False positives by cause.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FalsePositives {
    /// A second box on a found robot; `rate` per matched detection, boxes relative to the
    /// robot's true box.
    pub duplicate: FalsePositiveCause,
    /// A box on a robot overlapping it too little to count; `rate` per true box over all sizes
    /// (the oracle draws them at each height bin's `misplaced` rate), boxes relative to the
    /// robot's true box.
    pub misplaced: FalsePositiveCause,
    /// Mostly on people beyond the walls; `rate` per frame, boxes in frame fractions.
    pub beyond_walls: FalsePositiveCause,
    /// On no robot; `rate` per frame, boxes in frame fractions.
    pub background: FalsePositiveCause,
}

/// How often one cause occurs and where and how its boxes fall.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FalsePositiveCause {
    /// Boxes of this cause in the fit.
    pub count: usize,
    pub rate: f64,
    /// Share of the second class (feet).
    pub feet: f64,
    /// Quantiles of their scores at 0, 0.1, ..., 1 (empty when `count` is 0).
    pub score_quantiles: Vec<f64>,
    /// Up to a few hundred of the fit's boxes, drawn from when the oracle places one: offsets
    /// `[xmin, ymin, xmax, ymax]` from the robot's box (x in its widths, y in its heights), or
    /// frame fractions.
    pub boxes: Vec<[f64; 4]>,
}

impl FittedPerception {
    /// Checks the file's format version, that the bins ascend from 0, that the cells form their
    /// grid and that every probability lies in [0, 1].
    pub fn validate(&self) -> Result<(), SpecError> {
        if self.format != FITTED_PERCEPTION_FORMAT {
            return Err(SpecError::invalid(
                "format",
                format!(
                    "{} is not readable here: expected {FITTED_PERCEPTION_FORMAT}",
                    self.format
                ),
            ));
        }
        check_probability(
            "provenance.score_threshold",
            self.provenance.score_threshold,
        )?;
        check_probability("provenance.iou_threshold", self.provenance.iou_threshold)?;
        let t = &self.detection;
        check_edges("detection.height_from_px", &t.height_from_px)?;
        check_edges("detection.aspect_from", &t.aspect_from)?;
        check_edges("detection.visible_from", &t.visible_from)?;
        let expected = grid(t);
        if t.cells.len() != expected.len() {
            return Err(SpecError::invalid(
                "detection.cells",
                format!(
                    "{} cells: the bins make a grid of {}",
                    t.cells.len(),
                    expected.len()
                ),
            ));
        }
        for (k, (cell, key)) in t.cells.iter().zip(&expected).enumerate() {
            let at = |field: &str| format!("detection.cells[{k}].{field}");
            if (
                cell.truncated,
                cell.visible_from,
                cell.height_from_px,
                cell.aspect_from,
            ) != *key
            {
                let field = if cell.truncated != key.0 {
                    "truncated"
                } else if cell.visible_from != key.1 {
                    "visible_from"
                } else if cell.height_from_px != key.2 {
                    "height_from_px"
                } else {
                    "aspect_from"
                };
                return Err(SpecError::invalid(
                    &at(field),
                    format!(
                        "cell (truncated {}, visible from {}, height from {} px, aspect from {}) \
                         is out of the grid's order: expected {key:?}",
                        cell.truncated, cell.visible_from, cell.height_from_px, cell.aspect_from
                    ),
                ));
            }
            check_probability(&at("found"), cell.found)?;
        }
        if self.by_height.len() != t.height_from_px.len() {
            return Err(SpecError::invalid(
                "by_height",
                format!(
                    "{} bins: expected one per detection.height_from_px ({})",
                    self.by_height.len(),
                    t.height_from_px.len()
                ),
            ));
        }
        for (k, (bin, from)) in self.by_height.iter().zip(&t.height_from_px).enumerate() {
            let at = |field: &str| format!("by_height[{k}].{field}");
            if bin.height_from_px != *from {
                return Err(SpecError::invalid(
                    &at("height_from_px"),
                    format!(
                        "{} differs from the detection table's {from}",
                        bin.height_from_px
                    ),
                ));
            }
            check_probability(&at("recall"), bin.recall)?;
            check_probability(&at("feet"), bin.feet)?;
            check_probability(&at("misplaced"), bin.misplaced)?;
            for (edge, (m, s)) in bin.offset_mean.iter().zip(&bin.offset_sd).enumerate() {
                check_range(&at(&format!("offset_mean[{edge}]")), *m, -10.0, 10.0)?;
                check_range(&at(&format!("offset_sd[{edge}]")), *s, 0.0, 10.0)?;
            }
            check_quantiles(&at("score_quantiles"), &bin.score_quantiles, bin.matched)?;
        }
        let f = &self.false_positives;
        for (name, cause, max_rate) in [
            ("duplicate", &f.duplicate, 1.0),
            ("misplaced", &f.misplaced, 1.0),
            ("beyond_walls", &f.beyond_walls, 100.0),
            ("background", &f.background, 100.0),
        ] {
            let at = |field: &str| format!("false_positives.{name}.{field}");
            if max_rate == 1.0 {
                check_probability(&at("rate"), cause.rate)?;
            } else {
                check_range(&at("rate"), cause.rate, 0.0, max_rate)?;
            }
            check_probability(&at("feet"), cause.feet)?;
            check_quantiles(&at("score_quantiles"), &cause.score_quantiles, cause.count)?;
            if cause.rate > 0.0 && cause.boxes.is_empty() {
                return Err(SpecError::invalid(
                    &at("boxes"),
                    "empty while the rate is above 0: the oracle needs boxes to place",
                ));
            }
            for b in &cause.boxes {
                for v in b {
                    check_range(&at("boxes"), *v, -100.0, 100.0)?;
                }
            }
        }
        Ok(())
    }

    /// Index of the height bin of a box `height` px tall.
    pub fn height_bin(&self, height: f64) -> usize {
        bin_of(&self.detection.height_from_px, height)
    }

    /// The detection table's cell of a true box.
    pub fn cell(&self, truncated: bool, visible: f64, width: f64, height: f64) -> &DetectionCell {
        &self.detection.cells[self.detection.index(truncated, visible, width, height)]
    }
}

impl DetectionTable {
    /// Index in [`grid`] order of the cell of a box `width` x `height` px, touching the frame's
    /// edge or not, showing `visible` of its robot.
    pub fn index(&self, truncated: bool, visible: f64, width: f64, height: f64) -> usize {
        let (nv, nh, na) = (
            self.visible_from.len(),
            self.height_from_px.len(),
            self.aspect_from.len(),
        );
        let aspect = if height > 0.0 { width / height } else { 0.0 };
        ((usize::from(truncated) * nv + bin_of(&self.visible_from, visible)) * nh
            + bin_of(&self.height_from_px, height))
            * na
            + bin_of(&self.aspect_from, aspect)
    }
}

/// The cells' keys in file order: (truncated, visible from, height from, aspect from).
pub fn grid(t: &DetectionTable) -> Vec<(bool, f64, f64, f64)> {
    let mut keys = Vec::new();
    for truncated in [false, true] {
        for &v in &t.visible_from {
            for &h in &t.height_from_px {
                for &a in &t.aspect_from {
                    keys.push((truncated, v, h, a));
                }
            }
        }
    }
    keys
}

/// The bin of `value` given the bins' lower edges (values below the first fall in it).
pub fn bin_of(lower_edges: &[f64], value: f64) -> usize {
    lower_edges
        .partition_point(|&e| e <= value)
        .saturating_sub(1)
}

fn check_edges(key: &str, edges: &[f64]) -> Result<(), SpecError> {
    if edges.first() != Some(&0.0) {
        return Err(SpecError::invalid(
            key,
            "expected lower edges starting at 0",
        ));
    }
    if edges
        .windows(2)
        .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) || !w[1].is_finite())
    {
        return Err(SpecError::invalid(
            key,
            format!("{edges:?}: expected finite edges in ascending order"),
        ));
    }
    Ok(())
}

fn check_probability(key: &str, p: f64) -> Result<(), SpecError> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(SpecError::invalid(
            key,
            format!("{p} is not a probability: expected a number in [0, 1]"),
        ))
    }
}

fn check_quantiles(key: &str, q: &[f64], count: usize) -> Result<(), SpecError> {
    if count == 0 && q.is_empty() {
        return Ok(());
    }
    if q.len() != 11 {
        return Err(SpecError::invalid(
            key,
            format!("{} values: expected 11 (at 0, 0.1, ..., 1)", q.len()),
        ));
    }
    for &s in q {
        check_probability(key, s)?;
    }
    if q.windows(2).any(|w| w[1] < w[0]) {
        return Err(SpecError::invalid(
            key,
            "expected quantiles in ascending order",
        ));
    }
    Ok(())
}

/// Reads and validates a fitted perception file.
pub fn load_fitted_perception(path: &Path) -> Result<FittedPerception, SpecError> {
    let text = std::fs::read_to_string(path).map_err(|e| SpecError {
        file: Some(path.to_path_buf()),
        key: None,
        message: format!("cannot read: {e}"),
    })?;
    parse_fitted_perception(&text).map_err(|e| e.in_file(path))
}

/// Parses and validates a fitted perception model.
pub fn parse_fitted_perception(text: &str) -> Result<FittedPerception, SpecError> {
    // The version first: a file of another format fails on it rather than on a renamed key.
    #[derive(Deserialize)]
    struct Format {
        format: u32,
    }
    let Format { format } = crate::load::parse(text)?;
    if format != FITTED_PERCEPTION_FORMAT {
        return Err(SpecError::invalid(
            "format",
            format!(
                "{format} is not readable here: this program reads fitted perception format \
                 {FITTED_PERCEPTION_FORMAT}; fit the file again with this program's `fit-detector`"
            ),
        ));
    }
    let model: FittedPerception = crate::load::parse(text)?;
    model.validate()?;
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_fall_in_the_bin_of_their_lower_edge() {
        let edges = [0.0, 4.0, 8.0];
        assert_eq!(bin_of(&edges, 0.0), 0);
        assert_eq!(bin_of(&edges, 3.9), 0);
        assert_eq!(bin_of(&edges, 4.0), 1);
        assert_eq!(bin_of(&edges, 100.0), 2);
        assert_eq!(bin_of(&edges, -1.0), 0);
    }
}
