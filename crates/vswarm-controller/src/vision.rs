//! The vision model of Bastien & Romanczuk: from a binary visual field to `dv` and `dpsi`.
//!
//! This is the one implementation of the model's integrals and edge sums; the robot controller and
//! the idealised agent-based model both call it.
//!
//! With `V` the binary field sampled at angles `phi` and `E` its circular first difference
//! (`E_i = V_{i+1} - V_i`, the last sample paired with the first; each 0/1 transition counts once,
//! not divided by the angular step). The robots' onboard code differs in one case
//! ([`EdgeRule::Onboard`]): when `V_0 = 1` and `V_last = 0` it takes the difference backward
//! (`E_i = V_i - V_{i-1}`), so every edge lands one sample later and the wrap-around edge on the
//! first angle instead of the last:
//!
//! ```text
//! dv   = GAM (V0 - v) + ALP0 [ trapz(-V cos phi, phi) + ALP1 sum_i cos(phi_i) E_i^2 ]
//! dpsi = BET0 [ trapz(-V sin phi, phi) + BET1 sum_i sin(phi_i) E_i^2 ]
//! ```

use crate::params::VisionParams;

/// The sampling angles of a visual field, with the trapezoid weights precomputed.
///
/// `trapz(V f(phi), phi)` equals `sum_i V_i w_i f(phi_i)` with `w` the trapezoid weights, so the
/// integrals reduce to sums of precomputed `w cos phi` and `w sin phi` over the set samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    phi: Vec<f64>,
    cos_phi: Vec<f64>,
    sin_phi: Vec<f64>,
    weighted_cos: Vec<f64>,
    weighted_sin: Vec<f64>,
}

impl Axis {
    /// `n` angles evenly spaced from `start` to `end`, both included (numpy's `linspace`).
    pub fn linspace(start: f64, end: f64, n: usize) -> Self {
        let step = if n > 1 {
            (end - start) / (n - 1) as f64
        } else {
            0.0
        };
        let phi: Vec<f64> = (0..n).map(|i| start + step * i as f64).collect();
        Self::from_angles(phi)
    }

    /// An axis through the given increasing angles.
    pub fn from_angles(phi: Vec<f64>) -> Self {
        let n = phi.len();
        let weight = |i: usize| -> f64 {
            if n < 2 {
                return 0.0;
            }
            let left = if i > 0 { phi[i] - phi[i - 1] } else { 0.0 };
            let right = if i + 1 < n { phi[i + 1] - phi[i] } else { 0.0 };
            (left + right) / 2.0
        };
        let cos_phi: Vec<f64> = phi.iter().map(|p| p.cos()).collect();
        let sin_phi: Vec<f64> = phi.iter().map(|p| p.sin()).collect();
        let weighted_cos = (0..n).map(|i| weight(i) * cos_phi[i]).collect();
        let weighted_sin = (0..n).map(|i| weight(i) * sin_phi[i]).collect();
        Self {
            phi,
            cos_phi,
            sin_phi,
            weighted_cos,
            weighted_sin,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.phi.len()
    }

    /// Whether the axis has no samples.
    pub fn is_empty(&self) -> bool {
        self.phi.is_empty()
    }

    /// The sampling angles in radians.
    pub fn angles(&self) -> &[f64] {
        &self.phi
    }
}

/// Which sample an edge of the field is counted at.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EdgeRule {
    /// Forward circular differences: an edge between samples `i` and `i + 1` counts at `i` (the
    /// idealised model and its reference).
    #[default]
    Forward,
    /// As the robots' onboard code: forward, except backward differences when the first sample is
    /// set and the last is not.
    Onboard,
}

/// The four field quantities the model's equations need.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VisualTerms {
    /// `trapz(-V cos phi, phi)`.
    pub mass_cos: f64,
    /// `trapz(-V sin phi, phi)`.
    pub mass_sin: f64,
    /// `sum_i cos(phi_i) E_i^2`.
    pub edges_cos: f64,
    /// `sum_i sin(phi_i) E_i^2`.
    pub edges_sin: f64,
}

impl VisualTerms {
    /// Computes the terms of `field` sampled on `axis`.
    ///
    /// # Panics
    /// If `field` and `axis` differ in length (a programming error, not an input error).
    pub fn of(axis: &Axis, field: &[bool], edges: EdgeRule) -> Self {
        assert_eq!(
            axis.len(),
            field.len(),
            "visual field and its axis differ in length"
        );
        let n = field.len();
        let mut terms = VisualTerms::default();
        let backward = edges == EdgeRule::Onboard && n > 0 && field[0] && !field[n - 1];
        for i in 0..n {
            if field[i] {
                terms.mass_cos -= axis.weighted_cos[i];
                terms.mass_sin -= axis.weighted_sin[i];
            }
            let neighbour = match (backward, i) {
                (true, 0) => n - 1,
                (true, _) => i - 1,
                (false, _) if i + 1 < n => i + 1,
                (false, _) => 0,
            };
            if field[i] != field[neighbour] {
                terms.edges_cos += axis.cos_phi[i];
                terms.edges_sin += axis.sin_phi[i];
            }
        }
        terms
    }

