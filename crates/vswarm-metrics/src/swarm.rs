//! Instantaneous metrics of one snapshot of the swarm.

use parry2d_f64::math::Vector2;
use parry2d_f64::transformation::convex_hull;

use crate::cluster::pair_distances;
use crate::space::Space;

/// Polarization `|sum_i n_i| / N` of unit heading vectors; 0 for an empty swarm.
pub fn polarization(headings: &[f64]) -> f64 {
    if headings.is_empty() {
        return 0.0;
    }
    let (s, c) = headings
        .iter()
        .fold((0.0, 0.0), |(s, c), h| (s + h.sin(), c + h.cos()));
    s.hypot(c) / headings.len() as f64
}

/// Mean distance over all pairs; 0 with fewer than two agents.
pub fn mean_distance(positions: &[[f64; 2]], space: &Space) -> f64 {
    mean_of_pairs(&pair_distances(positions, space))
}

/// The mean of the pairs' distances (a condensed matrix), summed in order; 0 for no pairs.
pub(crate) fn mean_of_pairs(distances: &[f64]) -> f64 {
    if distances.is_empty() {
        return 0.0;
    }
    distances.iter().fold(0.0, |sum, d| sum + d) / distances.len() as f64
}

/// Fraction of agents that overlap at least one other (centre distance below `2 radius`).
pub fn overlap_fraction(positions: &[[f64; 2]], space: &Space, radius: f64) -> f64 {
    let n = positions.len();
    if n == 0 {
        return 0.0;
    }
    let mut overlapping = vec![false; n];
    for i in 0..n {
        for j in i + 1..n {
            if space.distance(positions[i], positions[j]) < 2.0 * radius {
                overlapping[i] = true;
                overlapping[j] = true;
            }
        }
    }
    overlapping.iter().filter(|&&o| o).count() as f64 / n as f64
}

