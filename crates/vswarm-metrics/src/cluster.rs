//! The largest polarised cluster: Ward linkage on a dissimilarity of heading and distance.

use kodama::{Method, linkage};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::hypot::hypot_into;
use crate::space::Space;

/// How two agents' dissimilarity combines their headings `n_i`, `n_j` and distance `d_ij`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Dissimilarity {
    /// The simulation analysis: `((1 - |n_i + n_j| / 2) + d_ij / d_max) / 2`, `d_max` as the
    /// [`DistanceScale`] says.
    Simulation(DistanceScale),
    /// The robot analysis: `1 - sqrt((1 - d_ij / r_max) (n_i . n_j + 1) / 2)` with `r_max` the
    /// largest extent of the arena seen in the data.
    Robot { r_max: f64 },
}

vswarm_spec::named_enum! {
    /// What distances are divided by in the simulation dissimilarity.
    pub enum DistanceScale {
        /// Half the arena's diagonal, on the torus and between walls alike: what the paper's
        /// reference analysis does (the default, so that the paper's figures compare).
        HalfDiagonal = "half-diagonal",
        /// The largest possible distance of the space: the diagonal between walls, half of it
        /// on the torus (minimum-image distances).
        MaxDistance = "max-distance",
    }
    old names { "HalfDiagonal" => "half-diagonal", "MaxDistance" => "max-distance" }
    default HalfDiagonal
}

impl DistanceScale {
    /// The distance that scales `space`'s distances to about 0..1.
    pub fn of(self, space: &Space) -> f64 {
        match (self, *space) {
            (DistanceScale::MaxDistance, _) => space.max_distance(),
            (DistanceScale::HalfDiagonal, Space::Bounded { width, height })
            | (DistanceScale::HalfDiagonal, Space::Torus { width, height }) => {
                width.hypot(height) / 2.0
            }
        }
    }
}

vswarm_spec::named_enum! {
    /// What Ward's method is given.
    pub enum WardInput {
        /// The N x N dissimilarity matrix's rows as N observation vectors, clustered by the
        /// Euclidean distance between rows: what the paper's reference analysis does for its
        /// simulations (the idealised model's default).
        RowsAsObservations = "rows",
        /// The dissimilarities themselves, as a precomputed condensed matrix (the robots'
        /// default).
        Precomputed = "precomputed",
    }
    old names { "RowsAsObservations" => "rows", "Precomputed" => "precomputed" }
    default RowsAsObservations
}

/// Settings of the cluster metric.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClusterConfig {
    pub dissimilarity: Dissimilarity,
    /// Cut height of the dendrogram: agents merged at or below it form one cluster.
    pub threshold: f64,
    pub input: WardInput,
}

impl ClusterConfig {
    /// The simulation figures' metric: threshold 0.275.
    pub fn simulation() -> Self {
        Self {
            dissimilarity: Dissimilarity::Simulation(DistanceScale::default()),
            threshold: 0.275,
            input: WardInput::default(),
        }
    }

    /// The robot figures' metric: threshold 0.1653 on the dissimilarities themselves.
    ///
    /// How the robot analysis fed Ward's method is not published; cut at 0.1653, the rows form splits
    /// even an aligned 2 x 5 group 0.4 m apart (the rows' Euclidean distances are several times the
    /// entries), so the robot variant defaults to the precomputed form.
    pub fn robot(r_max: f64) -> Self {
        Self {
            dissimilarity: Dissimilarity::Robot { r_max },
            threshold: 0.1653,
            input: WardInput::Precomputed,
        }
    }
}

/// Size of the largest cluster when the Ward dendrogram is cut at the configured threshold.
pub fn largest_cluster(
    positions: &[[f64; 2]],
    headings: &[f64],
    space: &Space,
    config: &ClusterConfig,
) -> usize {
    largest_cluster_of(
        &mut pair_distances(positions, space),
        headings,
        space,
        config,
    )
}

/// [`largest_cluster`] from the pairs' distances ([`pair_distances`]), which it overwrites with
/// the pairs' dissimilarities.
pub(crate) fn largest_cluster_of(
    pairs: &mut [f64],
    headings: &[f64],
    space: &Space,
    config: &ClusterConfig,
) -> usize {
    let n = headings.len();
    if n < 2 {
        return n;
    }
    dissimilarities_in_place(pairs, headings, space, config.dissimilarity);
    match config.input {
        WardInput::Precomputed => largest_ward_cluster(pairs, n, config.threshold),
        WardInput::RowsAsObservations => {
            largest_ward_cluster(&mut rows_as_observations(pairs, n), n, config.threshold)
        }
    }
}

