//! The perception validation: the same starts and seeds run under several vision sources, each
//! swarm metric's mean and 95 % bootstrap interval per source, and each source's paired
//! difference from the reference source (the real detector on rendered frames), as Markdown.
//!
//! Runs come as the reports of `vswarm-twin run --json`, one after another in one file per source;
//! the detection-level comparison, when given, as `vswarm-twin perception-check --json`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use vswarm_metrics::{Metric, SwarmSummary};

use crate::stats::bootstrap::{Resampler, interval, mean_intervals};
use crate::stats::{mean, sd};

/// The compared metrics, in the report's column order.
pub const VALIDATED: [Metric; 5] = [
    Metric::Polarization,
    Metric::MeanDistance,
    Metric::LargestCluster,
    Metric::Overlap,
    Metric::StandOff,
];

/// Stream of the report's resamples.
const SEED: u64 = 0x7a11d;

/// What the report reads of one run.
#[derive(Deserialize)]
struct RunLine {
    #[serde(flatten)]
    summary: SwarmSummary,
    seed: u64,
    simulated_s: f64,
    wall_s: f64,
}

/// One vision source's runs, by seed.
struct Source {
    label: String,
    file: PathBuf,
    /// Per seed: the metrics in [`VALIDATED`] order.
    runs: BTreeMap<u64, [f64; 5]>,
    wall_s: f64,
    simulated_s: f64,
}

fn metrics(s: &SwarmSummary) -> [f64; 5] {
    VALIDATED.map(|metric| metric.of(s).mean)
}

fn read_source(label: &str, file: &Path) -> Result<Source, String> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| format!("{}: cannot read: {e}", file.display()))?;
    let mut source = Source {
        label: label.to_string(),
        file: file.to_path_buf(),
        runs: BTreeMap::new(),
        wall_s: 0.0,
        simulated_s: 0.0,
    };
    let runs = serde_json::Deserializer::from_str(&text).into_iter::<RunLine>();
    for (k, run) in runs.enumerate() {
        let run = run.map_err(|e| {
            format!(
                "{}: run {} is not a `run --json` report with wall_s: {e}",
                file.display(),
                k + 1
            )
        })?;
        if source
            .runs
            .insert(run.seed, metrics(&run.summary))
            .is_some()
        {
            return Err(format!(
                "{}: run {} repeats seed {}",
                file.display(),
                k + 1,
                run.seed
            ));
        }
        source.wall_s += run.wall_s;
        source.simulated_s += run.simulated_s;
    }
    if source.runs.is_empty() {
        return Err(format!("{}: no runs", file.display()));
    }
    Ok(source)
}

/// The detection-level comparison as `perception-check --json` writes it.
#[derive(Deserialize)]
struct Check {
    fitted: vswarm_spec::Provenance,
    frames: usize,
    seed: u64,
    bins: Vec<CheckBin>,
    detector_false_positives_per_frame: f64,
    fitted_false_positives_per_frame: f64,
}

#[derive(Deserialize)]
struct CheckBin {
    height_from_px: f64,
    boxes: usize,
    detector_recall: f64,
    fitted_recall: f64,
    detector_offset_mean: [f64; 4],
    fitted_offset_mean: [f64; 4],
}

/// Bins of the detection check with fewer true boxes are listed but not judged.
const JUDGED_BOXES: usize = 100;

fn figure(x: f64) -> String {
    if !x.is_finite() {
        "-".into()
    } else if x.abs() >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.3}")
    }
}

fn with_interval(mean: f64, ci: Option<(f64, f64)>) -> String {
    match ci {
        Some((lo, hi)) => format!("{} [{}, {}]", figure(mean), figure(lo), figure(hi)),
        None => figure(mean),
    }
}

