//! The arena: a rectangular floor, an optional low inner wall the robots bump into and an optional
//! high outer wall that hides the room from the cameras.

use serde::{Deserialize, Serialize};

use crate::error::{SpecError, check_positive, check_range};

/// An arena description (`arenas/*.toml`). The floor spans `[0, width] x [0, depth]`; walls stand
/// on its border (inner) or `gap_m` outside it (outer).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arena {
    pub name: String,
    pub floor: Floor,
    /// The wall robots collide with and see over (8 cm on the real arena); absent in open arenas.
    pub inner_wall: Option<Wall>,
    /// The wall that hides the room (40 cm); absent in open arenas.
    pub outer_wall: Option<Wall>,
}

/// The floor rectangle and its look.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Floor {
    /// Extent along x, m.
    pub width_m: f64,
    /// Extent along y, m.
    pub depth_m: f64,
    /// Colour for the renderer, linear RGB in [0, 1].
    pub colour: [f64; 3],
}

/// A wall around the floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    pub height_m: f64,
    pub thickness_m: f64,
    /// Distance between the floor's border and the wall's inner face, m (0 for the inner wall).
    pub gap_m: f64,
    /// IR reflectivity relative to white paper (1).
    pub ir_reflectivity: f64,
    /// Colour for the renderer, linear RGB in [0, 1].
    pub colour: [f64; 3],
}

impl Wall {
    fn validate(&self, key: &str) -> Result<(), SpecError> {
        check_positive(&format!("{key}.height_m"), self.height_m, 10.0)?;
        check_positive(&format!("{key}.thickness_m"), self.thickness_m, 5.0)?;
        check_range(&format!("{key}.gap_m"), self.gap_m, 0.0, 100.0)?;
        check_range(
            &format!("{key}.ir_reflectivity"),
            self.ir_reflectivity,
            0.0,
            2.0,
        )?;
        check_colour(&format!("{key}.colour"), self.colour)
    }
}

fn check_colour(key: &str, colour: [f64; 3]) -> Result<(), SpecError> {
    for c in colour {
        check_range(key, c, 0.0, 1.0)?;
    }
    Ok(())
}

impl Arena {
    /// Checks the description for physical sense.
    pub fn validate(&self) -> Result<(), SpecError> {
        check_positive("floor.width_m", self.floor.width_m, 1000.0)?;
        check_positive("floor.depth_m", self.floor.depth_m, 1000.0)?;
        check_colour("floor.colour", self.floor.colour)?;
        if let Some(w) = &self.inner_wall {
            w.validate("inner_wall")?;
        }
        if let Some(w) = &self.outer_wall {
            w.validate("outer_wall")?;
            if let Some(inner) = &self.inner_wall
                && w.gap_m < inner.gap_m + inner.thickness_m
            {
                return Err(SpecError::invalid(
                    "outer_wall.gap_m",
                    format!(
                        "{} places the outer wall inside the inner wall: expected >= {}",
                        w.gap_m,
                        inner.gap_m + inner.thickness_m
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The walls present, innermost first.
    pub fn walls(&self) -> impl Iterator<Item = &Wall> {
        self.inner_wall.iter().chain(self.outer_wall.iter())
    }
}