/// Swarms from this size on have their pairs worked on in parallel.
const PARALLEL_FROM: usize = 128;

/// Pairs of one row worked on together: the displacements are gathered on the stack and their
/// lengths taken in one vectorised pass.
const CHUNK: usize = 64;

/// The distances of all pairs `i < j`, row by row (a condensed matrix). Rows are computed in
/// parallel for large swarms; every entry is the same whatever the thread count.
pub(crate) fn pair_distances(positions: &[[f64; 2]], space: &Space) -> Vec<f64> {
    let mut pairs = Vec::new();
    pair_distances_into(positions, space, &mut pairs);
    pairs
}

/// [`pair_distances`] into `pairs`, reusing its allocation.
pub(crate) fn pair_distances_into(positions: &[[f64; 2]], space: &Space, pairs: &mut Vec<f64>) {
    let n = positions.len();
    pairs.clear();
    pairs.resize(n * n.saturating_sub(1) / 2, 0.0);
    for_each_row(pairs, n, |i, row| {
        let a = positions[i];
        let (mut dx, mut dy) = ([0.0; CHUNK], [0.0; CHUNK]);
        for (c, out) in row.chunks_mut(CHUNK).enumerate() {
            let first = i + 1 + c * CHUNK;
            for (k, b) in positions[first..first + out.len()].iter().enumerate() {
                [dx[k], dy[k]] = space.displacement(a, *b);
            }
            hypot_into(&dx[..out.len()], &dy[..out.len()], out);
        }
    });
}

/// Calls `fill(i, row)` for every row `i` of the condensed matrix `condensed` of `n` (the
/// entries `(i, j)`, `j > i`), in parallel for large `n`.
fn for_each_row(condensed: &mut [f64], n: usize, fill: impl Fn(usize, &mut [f64]) + Sync) {
    let mut rows: Vec<(usize, &mut [f64])> = Vec::with_capacity(n);
    let mut rest = condensed;
    for i in 0..n {
        let (row, tail) = rest.split_at_mut(n - 1 - i);
        rows.push((i, row));
        rest = tail;
    }
    if n < PARALLEL_FROM {
        rows.into_iter().for_each(|(i, row)| fill(i, row));
    } else {
        rows.into_par_iter().for_each(|(i, row)| fill(i, row));
    }
}

/// The full `n x n` matrix (zero diagonal) of a condensed one.
fn square_of(condensed: &[f64], n: usize) -> Vec<f64> {
    let mut matrix = vec![0.0; n * n];
    let mut k = 0;
    for i in 0..n {
        for j in i + 1..n {
            matrix[i * n + j] = condensed[k];
            matrix[j * n + i] = condensed[k];
            k += 1;
        }
    }
    matrix
}

/// Rows of the square matrix worked on together by [`rows_as_observations`]: each pass over a
/// row `k` serves this many rows `i`.
const ROWS_TOGETHER: usize = 8;

/// The condensed Euclidean distances between the rows of the full matrix of the condensed
/// `dissimilarity` (zero diagonal).
///
/// Entry `(i, j)` is `sqrt(sum_k (m_ik - m_jk)^2)` summed in increasing `k`; as the matrix is
/// symmetric, `m_jk = m_kj`, so the sums of one row `i` over all `j` advance together along the
/// contiguous row `k`, a loop the compiler vectorises without reordering any sum. Groups of
/// [`ROWS_TOGETHER`] rows run in parallel; every entry is the same whatever the thread count.
fn rows_as_observations(dissimilarity: &[f64], n: usize) -> Vec<f64> {
    let matrix = square_of(dissimilarity, n);
    let group = |first: usize| -> Vec<f64> {
        let rows = first..(first + ROWS_TOGETHER).min(n);
        let mut sums = vec![0.0f64; rows.len() * n];
        for k in 0..n {
            let row_k = &matrix[k * n..(k + 1) * n];
            for (i, sums) in rows.clone().zip(sums.chunks_exact_mut(n)) {
                let m_ik = matrix[i * n + k];
                for (sum, &m_kj) in sums[i + 1..].iter_mut().zip(&row_k[i + 1..]) {
                    let d = m_ik - m_kj;
                    *sum += d * d;
                }
            }
        }
        rows.zip(sums.chunks_exact(n))
            .flat_map(|(i, sums)| sums[i + 1..].iter().map(|s| s.sqrt()))
            .collect()
    };
    let firsts: Vec<usize> = (0..n).step_by(ROWS_TOGETHER).collect();
    let groups: Vec<Vec<f64>> = if n < PARALLEL_FROM {
        firsts.into_iter().map(group).collect()
    } else {
        firsts.into_par_iter().map(group).collect()
    };
    groups.concat()
}

