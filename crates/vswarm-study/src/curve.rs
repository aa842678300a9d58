//! The optimum of a swept gain from a fitted curve instead of the best grid mean.
//!
//! The fit is a local quadratic regression (LOESS of degree 2) of the metric's means over
//! repetitions against `u = asinh(x / s)`, with `s` the smallest positive grid value. The
//! report's grids are log-spaced from a first step `s` upwards and include 0; `u` is about
//! `ln(2 x / s)` for `x >> s` and linear near 0, so the grid is about evenly spaced in `u` and a
//! peak's width is measured in ratios of the gain, as the paper's question (by what factor the
//! robots' optimum is larger) asks. Each local fit uses the nearest `SPAN` of the grid points with
//! tricube weights and counts of repetitions as weights; a quadratic is the lowest degree with a
//! peak of its own, and the locality keeps a skewed curve from being forced symmetric. The
//! optimum is the argmax of the fit on a fine grid in `u` between the ends of the sweep.

/// Fraction of the grid points each local fit uses (at least `MIN_POINTS`).
pub const SPAN: f64 = 0.5;
/// The fewest points a local quadratic is fitted to.
pub const MIN_POINTS: usize = 4;
/// Points of the fine grid the fitted curve's argmax is taken on.
pub const FINE_POINTS: usize = 241;

/// The transform of the gain that makes the report's grids about evenly spaced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainScale {
    /// The smallest positive grid value.
    pub step: f64,
}

impl GainScale {
    /// The scale of `grid`; `None` without a positive value.
    pub fn of(grid: &[f64]) -> Option<Self> {
        grid.iter()
            .copied()
            .filter(|&x| x > 0.0 && x.is_finite())
            .min_by(f64::total_cmp)
            .map(|step| Self { step })
    }

    pub fn to_u(self, x: f64) -> f64 {
        (x / self.step).asinh()
    }

    pub fn from_u(self, u: f64) -> f64 {
        self.step * u.sinh()
    }
}

/// A local quadratic fit of `means` (NaN where a value has none) over `grid`, each weighted by
/// its `counts` of repetitions.
pub struct LocalQuadratic {
    scale: GainScale,
    u: Vec<f64>,
    y: Vec<f64>,
    w: Vec<f64>,
}

impl LocalQuadratic {
    /// `None` with fewer than `MIN_POINTS` grid values that have a mean.
    pub fn fit(grid: &[f64], means: &[f64], counts: &[f64]) -> Option<Self> {
        let scale = GainScale::of(grid)?;
        let (mut u, mut y, mut w) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..grid.len() {
            if means[i].is_finite() && counts[i] > 0.0 {
                u.push(scale.to_u(grid[i]));
                y.push(means[i]);
                w.push(counts[i]);
            }
        }
        (u.len() >= MIN_POINTS).then_some(Self { scale, u, y, w })
    }

    /// The fitted value at gain `x`.
    pub fn at(&self, x: f64) -> f64 {
        self.at_u(self.scale.to_u(x))
    }

    fn at_u(&self, at: f64) -> f64 {
        let n = self.u.len();
        let k = ((SPAN * n as f64).ceil() as usize).clamp(MIN_POINTS, n);
        let mut distances: Vec<f64> = self.u.iter().map(|u| (u - at).abs()).collect();
        distances.sort_by(f64::total_cmp);
        // A little past the k-th nearest, so that it keeps a weight.
        let reach = distances[k - 1] * 1.0001 + 1e-12;
        // Weighted least squares of y on (1, d, d^2), d = u - at: the fit at `at` is the intercept.
        let mut m = [[0.0f64; 3]; 3];
        let mut b = [0.0f64; 3];
        for i in 0..n {
            let d = self.u[i] - at;
            let r = d.abs() / reach;
            if r >= 1.0 {
                continue;
            }
            let weight = self.w[i] * (1.0 - r.powi(3)).powi(3);
            let basis = [1.0, d, d * d];
            for row in 0..3 {
                for col in 0..3 {
                    m[row][col] += weight * basis[row] * basis[col];
                }
                b[row] += weight * basis[row] * self.y[i];
            }
        }
        solve3(m, b).map_or(f64::NAN, |c| c[0])
    }

    /// The gain where the fitted curve is highest (lowest if not `max`) between the grid's ends.
    pub fn optimum(&self, max: bool) -> Option<f64> {
        let lo = self.u.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self.u.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let best = (0..FINE_POINTS)
            .map(|j| lo + (hi - lo) * j as f64 / (FINE_POINTS - 1) as f64)
            .map(|u| (u, self.at_u(u)))
            .filter(|(_, v)| v.is_finite())
            .max_by(|a, b| {
                let ord = a.1.total_cmp(&b.1);
                if max { ord } else { ord.reverse() }
            })?;
        Some(self.scale.from_u(best.0))
    }
}

/// Solves the 3 x 3 system by Gaussian elimination with partial pivoting; `None` if singular.
fn solve3(mut m: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    let scale = m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    for col in 0..3 {
        let pivot = (col..3).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[pivot][col].abs() <= 1e-12 * scale.max(f64::MIN_POSITIVE) {
            return None;
        }
        m.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = m[col];
        for row in col + 1..3 {
            let f = m[row][col] / pivot_row[col];
            for (cell, above) in m[row].iter_mut().zip(&pivot_row).skip(col) {
                *cell -= f * above;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let rest: f64 = (row + 1..3).map(|k| m[row][k] * x[k]).sum();
        x[row] = (b[row] - rest) / m[row][row];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quadratic_in_u_is_fitted_exactly_and_its_peak_found() {
        let grid = [0.0, 0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.75, 2.5, 4.0];
        let scale = GainScale::of(&grid).unwrap();
        let peak_u = scale.to_u(0.9);
        let means: Vec<f64> = grid
            .iter()
            .map(|&x| 0.6 - 0.05 * (scale.to_u(x) - peak_u).powi(2))
            .collect();
        let fit = LocalQuadratic::fit(&grid, &means, &[10.0; 10]).unwrap();
        for (&x, &m) in grid.iter().zip(&means) {
            assert!((fit.at(x) - m).abs() < 1e-9, "{x}: {} vs {m}", fit.at(x));
        }
        let found = fit.optimum(true).unwrap();
        // The fine grid's resolution in u is (u(4) - u(0)) / 240.
        assert!((scale.to_u(found) - peak_u).abs() < 0.01, "{found}");
        // A minimum of the mirrored curve is the same place.
        let flipped: Vec<f64> = means.iter().map(|m| -m).collect();
        let fit = LocalQuadratic::fit(&grid, &flipped, &[10.0; 10]).unwrap();
        assert!((scale.to_u(fit.optimum(false).unwrap()) - peak_u).abs() < 0.01);
    }

    #[test]
    fn the_scale_is_linear_near_zero_and_logarithmic_far_out() {
        let s = GainScale { step: 0.1 };
        assert_eq!(s.to_u(0.0), 0.0);
        assert!((s.from_u(s.to_u(1.75)) - 1.75).abs() < 1e-12);
        // Doubling the gain far out adds about ln 2.
        assert!((s.to_u(4.0) - s.to_u(2.0) - 2f64.ln()).abs() < 0.01);
        assert_eq!(GainScale::of(&[0.0, -1.0]), None);
        assert!(LocalQuadratic::fit(&[0.0, 1.0, 2.0], &[0.1, 0.2, 0.3], &[1.0; 3]).is_none());
        assert!(
            solve3(
                [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]],
                [1.0; 3]
            )
            .is_none()
        );
    }
}