/// Writes the validation report to `out`: `reference` against every one of `others` on the seeds
/// they share, with `check` (a `perception-check --json` file) for the detection level.
pub fn write_validation(
    reference: (&str, &Path),
    others: &[(String, PathBuf)],
    check: Option<&Path>,
    out: &Path,
) -> Result<String, String> {
    let reference = read_source(reference.0, reference.1)?;
    let others: Vec<Source> = others
        .iter()
        .map(|(label, file)| read_source(label, file))
        .collect::<Result<_, _>>()?;
    let mut md = String::new();
    let _ = writeln!(md, "# Perception validation\n");
    let _ = writeln!(
        md,
        "Each vision source ran the same starts and seeds; the reference is `{}`. Means over \
         seeds with their 95 % bootstrap interval ({} resamples of the seeds); the metrics are \
         each run's means over its summary window.\n",
        reference.label,
        crate::stats::bootstrap::RESAMPLES
    );
    let _ = writeln!(md, "## Swarm metrics\n");
    let mut header = String::from("| source | runs |");
    let mut rule = String::from("|---|---|");
    for metric in VALIDATED {
        let _ = write!(header, " {} |", metric.label());
        rule.push_str("---|");
    }
    let _ = writeln!(md, "{header} cost (wall s per simulated s) |\n{rule}---|");
    for source in std::iter::once(&reference).chain(&others) {
        let reps: Vec<Vec<f64>> = source.runs.values().map(|m| m.to_vec()).collect();
        let intervals = mean_intervals(&reps, SEED);
        let _ = write!(md, "| {} | {} |", source.label, source.runs.len());
        for (k, ci) in intervals.iter().enumerate() {
            let column: Vec<f64> = reps.iter().map(|r| r[k]).collect();
            let _ = write!(md, " {} |", with_interval(mean(&column), *ci));
        }
        let cost = source.wall_s / source.simulated_s.max(1e-9);
        let _ = writeln!(md, " {} |", figure(cost));
    }
    let _ = writeln!(md, "\n## Each source against `{}`\n", reference.label);
    let _ = writeln!(
        md,
        "Paired differences (source minus reference) on the shared seeds, mean and 95 % \
         interval; the distance is the mean over metrics of |difference| in units of the \
         reference's spread over seeds.\n"
    );
    let mut header = String::from("| source | seeds |");
    let mut rule = String::from("|---|---|");
    for metric in VALIDATED {
        let _ = write!(header, " {} |", metric.label());
        rule.push_str("---|");
    }
    let _ = writeln!(md, "{header} distance |\n{rule}---|");
    let reference_sd: Vec<f64> = (0..VALIDATED.len())
        .map(|k| sd(&reference.runs.values().map(|m| m[k]).collect::<Vec<_>>()))
        .collect();
    let mut distances = Vec::new();
    for source in &others {
        let shared: Vec<u64> = source
            .runs
            .keys()
            .filter(|s| reference.runs.contains_key(s))
            .copied()
            .collect();
        let diffs: Vec<Vec<f64>> = shared
            .iter()
            .map(|s| {
                (0..VALIDATED.len())
                    .map(|k| source.runs[s][k] - reference.runs[s][k])
                    .collect()
            })
            .collect();
        let intervals = mean_intervals(&diffs, SEED);
        let _ = write!(md, "| {} | {} |", source.label, shared.len());
        let mut standardised = Vec::new();
        for (k, ci) in intervals.iter().enumerate() {
            let column: Vec<f64> = diffs.iter().map(|d| d[k]).collect();
            let m = mean(&column);
            let verdict = match ci {
                Some((lo, hi)) if *lo > 0.0 || *hi < 0.0 => " (differs)",
                _ => "",
            };
            let _ = write!(md, " {}{verdict} |", with_interval(m, *ci));
            if reference_sd[k] > 0.0 && m.is_finite() {
                standardised.push(m.abs() / reference_sd[k]);
            }
        }
        let distance = mean(&standardised);
        let resampled = resampled_distance(&diffs, &reference_sd);
        let _ = writeln!(md, " {} |", with_interval(distance, interval(&resampled)));
        distances.push((source.label.clone(), distance));
    }
    distances.sort_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((closest, d)) = distances.first() {
        let _ = writeln!(
            md,
            "\nClosest to `{}`: **{closest}** (distance {}). \"(differs)\" marks a metric whose \
             interval excludes 0: there the source and the reference differ; elsewhere the {} \
             seeds cannot tell them apart.",
            reference.label,
            figure(*d),
            reference.runs.len()
        );
        if let Some((second, d2)) = distances.get(1) {
            let _ = writeln!(md, "Next: {second} (distance {}).", figure(*d2));
        }
    }
    if let Some(path) = check {
        write_check(&mut md, path)?;
    }
    let _ = writeln!(md, "\n## Inputs\n");
    for source in std::iter::once(&reference).chain(&others) {
        let _ = writeln!(md, "- {}: `{}`", source.label, source.file.display());
    }
    crate::tables::write_atomically(out, &md)?;
    Ok(md)
}