/// Turns the condensed distances `pairs` into the pairs' dissimilarities, in place.
fn dissimilarities_in_place(
    pairs: &mut [f64],
    headings: &[f64],
    space: &Space,
    kind: Dissimilarity,
) {
    let n = headings.len();
    let (cos, sin): (Vec<f64>, Vec<f64>) = headings.iter().map(|h| (h.cos(), h.sin())).unzip();
    let scale = match kind {
        Dissimilarity::Simulation(scale) => scale.of(space),
        Dissimilarity::Robot { r_max } => r_max,
    };
    for_each_row(pairs, n, |i, row| {
        let (a0, a1) = (cos[i], sin[i]);
        let (b0, b1) = (&cos[i + 1..], &sin[i + 1..]);
        match kind {
            Dissimilarity::Simulation(_) => {
                let (mut sx, mut sy, mut length) = ([0.0; CHUNK], [0.0; CHUNK], [0.0; CHUNK]);
                for (c, out) in row.chunks_mut(CHUNK).enumerate() {
                    let (from, len) = (c * CHUNK, out.len());
                    for k in 0..len {
                        sx[k] = a0 + b0[from + k];
                        sy[k] = a1 + b1[from + k];
                    }
                    hypot_into(&sx[..len], &sy[..len], &mut length[..len]);
                    for (d, l) in out.iter_mut().zip(&length[..len]) {
                        let pair_polarization = l / 2.0;
                        *d = ((1.0 - pair_polarization) + *d / scale) / 2.0;
                    }
                }
            }
            Dissimilarity::Robot { .. } => {
                for ((d, &c), &s) in row.iter_mut().zip(b0).zip(b1) {
                    let dot = a0 * c + a1 * s;
                    let closeness = (1.0 - *d / scale).max(0.0);
                    *d = 1.0 - (closeness * (dot + 1.0) / 2.0).max(0.0).sqrt();
                }
            }
        }
    });
}

