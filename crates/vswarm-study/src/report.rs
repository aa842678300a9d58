//! The sim-to-real report: where a swept gain (beta0 by default) is optimal in the idealised
//! model, in the twin and in ablated twins, with the spread over repetitions, as Markdown with a
//! plot of polarization against the gain.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::bootstrap::{RESAMPLES, best, interval, mean_intervals, resampled_optima};
use crate::tables::{METRICS, Table, read_csv};

/// A 1-D sweep's outcome: per value of the gain, each metric's mean and std over repetitions,
/// and per repetition the polarization at each value.
struct Sweep1d {
    label: String,
    dir: PathBuf,
    values: Vec<f64>,
    /// Per metric stem: (means, stds) by value index.
    metrics: BTreeMap<&'static str, (Vec<f64>, Vec<f64>)>,
    /// Per repetition: polarization by value index.
    repetitions: Vec<Vec<f64>>,
    /// Per repetition: the run's seed by value index (NaN where there is no run). Read as
    /// numbers: equal seeds give equal numbers, which is all the pairing test needs.
    seeds: Vec<Vec<f64>>,
}

/// How each metric's optimum is chosen.
const BEST: [(&str, &str, bool); 4] = [
    ("polarization", "P", true),
    ("largest_cluster", "largest cluster", true),
    ("mean_distance", "mean distance", false),
    ("overlap_percent", "R_o", false),
];

fn read_sweep(label: &str, dir: &Path, parameter: &str) -> Result<Sweep1d, String> {
    let aggregate = read_csv(&dir.join("aggregate.csv"))?;
    let results = read_csv(&dir.join("results.csv"))?;
    let column = |table: &Table, name: &str, file: &str| -> Result<Vec<f64>, String> {
        table
            .column(name)
            .and_then(|c| c.numbers())
            .ok_or_else(|| format!("{}/{file}: no numeric column `{name}`", dir.display()))
    };
    let values = column(&aggregate, parameter, "aggregate.csv")?;
    let mut unique = values.clone();
    unique.sort_by(f64::total_cmp);
    unique.dedup();
    if unique.len() != values.len() {
        return Err(format!(
            "{}/aggregate.csv: `{parameter}` repeats, so another parameter is swept too; the \
             report compares 1-D sweeps of `{parameter}`",
            dir.display()
        ));
    }
    let mut metrics = BTreeMap::new();
    for stem in METRICS {
        metrics.insert(
            stem,
            (
                column(&aggregate, &format!("{stem}_mean"), "aggregate.csv")?,
                column(&aggregate, &format!("{stem}_std"), "aggregate.csv")?,
            ),
        );
    }
    let run_values = column(&results, parameter, "results.csv")?;
    let reps = column(&results, "repetition", "results.csv")?;
    let p = column(&results, "polarization", "results.csv")?;
    let run_seeds = column(&results, "seed", "results.csv")?;
    let rep_count = reps.iter().fold(0.0f64, |a, &b| a.max(b)) as usize + 1;
    let mut repetitions = vec![vec![f64::NAN; values.len()]; rep_count];
    let mut seeds = vec![vec![f64::NAN; values.len()]; rep_count];
    for i in 0..run_values.len() {
        let k = values
            .iter()
            .position(|&v| v == run_values[i])
            .ok_or_else(|| format!("{}: results and aggregate disagree", dir.display()))?;
        repetitions[reps[i] as usize][k] = p[i];
        seeds[reps[i] as usize][k] = run_seeds[i];
    }
    Ok(Sweep1d {
        label: label.to_string(),
        dir: dir.to_path_buf(),
        values,
        metrics,
        repetitions,
        seeds,
    })
}

impl Sweep1d {
    fn optimum(&self, stem: &str, max: bool) -> Option<(f64, f64, f64)> {
        let (means, stds) = &self.metrics[stem];
        best(means, max).map(|i| (self.values[i], means[i], stds[i]))
    }