    /// The terms from the field's set samples and its edge samples (where an edge counts under
    /// the field's [`EdgeRule`]), each given in increasing order: equal, bit for bit, to [`of`]
    /// on that field, at a cost of the set samples rather than the whole axis.
    ///
    /// [`of`]: VisualTerms::of
    pub fn from_samples(
        axis: &Axis,
        set: impl IntoIterator<Item = usize>,
        edges: impl IntoIterator<Item = usize>,
    ) -> Self {
        let mut terms = VisualTerms::default();
        for i in set {
            terms.mass_cos -= axis.weighted_cos[i];
            terms.mass_sin -= axis.weighted_sin[i];
        }
        for i in edges {
            terms.edges_cos += axis.cos_phi[i];
            terms.edges_sin += axis.sin_phi[i];
        }
        terms
    }
}

impl VisionParams {
    /// The speed change per unit time at speed `v`.
    pub fn dv(&self, v: f64, terms: &VisualTerms) -> f64 {
        self.gam * (self.v0 - v) + self.alp0 * (terms.mass_cos + self.alp1 * terms.edges_cos)
    }

    /// The heading change (turning command) of one cycle.
    pub fn dpsi(&self, terms: &VisualTerms) -> f64 {
        self.bet0 * (terms.mass_sin + self.bet1 * terms.edges_sin)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive_trapz(y: &[f64], x: &[f64]) -> f64 {
        (1..x.len())
            .map(|i| (x[i] - x[i - 1]) * (y[i] + y[i - 1]) / 2.0)
            .sum()
    }

    #[test]
    fn weighted_sums_equal_numpy_style_trapz() {
        let axis = Axis::linspace(-1.3, 2.1, 57);
        let field: Vec<bool> = (0..57).map(|i| (i * 7) % 5 < 2).collect();
        let terms = VisualTerms::of(&axis, &field, EdgeRule::Forward);
        let v: Vec<f64> = field.iter().map(|&b| b as u8 as f64).collect();
        let y_cos: Vec<f64> = axis
            .angles()
            .iter()
            .zip(&v)
            .map(|(p, v)| -v * p.cos())
            .collect();
        let y_sin: Vec<f64> = axis
            .angles()
            .iter()
            .zip(&v)
            .map(|(p, v)| -v * p.sin())
            .collect();
        assert!((terms.mass_cos - naive_trapz(&y_cos, axis.angles())).abs() < 1e-12);
        assert!((terms.mass_sin - naive_trapz(&y_sin, axis.angles())).abs() < 1e-12);
    }

    #[test]
    fn terms_from_the_set_and_edge_samples_equal_the_scan_bit_for_bit() {
        use std::f64::consts::PI;
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let bits =
            |t: VisualTerms| [t.mass_cos, t.mass_sin, t.edges_cos, t.edges_sin].map(f64::to_bits);
        for n in [1usize, 2, 5, 63, 64, 65, 320, 427] {
            let axis = Axis::linspace(-PI, PI, n);
            for density in [0u64, 1, 3, 7, 8] {
                let field: Vec<bool> = (0..n).map(|_| next() % 8 < density).collect();
                let set = (0..n).filter(|&i| field[i]);
                let edges = (0..n).filter(|&i| field[i] != field[(i + 1) % n]);
                assert_eq!(
                    bits(VisualTerms::from_samples(&axis, set, edges)),
                    bits(VisualTerms::of(&axis, &field, EdgeRule::Forward)),
                    "n {n}, density {density}"
                );
            }
        }
    }

    #[test]
    fn edges_are_circular_and_counted_once() {
        let axis = Axis::linspace(-1.0, 1.0, 5);
        // 0 1 1 0 0: transitions after index 0 and after index 2.
        let terms = VisualTerms::of(&axis, &[false, true, true, false, false], EdgeRule::Forward);
        let phi = axis.angles();
        assert!((terms.edges_cos - (phi[0].cos() + phi[2].cos())).abs() < 1e-15);
        // 1 0 0 0 0: transitions after index 0 and the wrap from index 4 back to 0.
        let one = [true, false, false, false, false];
        let terms = VisualTerms::of(&axis, &one, EdgeRule::Forward);
        assert!((terms.edges_sin - (phi[0].sin() + phi[4].sin())).abs() < 1e-15);
        // Onboard, V_0 = 1 and V_4 = 0 mean backward differences: the edges land on index 1
        // (after the set sample) and index 0 (the wrap from index 4).
        let terms = VisualTerms::of(&axis, &one, EdgeRule::Onboard);
        assert!((terms.edges_sin - (phi[0].sin() + phi[1].sin())).abs() < 1e-15);
        // 0 0 0 0 1: forward differences under both rules, the wrap edge on the last index.
        for rule in [EdgeRule::Forward, EdgeRule::Onboard] {
            let terms = VisualTerms::of(&axis, &[false, false, false, false, true], rule);
            assert!((terms.edges_sin - (phi[3].sin() + phi[4].sin())).abs() < 1e-15);
        }
        let empty = VisualTerms::of(&axis, &[false; 5], EdgeRule::Forward);
        assert_eq!(empty, VisualTerms::default());
    }

    #[test]
    fn a_set_run_integrates_like_a_rectangle_sum() {
        // For a run of ones strictly inside the axis, trapz(V cos) = dphi * sum cos over the run.
        let axis = Axis::linspace(-2.0, 2.0, 401);
        let dphi = 0.01;
        let mut field = vec![false; 401];
        for f in &mut field[150..=250] {
            *f = true;
        }
        let expected: f64 = (150..=250).map(|i| (axis.angles()[i]).cos() * dphi).sum();
        let terms = VisualTerms::of(&axis, &field, EdgeRule::Forward);
        assert!((terms.mass_cos + expected).abs() < 1e-12);
    }
}