/// Largest flat cluster of a Ward dendrogram cut at `threshold` (scipy's `fcluster` with the
/// `distance` criterion).
fn largest_ward_cluster(condensed: &mut [f64], n: usize, threshold: f64) -> usize {
    let dendrogram = linkage(condensed, n, Method::Ward);
    let mut sizes = vec![1usize; n];
    let mut largest = 1;
    // Ward is monotone: a step at or below the threshold only merges clusters formed at or below it.
    for step in dendrogram.steps() {
        let size = sizes[step.cluster1] + sizes[step.cluster2];
        sizes.push(size);
        if step.dissimilarity <= threshold {
            largest = largest.max(size);
        }
    }
    largest
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The full matrix of the dissimilarities (zero diagonal).
    fn dissimilarity_matrix(
        positions: &[[f64; 2]],
        headings: &[f64],
        space: &Space,
        kind: Dissimilarity,
    ) -> Vec<f64> {
        let mut condensed = pair_distances(positions, space);
        dissimilarities_in_place(&mut condensed, headings, space, kind);
        square_of(&condensed, positions.len())
    }

    /// What Ward's method is given for the full matrix `m`.
    fn ward_input(m: &[f64], n: usize, input: WardInput) -> Vec<f64> {
        let upper: Vec<f64> = (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| m[i * n + j]))
            .collect();
        match input {
            WardInput::Precomputed => upper,
            WardInput::RowsAsObservations => rows_as_observations(&upper, n),
        }
    }
    use std::f64::consts::PI;

    const TORUS: Space = Space::Torus {
        width: 900.0,
        height: 900.0,
    };

    #[test]
    fn ward_heights_match_the_lance_williams_hand_computation() {
        // Points 0, 1, 5, 6 on a line: pairs merge at 1; the two pairs, centroids 0.5 and 5.5, at
        // sqrt(2 * 2 * 2 / 4) * 5 = 7.071.
        let pos = [0.0, 1.0, 5.0, 6.0];
        let condensed: Vec<f64> = (0..4)
            .flat_map(|i| (i + 1..4).map(move |j| pos[j] - pos[i]))
            .collect();
        let d = linkage(&mut condensed.clone(), 4, Method::Ward);
        let top = d.steps().last().unwrap().dissimilarity;
        assert!((top - 2f64.sqrt() * 5.0).abs() < 1e-9, "{top}");
        assert_eq!(largest_ward_cluster(&mut condensed.clone(), 4, 2.0), 2);
        assert_eq!(largest_ward_cluster(&mut condensed.clone(), 4, 7.0), 2);
        assert_eq!(largest_ward_cluster(&mut condensed.clone(), 4, 7.1), 4);
        assert_eq!(largest_ward_cluster(&mut condensed.clone(), 4, 0.5), 1);
    }

    #[test]
    fn an_aligned_compact_group_is_one_cluster_and_opposed_groups_split() {
        let positions: Vec<[f64; 2]> = (0..10)
            .map(|i| [400.0 + 20.0 * (i % 5) as f64, 400.0 + 20.0 * (i / 5) as f64])
            .collect();
        let aligned = vec![0.5; 10];
        for input in [WardInput::RowsAsObservations, WardInput::Precomputed] {
            let cfg = ClusterConfig {
                input,
                ..ClusterConfig::simulation()
            };
            assert_eq!(largest_cluster(&positions, &aligned, &TORUS, &cfg), 10);
            let opposed: Vec<f64> = (0..10).map(|i| if i < 5 { 0.0 } else { PI }).collect();
            assert_eq!(largest_cluster(&positions, &opposed, &TORUS, &cfg), 5);
        }
    }

    #[test]
    fn robot_variant_separates_distant_aligned_groups() {
        let arena = Space::Bounded {
            width: 9.0,
            height: 6.0,
        };
        let mut positions: Vec<[f64; 2]> = (0..5).map(|i| [1.0 + 0.1 * i as f64, 1.0]).collect();
        positions.extend((0..5).map(|i| [6.0 + 0.1 * i as f64, 5.0]));
        let headings = vec![1.0; 10];
        for input in [WardInput::RowsAsObservations, WardInput::Precomputed] {
            let cfg = ClusterConfig {
                input,
                ..ClusterConfig::robot(9.0)
            };
            assert_eq!(largest_cluster(&positions, &headings, &arena, &cfg), 5);
            let together: Vec<[f64; 2]> = (0..10).map(|i| [1.0 + 0.05 * i as f64, 1.0]).collect();
            assert_eq!(largest_cluster(&together, &headings, &arena, &cfg), 10);
        }
        // An aligned 2 x 5 flock 0.4 m apart: one cluster with the default (precomputed) input; the
        // rows form cut at the same height splits it.
        let flock: Vec<[f64; 2]> = (0..10)
            .map(|i| [1.0 + 0.4 * (i % 5) as f64, 2.0 + 0.4 * (i / 5) as f64])
            .collect();
        let robot = ClusterConfig::robot(9.0f64.hypot(6.0));
        let rows = ClusterConfig {
            input: WardInput::RowsAsObservations,
            ..robot
        };
        let (pre, by_rows) = (
            largest_cluster(&flock, &headings, &arena, &robot),
            largest_cluster(&flock, &headings, &arena, &rows),
        );
        assert!(
            pre == 10 && by_rows < 10,
            "precomputed {pre}, rows {by_rows}"
        );
    }

    #[test]
    fn walled_distances_are_scaled_by_half_the_diagonal_unless_asked_otherwise() {
        let walls = Space::Bounded {
            width: 900.0,
            height: 900.0,
        };
        let half = 900.0 * 2f64.sqrt() / 2.0;
        assert!((DistanceScale::HalfDiagonal.of(&walls) - half).abs() < 1e-9);
        assert!((DistanceScale::MaxDistance.of(&walls) - 2.0 * half).abs() < 1e-9);
        assert!((DistanceScale::MaxDistance.of(&TORUS) - half).abs() < 1e-9);
        // Two aligned agents 300 px apart: (0 + d / d_max) / 2.
        let pos = [[100.0, 100.0], [400.0, 100.0]];
        let m = |scale| {
            dissimilarity_matrix(&pos, &[0.0, 0.0], &walls, Dissimilarity::Simulation(scale))[1]
        };
        assert!((m(DistanceScale::HalfDiagonal) - 150.0 / half).abs() < 1e-12);
        assert!((m(DistanceScale::MaxDistance) - 75.0 / half).abs() < 1e-12);
        assert_eq!(
            ClusterConfig::simulation().dissimilarity,
            Dissimilarity::Simulation(DistanceScale::HalfDiagonal)
        );
    }

    /// Known answers, found missing by cargo-mutants (docs/testing.md): both dissimilarities of
    /// three agents worked by hand, and what Ward's method is given.
    #[test]
    fn dissimilarities_of_three_agents_by_hand() {
        use std::f64::consts::PI;
        let positions = [[0.0, 0.0], [3.0, 4.0], [0.0, 10.0]];
        let headings = [0.0, PI / 2.0, PI / 4.0];
        // Half the 30 x 40 m diagonal is 25 m; distances 5, 10 and sqrt(45).
        let space = Space::Bounded {
            width: 30.0,
            height: 40.0,
        };
        let check = |kind, upper: [f64; 3]| {
            let m = dissimilarity_matrix(&positions, &headings, &space, kind);
            let want = [
                [0.0, upper[0], upper[1]],
                [upper[0], 0.0, upper[2]],
                [upper[1], upper[2], 0.0],
            ];
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        (m[i * 3 + j] - want[i][j]).abs() < 1e-12,
                        "{kind:?} {i} {j}: {m:?}"
                    );
                }
            }
        };
        // ((1 - |n_i + n_j| / 2) + d / 25) / 2, e.g. ((1 - sqrt(2) / 2) + 0.2) / 2 for 0 and 1.
        check(
            Dissimilarity::Simulation(DistanceScale::HalfDiagonal),
            [
                0.24644660940672622,
                0.23806023374435664,
                0.17222431239434402,
            ],
        );
        // 1 - sqrt((1 - d / 20) (n_i . n_j + 1) / 2), e.g. 1 - sqrt(0.75 / 2) for 0 and 1.
        check(
            Dissimilarity::Robot { r_max: 20.0 },
            [0.38762756430420553, 0.3467185175618117, 0.24683143983270572],
        );
    }

    /// The rows' distances summed along each pair of rows, as the reference does.
    fn rows_directly(dissimilarity: &[f64], n: usize) -> Vec<f64> {
        let matrix = square_of(dissimilarity, n);
        let mut condensed = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                condensed.push(
                    (0..n)
                        .map(|k| (matrix[i * n + k] - matrix[j * n + k]).powi(2))
                        .sum::<f64>()
                        .sqrt(),
                );
            }
        }
        condensed
    }

    #[test]
    fn rows_advanced_together_equal_the_direct_sums_bit_for_bit() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [2usize, 3, 7, 8, 9, 17, 130, 200] {
            let condensed: Vec<f64> = (0..n * (n - 1) / 2).map(|_| next()).collect();
            let fast = rows_as_observations(&condensed, n);
            let direct = rows_directly(&condensed, n);
            assert_eq!(
                fast.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                direct.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                "n {n}"
            );
        }
    }

    #[test]
    fn ward_is_given_the_dissimilarities_or_the_distances_between_rows() {
        let m = [0.0, 1.0, 2.0, 1.0, 0.0, 4.0, 2.0, 4.0, 0.0];
        assert_eq!(ward_input(&m, 3, WardInput::Precomputed), [1.0, 2.0, 4.0]);
        let rows = ward_input(&m, 3, WardInput::RowsAsObservations);
        let want = [6f64.sqrt(), 17f64.sqrt(), 33f64.sqrt()];
        for (got, want) in rows.iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{rows:?}");
        }
    }

    #[test]
    fn fewer_than_two_agents_are_their_own_cluster_and_two_far_apart_are_two() {
        let space = Space::Bounded {
            width: 100.0,
            height: 100.0,
        };
        let config = ClusterConfig::robot(20.0);
        assert_eq!(largest_cluster(&[], &[], &space, &config), 0);
        assert_eq!(largest_cluster(&[[1.0, 1.0]], &[0.0], &space, &config), 1);
        let apart = [[1.0, 1.0], [60.0, 1.0]];
        assert_eq!(largest_cluster(&apart, &[0.0, 0.0], &space, &config), 1);
        let close = [[1.0, 1.0], [1.3, 1.0]];
        assert_eq!(largest_cluster(&close, &[0.0, 0.0], &space, &config), 2);
    }
}