/// Circularity RCA: convex hull area over the area of the circle whose diameter is the hull's
/// diameter `d`, i.e. `A / (pi d^2 / 4)`.
///
/// As in the paper's analysis, `d` is the largest distance between hull vertices that are not
/// adjacent, or between any two vertices for hulls of at most three. Positions on the torus are
/// unwrapped first. A degenerate hull (fewer than three agents, or all on a line) gives 0.
pub fn circularity(positions: &[[f64; 2]], space: &Space) -> f64 {
    let points: Vec<Vector2> = space
        .unwrapped(positions)
        .into_iter()
        .map(|[x, y]| Vector2::new(x, y))
        .collect();
    if points.len() < 3 {
        return 0.0;
    }
    let hull = convex_hull(&points);
    let k = hull.len();
    if k < 3 {
        return 0.0;
    }
    let area = (0..k)
        .map(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % k]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        .abs()
        / 2.0;
    let mut diameter: f64 = 0.0;
    for i in 0..k {
        for j in i + 1..k {
            let adjacent = j == i + 1 || (i == 0 && j == k - 1);
            if k <= 3 || !adjacent {
                diameter = diameter.max(hull[i].distance(hull[j]));
            }
        }
    }
    if diameter <= 0.0 || area <= 1e-12 * diameter * diameter {
        return 0.0;
    }
    area / (std::f64::consts::PI * diameter * diameter / 4.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Known answers, found missing by cargo-mutants (docs/testing.md): the hull's area over the
    /// area of the circle on its diameter.
    #[test]
    fn circularity_of_known_shapes() {
        let open = Space::Bounded {
            width: 100.0,
            height: 100.0,
        };
        let c = |points: &[[f64; 2]]| circularity(points, &open);
        let close = |got: f64, want: f64| (got - want).abs() < 1e-9;
        // A unit square (with an inner point): area 1, diameter the diagonal.
        let square = [
            [10.0, 10.0],
            [11.0, 10.0],
            [11.0, 11.0],
            [10.0, 11.0],
            [10.5, 10.5],
        ];
        assert!(close(c(&square), 2.0 / PI), "{}", c(&square));
        // An equilateral triangle of side 1: every pair counts, the diameter is a side.
        let h = 3f64.sqrt() / 2.0;
        let triangle = [[10.0, 10.0], [11.0, 10.0], [10.5, 10.0 + h]];
        assert!(close(c(&triangle), 3f64.sqrt() / PI), "{}", c(&triangle));
        // A regular hexagon of radius 1: area 3 sqrt(3) / 2, diameter 2.
        let hexagon: Vec<[f64; 2]> = (0..6)
            .map(|k| {
                let a = k as f64 * PI / 3.0;
                [20.0 + a.cos(), 20.0 + a.sin()]
            })
            .collect();
        assert!(
            close(c(&hexagon), 3.0 * 3f64.sqrt() / 2.0 / PI),
            "{}",
            c(&hexagon)
        );
        // A 2 x 1 rectangle: area 2, diameter sqrt(5).
        let rectangle = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]];
        assert!(
            close(c(&rectangle), 2.0 / (PI * 5.0 / 4.0)),
            "{}",
            c(&rectangle)
        );
        // A flat trapezoid whose longest distance is an edge: the reference analysis takes the
        // diameter over non-adjacent hull vertices only (here the two equal diagonals).
        let trapezoid = [[0.0, 0.0], [10.0, 0.0], [5.1, 0.5], [4.9, 0.5]];
        let diagonal = (5.1f64 * 5.1 + 0.25).sqrt();
        let want = 2.55 / (PI * diagonal * diagonal / 4.0);
        assert!(
            close(c(&trapezoid), want),
            "{} against {want}",
            c(&trapezoid)
        );
        // Fewer than three points, or all on a line: no area.
        assert_eq!(c(&[[1.0, 1.0], [2.0, 2.0]]), 0.0);
        assert_eq!(c(&[[1.0, 1.0], [2.0, 2.0], [3.0, 3.0], [4.0, 4.0]]), 0.0);
    }

    const OPEN: Space = Space::Bounded {
        width: 900.0,
        height: 900.0,
    };

    #[test]
    fn polarization_of_aligned_opposed_and_spread_headings() {
        assert!((polarization(&[0.3; 10]) - 1.0).abs() < 1e-12);
        assert!(polarization(&[0.0, PI]) < 1e-12);
        let spread: Vec<f64> = (0..8).map(|i| i as f64 * PI / 4.0).collect();
        assert!(polarization(&spread) < 1e-12);
        assert!((polarization(&[0.0, PI / 2.0]) - 2f64.sqrt() / 2.0).abs() < 1e-12);
    }

    #[test]
    fn mean_distance_and_overlap_count_all_pairs() {
        let p = [[0.0, 0.0], [3.0, 4.0], [0.0, 40.0]];
        let expected = (5.0 + 40.0 + (9.0f64 + 36.0 * 36.0).sqrt()) / 3.0;
        assert!((mean_distance(&p, &OPEN) - expected).abs() < 1e-12);
        // Agents 0 and 1 overlap (5 < 11); agent 2 overlaps nobody.
        assert!((overlap_fraction(&p, &OPEN, 5.5) - 2.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn circularity_of_a_regular_polygon_and_a_line() {
        // A regular hexagon of circumradius 1: area 3 sqrt(3) / 2, non-adjacent diameter 2.
        let hexagon: Vec<[f64; 2]> = (0..6)
            .map(|i| {
                let a = i as f64 * PI / 3.0;
                [100.0 + a.cos(), 100.0 + a.sin()]
            })
            .collect();
        let expected = (3.0 * 3f64.sqrt() / 2.0) / PI;
        assert!((circularity(&hexagon, &OPEN) - expected).abs() < 1e-9);
        let line: Vec<[f64; 2]> = (0..5).map(|i| [i as f64, 2.0 * i as f64]).collect();
        assert_eq!(circularity(&line, &OPEN), 0.0);
        // A square: area 1, diameter sqrt(2): 1 / (pi / 2).
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!((circularity(&square, &OPEN) - 2.0 / PI).abs() < 1e-9);
    }

    #[test]
    fn circularity_on_the_torus_unwraps_across_the_seam() {
        let torus = Space::Torus {
            width: 900.0,
            height: 900.0,
        };
        let square = [[895.0, 10.0], [5.0, 10.0], [5.0, 20.0], [895.0, 20.0]];
        assert!((circularity(&square, &torus) - 2.0 / PI).abs() < 1e-9);
    }

    /// Known answers, found missing by cargo-mutants (docs/testing.md).
    #[test]
    fn mean_distance_of_one_and_two_agents() {
        assert_eq!(mean_distance(&[[1.0, 1.0]], &OPEN), 0.0);
        assert_eq!(mean_distance(&[[1.0, 1.0], [4.0, 5.0]], &OPEN), 5.0);
    }

    #[test]
    fn discs_overlap_strictly_closer_than_two_radii() {
        // Radius 5: 10 apart touch without overlapping; 9 apart overlap.
        assert_eq!(
            overlap_fraction(&[[0.0, 0.0], [10.0, 0.0]], &OPEN, 5.0),
            0.0
        );
        assert_eq!(
            overlap_fraction(&[[0.0, 0.0], [9.0, 0.0], [30.0, 0.0]], &OPEN, 5.0),
            2.0 / 3.0
        );
    }

    #[test]
    fn circularity_skips_every_hull_edge_wherever_the_hull_starts() {
        // The flat trapezoid turned a quarter at a time and mirrored: its long edge lands in
        // every position of the hull's vertex order, the first-to-last pair among them.
        let trapezoid = [[0.0, 0.0], [10.0, 0.0], [5.1, 0.5], [4.9, 0.5]];
        let diagonal = (5.1f64 * 5.1 + 0.25).sqrt();
        let want = 2.55 / (PI * diagonal * diagonal / 4.0);
        for quarter in 0..4 {
            for mirror in [1.0, -1.0] {
                let (s, c) = (quarter as f64 * PI / 2.0).sin_cos();
                let turned: Vec<[f64; 2]> = trapezoid
                    .iter()
                    .map(|&[x, y]| [50.0 + mirror * (c * x - s * y), 50.0 + s * x + c * y])
                    .collect();
                let got = circularity(&turned, &OPEN);
                assert!(
                    (got - want).abs() < 1e-9,
                    "{quarter} {mirror}: {got} against {want}"
                );
            }
        }
    }

    #[test]
    fn a_hull_of_rounding_error_has_no_area() {
        // 100 m long and 1e-10 m off a line: area 5e-9 m^2, below 1e-12 of the squared diameter.
        let sliver = [[0.0, 0.0], [50.0, 1e-10], [100.0, 0.0]];
        assert_eq!(circularity(&sliver, &OPEN), 0.0);
    }
}
