//! A uniform grid over points in the plane, for "who is within r of here" in time that grows with
//! the answer rather than with the swarm.

/// Points binned into square cells; queries visit only the cells a disc overlaps.
///
/// Answers come in a fixed order (cell by cell, and within a cell in the order the points were
/// given), so that whatever consumes them stays deterministic.
#[derive(Clone, Debug)]
pub struct NeighbourGrid {
    cell: f64,
    origin: [f64; 2],
    columns: usize,
    rows: usize,
    /// Start of each cell's entries in `entries` (one more than the cells).
    starts: Vec<usize>,
    /// Indices of the points, grouped by cell.
    entries: Vec<usize>,
    points: Vec<[f64; 2]>,
}

impl NeighbourGrid {
    /// Bins `points` (indexed by their position in the slice) into cells of side `cell` m.
    /// Non-finite points are left out of every answer.
    pub fn new(points: &[[f64; 2]], cell: f64) -> Self {
        assert!(cell > 0.0 && cell.is_finite(), "grid cell {cell} m");
        let mut cell = cell;
        let finite = || {
            points
                .iter()
                .filter(|p| p[0].is_finite() && p[1].is_finite())
        };
        let lo = finite().fold([f64::MAX, f64::MAX], |m, p| {
            [m[0].min(p[0]), m[1].min(p[1])]
        });
        let hi = finite().fold([f64::MIN, f64::MIN], |m, p| {
            [m[0].max(p[0]), m[1].max(p[1])]
        });
        let (origin, columns, rows) = if lo[0] > hi[0] {
            ([0.0, 0.0], 1, 1)
        } else {
            // Far-flung points coarsen the grid rather than fill memory with empty cells.
            let cap = 4 * points.len() + 1024;
            loop {
                let span = |k: usize| ((hi[k] - lo[k]) / cell).floor() as usize + 1;
                if span(0).saturating_mul(span(1)) <= cap {
                    break (lo, span(0), span(1));
                }
                cell *= 2.0;
            }
        };
        let mut grid = Self {
            cell,
            origin,
            columns,
            rows,
            starts: vec![0; columns * rows + 1],
            entries: Vec::with_capacity(points.len()),
            points: points.to_vec(),
        };
        let cells: Vec<Option<usize>> = points.iter().map(|p| grid.cell_of(*p)).collect();
        for c in cells.iter().flatten() {
            grid.starts[c + 1] += 1;
        }
        for k in 1..grid.starts.len() {
            grid.starts[k] += grid.starts[k - 1];
        }
        let mut fill = grid.starts.clone();
        grid.entries.resize(grid.starts[columns * rows], 0);
        for (index, c) in cells.iter().enumerate() {
            if let Some(c) = c {
                grid.entries[fill[*c]] = index;
                fill[*c] += 1;
            }
        }
        grid
    }

    fn cell_of(&self, p: [f64; 2]) -> Option<usize> {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return None;
        }
        let column = (((p[0] - self.origin[0]) / self.cell).floor() as usize).min(self.columns - 1);
        let row = (((p[1] - self.origin[1]) / self.cell).floor() as usize).min(self.rows - 1);
        Some(row * self.columns + column)
    }

    /// Calls `visit(index, squared distance)` for every point within `radius` of `centre`
    /// (inclusive).
    pub fn for_each_within(
        &self,
        centre: [f64; 2],
        radius: f64,
        mut visit: impl FnMut(usize, f64),
    ) {
        if radius.is_nan() || radius < 0.0 || self.entries.is_empty() {
            return;
        }
        let range = |c: f64, o: f64, n: usize| {
            let lo = ((c - radius - o) / self.cell).floor();
            let hi = ((c + radius - o) / self.cell).floor();
            if hi < 0.0 || lo > (n - 1) as f64 {
                return None;
            }
            Some((lo.max(0.0) as usize, (hi as usize).min(n - 1)))
        };
        let (Some((c0, c1)), Some((r0, r1))) = (
            range(centre[0], self.origin[0], self.columns),
            range(centre[1], self.origin[1], self.rows),
        ) else {
            return;
        };
        let limit = radius * radius;
        for row in r0..=r1 {
            for column in c0..=c1 {
                let c = row * self.columns + column;
                for &index in &self.entries[self.starts[c]..self.starts[c + 1]] {
                    let p = self.points[index];
                    let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
                    let d2 = dx * dx + dy * dy;
                    if d2 <= limit {
                        visit(index, d2);
                    }
                }
            }
        }
    }

    /// Indices of the points within `radius` of `centre`, in increasing order.
    pub fn within(&self, centre: [f64; 2], radius: f64) -> Vec<usize> {
        let mut found = Vec::new();
        self.for_each_within(centre, radius, |i, _| found.push(i));
        found.sort_unstable();
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(points: &[[f64; 2]], c: [f64; 2], r: f64) -> Vec<usize> {
        (0..points.len())
            .filter(|&i| (points[i][0] - c[0]).powi(2) + (points[i][1] - c[1]).powi(2) <= r * r)
            .collect()
    }

    #[test]
    fn answers_match_the_all_pairs_search() {
        // A deterministic scatter with clumps, exact duplicates and a point far away.
        let mut points: Vec<[f64; 2]> = (0..500)
            .map(|i| {
                let t = i as f64;
                [
                    (t * 0.618).fract() * 30.0 - 5.0,
                    (t * 0.414).fract() * 20.0 + 3.0,
                ]
            })
            .collect();
        points.extend([[1.0, 4.0], [1.0, 4.0], [250.0, -90.0]]);
        for cell in [0.3, 1.0, 4.5, 100.0] {
            let grid = NeighbourGrid::new(&points, cell);
            for (k, &c) in points.iter().enumerate().step_by(7) {
                for r in [0.0, 0.5, 2.0, 4.5, 40.0] {
                    assert_eq!(
                        grid.within(c, r),
                        brute(&points, c, r),
                        "cell {cell} point {k} r {r}"
                    );
                }
            }
            // Centres off the grid.
            for c in [[-100.0, -100.0], [400.0, 0.0], [10.0, 300.0]] {
                assert_eq!(grid.within(c, 5.0), brute(&points, c, 5.0));
                assert_eq!(grid.within(c, 1000.0), brute(&points, c, 1000.0));
            }
        }
    }

    #[test]
    fn non_finite_points_and_empty_sets_answer_nothing() {
        let points = [[f64::NAN, 0.0], [1.0, 1.0], [f64::INFINITY, 2.0]];
        let grid = NeighbourGrid::new(&points, 1.0);
        assert_eq!(grid.within([1.0, 1.0], 1e9), vec![1]);
        assert!(
            NeighbourGrid::new(&[], 1.0)
                .within([0.0, 0.0], 5.0)
                .is_empty()
        );
        assert!(grid.within([1.0, 1.0], f64::NAN).is_empty());
    }

    #[test]
    fn far_flung_points_coarsen_the_grid_instead_of_filling_memory() {
        let points = [[0.0, 0.0], [1e12, -1e12], [0.5, 0.0]];
        let grid = NeighbourGrid::new(&points, 0.1);
        assert!(grid.columns * grid.rows <= 4 * points.len() + 1024);
        assert_eq!(grid.within([0.0, 0.0], 1.0), vec![0, 2]);
        assert_eq!(grid.within([1e12, -1e12], 1.0), vec![1]);
    }
}