    /// The P optimum of each bootstrap resample of the repetitions (stream `seed`).
    fn resampled_optima(&self, seed: u64) -> Vec<f64> {
        resampled_optima(&self.values, &self.repetitions, seed)
    }

    /// The polarization optimum of each repetition.
    fn optima_by_repetition(&self) -> Vec<f64> {
        self.repetitions
            .iter()
            .filter_map(|p| best(p, true).map(|i| self.values[i]))
            .collect()
    }
}

/// `a[j] - b[j]` of two sweeps' resampled optima.
fn differences(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// Whether two sweeps share their seeds: the same grid and number of repetitions, and the same
/// seed in every cell of every repetition, so that repetition r of one is repetition r of the
/// other under another setting.
fn paired(a: &Sweep1d, b: &Sweep1d) -> bool {
    a.values == b.values
        && a.seeds.len() == b.seeds.len()
        && a.seeds.iter().flatten().all(|s| s.is_finite())
        && a.seeds
            .iter()
            .flatten()
            .zip(b.seeds.iter().flatten())
            .all(|(x, y)| x == y)
        && a.seeds.iter().flatten().count() == b.seeds.iter().flatten().count()
}

/// The resampled shifts of `a`'s P optimum from `b`'s. Sweeps that share their seeds have their
/// repetitions resampled together (one stream, `b_stream`: the paired bootstrap); others each on
/// its own stream. Returns the shifts, whether they are paired, and for paired sweeps also the
/// shifts as if resampled independently (what pairing buys).
fn shift_draws(
    (a, a_stream): (&Sweep1d, u64),
    (b, b_stream): (&Sweep1d, u64),
) -> (Vec<f64>, bool, Option<Vec<f64>>) {
    let b_draws = b.resampled_optima(b_stream);
    let independent = differences(&a.resampled_optima(a_stream), &b_draws);
    if paired(a, b) {
        let together = differences(&a.resampled_optima(b_stream), &b_draws);
        (together, true, Some(independent))
    } else {
        (independent, false, None)
    }
}

/// The resampled shifts of `a`'s P optimum from `b`'s, a study of another model: equal seed
/// numbers drive other random streams there, so they are resampled independently.
fn cross_model_shift_draws(
    (a, a_stream): (&Sweep1d, u64),
    (b, b_stream): (&Sweep1d, u64),
) -> Vec<f64> {
    differences(&a.resampled_optima(a_stream), &b.resampled_optima(b_stream))
}

fn bracket(interval: Option<(f64, f64)>) -> String {
    interval.map_or("-".into(), |(lo, hi)| format!("[{lo}, {hi}]"))
}

/// Whether a difference's interval says `a` lies above or below `b`, in plain words.
fn verdict(interval: Option<(f64, f64)>, a: &str, b: &str) -> String {
    match interval {
        Some((lo, _)) if lo > 0.0 => format!("Established: {a} is larger than {b}."),
        Some((_, hi)) if hi < 0.0 => format!("Established: {a} is smaller than {b}."),
        Some(_) => format!("Not established: the interval includes 0, so {a} may equal {b}."),
        None => "No repetitions to resample.".into(),
    }
}

fn spread(optima: &[f64]) -> String {
    if optima.is_empty() {
        return "-".into();
    }
    let n = optima.len() as f64;
    let mean = optima.iter().sum::<f64>() / n;
    let sd = if optima.len() > 1 {
        (optima.iter().map(|o| (o - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    let list: Vec<String> = optima.iter().map(|o| format!("{o}")).collect();
    format!("{} (mean {mean:.3}, sd {sd:.3})", list.join(", "))
}

/// Writes the report on `parameter` to `out` (Markdown) with its plot beside it; returns the
/// Markdown.
pub fn write_report(
    parameter: &str,
    idealised: &Path,
    twin: &Path,
    ablations: &[(&str, &Path)],
    perceptions: &[(&str, &Path)],
    out: &Path,
) -> Result<String, String> {
    let ideal = read_sweep("idealised model", idealised, parameter)?;
    let twin = read_sweep("twin", twin, parameter)?;
    let read_all = |dirs: &[(&str, &Path)]| {
        dirs.iter()
            .map(|(label, dir)| read_sweep(label, dir, parameter))
            .collect::<Result<Vec<_>, _>>()
    };
    let ablated = read_all(ablations)?;
    let perceived = read_all(perceptions)?;

    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Where `{parameter}` is optimal: idealised model and twin\n"
    );
    let _ = writeln!(
        md,
        "Each row is one study's sweep of `{parameter}`; optima are the values with the best mean \
         over repetitions (highest P and largest cluster, lowest mean distance and R_o). \"Per \
         repetition\" lists the P optimum of each repetition alone; the interval is the 95 % \
         bootstrap interval of the P optimum ({RESAMPLES} resamples of the repetitions, with \
         replacement); the stand-off column is the percent of robot-time standing off at the P \
         optimum.\n"
    );
    let _ = writeln!(
        md,
        "| study | repetitions | P optimum | its 95 % interval | P there (mean ± sd) | P optimum per repetition | largest-cluster optimum | mean-distance optimum | R_o optimum | stand-off there (%) | results |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|");
    let sweeps: Vec<&Sweep1d> = std::iter::once(&ideal)
        .chain([&twin])
        .chain(&ablated)
        .chain(&perceived)
        .collect();
    // Each sweep its own resampling stream: the idealised model 0, the twin 1, ablations and
    // perception models after.
    let draws: Vec<Vec<f64>> = sweeps
        .iter()
        .enumerate()
        .map(|(k, sweep)| sweep.resampled_optima(k as u64))
        .collect();
    for (sweep, draws) in sweeps.iter().zip(&draws) {
        let cell = |stem: &str, max: bool| {
            sweep
                .optimum(stem, max)
                .map_or("-".into(), |(v, _, _)| format!("{v}"))
        };
        let (p_at, p_mean, p_sd) =
            sweep
                .optimum("polarization", true)
                .unwrap_or((f64::NAN, f64::NAN, f64::NAN));
        let stand_off = sweep
            .values
            .iter()
            .position(|&v| v == p_at)
            .map_or("-".into(), |i| {
                format!("{:.1}", sweep.metrics["stand_off_percent"].0[i])
            });
        let _ = writeln!(
            md,
            "| {} | {} | {p_at} | {} | {p_mean:.3} ± {p_sd:.3} | {} | {} | {} | {} | {stand_off} | `{}` |",
            sweep.label,
            sweep.repetitions.len(),
            bracket(interval(draws)),
            spread(&sweep.optima_by_repetition()),
            cell(BEST[1].0, BEST[1].2),
            cell(BEST[2].0, BEST[2].2),
            cell(BEST[3].0, BEST[3].2),
            sweep.dir.display()
        );
    }
    let ideal_best = ideal.optimum("polarization", true).map(|o| o.0);
    let twin_best = twin.optimum("polarization", true).map(|o| o.0);
    let _ = writeln!(md);
    match (ideal_best, twin_best) {
        (Some(i), Some(t)) => {
            let ratio = if i > 0.0 {
                format!("{:.2}", t / i)
            } else {
                "undefined (the idealised optimum is 0)".into()
            };
            let direction = if t > i {
                "larger than"
            } else if t < i {
                "smaller than"
            } else {
                "equal to"
            };
            let _ = writeln!(
                md,
                "The twin's P-optimal `{parameter}` ({t}) is {direction} the idealised model's \
                 ({i}); ratio twin / idealised: {ratio}.\n"
            );
            let shifts = cross_model_shift_draws((&twin, 1), (&ideal, 0));
            let _ = writeln!(
                md,
                "Shift twin minus idealised: {:+} (95 % bootstrap interval {}, the two resampled \
                 independently: the same seed drives other random streams in another model). {}\n",
                t - i,
                bracket(interval(&shifts)),
                verdict(
                    interval(&shifts),
                    "the twin's optimum",
                    "the idealised model's"
                )
            );
        }
        _ => {
            let _ = writeln!(md, "One of the sweeps has no finite polarization.\n");
        }
    }
    write_variants(
        &mut md,
        "Ablations",
        "Each ablation is the twin's sweep with one physical parameter changed",
        &ablated,
        2,
        (twin_best, &twin),
    );
    write_variants(
        &mut md,
        "Perception models",
        "Each row is the twin's sweep with the oracle's boxes drawn from another perception model \
         (the twin's own rows use the robot model's estimated detector, which stands for the \
         robots' own); a fitted model stands for the detector model it was fitted to, which need \
         not be the robots'",
        &perceived,
        2 + ablated.len() as u64,
        (twin_best, &twin),
    );
    let stem = out
        .file_stem()
        .map_or("report".into(), |s| s.to_string_lossy().into_owned());
    let png = out.with_file_name(format!("{stem}_polarization.png"));
    let svg = out.with_file_name(format!("{stem}_polarization.svg"));
    draw(
        BitMapBackend::new(&png, (900, 560)).into_drawing_area(),
        parameter,
        &sweeps,
    )
    .map_err(|e| format!("{}: {e}", png.display()))?;
    draw(
        SVGBackend::new(&svg, (900, 560)).into_drawing_area(),
        parameter,
        &sweeps,
    )
    .map_err(|e| format!("{}: {e}", svg.display()))?;
    let _ = writeln!(
        md,
        "![polarization against {parameter}]({})",
        png.file_name().expect("named").to_string_lossy()
    );
    crate::tables::write_atomically(out, &md)?;
    Ok(md)
}

/// A row group of sweeps compared with the twin's: each one's P optimum, its shift from the
/// twin's (`twin_best`: the twin's optimum) with the shift's interval (paired where they share
/// seeds, see [`shift_draws`]; `first_stream` is the group's first resampling stream), and
/// whether the shift is established.
fn write_variants(
    md: &mut String,
    title: &str,
    intro: &str,
    sweeps: &[Sweep1d],
    first_stream: u64,
    (twin_best, twin): (Option<f64>, &Sweep1d),
) {
    if sweeps.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "## {title}
"
    );
    let _ = writeln!(
        md,
        "{intro}; the shift is its P optimum minus the twin's. Studies that share the twin's seeds \
         are resampled together with it (paired); the last column is the interval the same \
         repetitions give when resampled independently.\n"
    );
    let _ = writeln!(
        md,
        "| study | repetitions | P optimum | shift | shift's 95 % interval | paired | P there | established | independent resamples' interval |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for (k, sweep) in sweeps.iter().enumerate() {
        let (at, mean, _) =
            sweep
                .optimum("polarization", true)
                .unwrap_or((f64::NAN, f64::NAN, f64::NAN));
        let shift = twin_best.map_or(f64::NAN, |t| at - t);
        let (draws, is_paired, independent) =
            shift_draws((sweep, first_stream + k as u64), (twin, 1));
        let shifts = interval(&draws);
        let _ = writeln!(
            md,
            "| {} | {} | {at} | {shift:+} | {} | {} | {mean:.3} | {} | {} |",
            sweep.label,
            sweep.repetitions.len(),
            bracket(shifts),
            if is_paired { "yes" } else { "no" },
            verdict(shifts, "its optimum", "the twin's"),
            independent.map_or("-".into(), |d| bracket(interval(&d)))
        );
    }
    let _ = writeln!(md);
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    parameter: &str,
    sweeps: &[&Sweep1d],
) -> Result<(), Box<dyn std::error::Error + 'static>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let x_hi = sweeps
        .iter()
        .flat_map(|s| s.values.iter().copied())
        .fold(0.0f64, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("polarization against {parameter} (band: 95 % bootstrap interval of the mean)"),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..x_hi * 1.05 + 1e-9, 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_desc(parameter)
        .y_desc("polarization P")
        .label_style(("sans-serif", 15))
        .draw()?;
    for (k, sweep) in sweeps.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let (means, _) = &sweep.metrics["polarization"];
        let bands = mean_intervals(&sweep.repetitions, k as u64);
        let mut order: Vec<usize> = (0..sweep.values.len()).collect();
        order.sort_by(|&a, &b| sweep.values[a].total_cmp(&sweep.values[b]));
        let point = |i: usize, upper: bool| {
            let (lo, hi) = bands[i].unwrap_or((means[i], means[i]));
            (sweep.values[i], if upper { hi } else { lo })
        };
        let outline: Vec<(f64, f64)> = order
            .iter()
            .map(|&i| point(i, true))
            .chain(order.iter().rev().map(|&i| point(i, false)))
            .filter(|p| p.1.is_finite())
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(outline, colour.mix(0.15))))?;
        let line: Vec<(f64, f64)> = order
            .iter()
            .map(|&i| (sweep.values[i], means[i]))
            .filter(|p| p.1.is_finite())
            .collect();
        chart
            .draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))?
            .label(sweep.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
            });
        chart.draw_series(line.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sweep over `values` whose repetition r has polarization `curve(r, i)` at value index i
    /// and seed `seed(r, i)`.
    fn sweep(
        values: &[f64],
        reps: usize,
        curve: impl Fn(usize, usize) -> f64,
        seed: impl Fn(usize, usize) -> f64,
    ) -> Sweep1d {
        let grid = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<f64>> {
            (0..reps)
                .map(|r| (0..values.len()).map(|i| f(r, i)).collect())
                .collect()
        };
        Sweep1d {
            label: "test".into(),
            dir: PathBuf::from("test"),
            values: values.to_vec(),
            metrics: BTreeMap::new(),
            repetitions: grid(&curve),
            seeds: grid(&seed),
        }
    }

    fn width(draws: &[f64]) -> f64 {
        let (lo, hi) = interval(draws).unwrap();
        hi - lo
    }

    #[test]
    fn sweeps_that_share_seeds_are_resampled_together_and_pairing_narrows_the_shift() {
        // Each repetition's curve peaks at a value index set by its seed's luck (the shared
        // start and noise); the variant is the same curve moved two grid steps up.
        let values: Vec<f64> = (0..9).map(f64::from).collect();
        let luck = |r: usize| ((r * 7919) % 5) as f64 - 2.0;
        let peak = |r: usize, i: usize, at: f64| -(i as f64 - at - luck(r)).powi(2);
        let base = sweep(&values, 10, |r, i| peak(r, i, 3.0), |r, _| r as f64);
        let moved = sweep(&values, 10, |r, i| peak(r, i, 5.0), |r, _| r as f64);
        assert!(paired(&base, &moved));
        let (shifts, is_paired, independent) = shift_draws((&moved, 2), (&base, 1));
        assert!(is_paired);
        // Together, every resample moves both curves alike: the shift is exactly 2.
        assert_eq!(interval(&shifts), Some((2.0, 2.0)));
        let independent = independent.expect("the independent draws of a paired shift");
        assert!(width(&independent) >= 2.0, "{:?}", interval(&independent));
        // Other seeds: resampled independently, and said so.
        let unpaired = sweep(&values, 10, |r, i| peak(r, i, 5.0), |r, _| 100.0 + r as f64);
        assert!(!paired(&base, &unpaired));
        let (_, is_paired, independent) = shift_draws((&unpaired, 2), (&base, 1));
        assert!(!is_paired && independent.is_none());
        // A missing run, or another grid, is not a pairing.
        let gap = sweep(
            &values,
            10,
            |r, i| peak(r, i, 5.0),
            |r, i| {
                if r == 3 && i == 4 { f64::NAN } else { r as f64 }
            },
        );
        assert!(!paired(&gap, &base));
        let coarse = sweep(&values[..5], 10, |r, i| peak(r, i, 2.0), |r, _| r as f64);
        assert!(!paired(&coarse, &base));
    }
}