/// The distance of each bootstrap resample of the paired differences.
fn resampled_distance(diffs: &[Vec<f64>], reference_sd: &[f64]) -> Vec<f64> {
    if diffs.is_empty() {
        return Vec::new();
    }
    let mut resampler = Resampler::new(diffs, SEED ^ 1);
    (0..crate::stats::bootstrap::RESAMPLES)
        .map(|_| {
            let means = resampler.resampled_means();
            let standardised: Vec<f64> = means
                .iter()
                .zip(reference_sd)
                .filter(|(m, s)| m.is_finite() && **s > 0.0)
                .map(|(m, s)| m.abs() / s)
                .collect();
            mean(&standardised)
        })
        .filter(|d| d.is_finite())
        .collect()
}

fn write_check(md: &mut String, path: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let check: Check = serde_json::from_str(&text).map_err(|e| {
        format!(
            "{}: not a `perception-check --json` report: {e}",
            path.display()
        )
    })?;
    let _ = writeln!(
        md,
        "\n## Detection level: the fitted oracle against the detector\n"
    );
    let p = &check.fitted;
    let _ = writeln!(
        md,
        "The fitted model was fitted by {} to `{}` (sha256 {}) on {} frames (seed {}, {}). It \
         stands for that detector model, not necessarily for the robots' own.\n",
        p.program, p.model_file, p.model_sha256, p.frames, p.seed, p.runtime
    );
    let _ = writeln!(
        md,
        "{} fresh frames (seed {}): recall of robots by the true box's height, and the mean \
         offsets of the found boxes' edges (xmin, ymin, xmax, ymax; x in true box widths, y in heights). Target: \
         recall within 0.05 per bin (bins of at least {JUDGED_BOXES} boxes judged).\n",
        check.frames, check.seed
    );
    let _ = writeln!(
        md,
        "| height from (px) | boxes | detector recall | fitted recall | gap | detector offsets | fitted offsets |\n|---|---|---|---|---|---|---|"
    );
    let offsets = |o: [f64; 4]| format!("{:+.2} {:+.2} {:+.2} {:+.2}", o[0], o[1], o[2], o[3]);
    let mut worst: Option<f64> = None;
    for b in &check.bins {
        let gap = (b.detector_recall - b.fitted_recall).abs();
        if b.boxes >= JUDGED_BOXES {
            worst = Some(worst.map_or(gap, |w| w.max(gap)));
        }
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {:.3} | {:.3}{} | {} | {} |",
            b.height_from_px,
            b.boxes,
            b.detector_recall,
            b.fitted_recall,
            gap,
            if b.boxes >= JUDGED_BOXES {
                ""
            } else {
                " (few)"
            },
            offsets(b.detector_offset_mean),
            offsets(b.fitted_offset_mean)
        );
    }
    let _ = writeln!(
        md,
        "\nLargest judged gap: {}. False positives per frame: detector {:.3}, fitted oracle {:.3}.",
        worst.map_or("-".into(), |w| format!("{w:.3}")),
        check.detector_false_positives_per_frame,
        check.fitted_false_positives_per_frame
    );
    Ok(())
}
