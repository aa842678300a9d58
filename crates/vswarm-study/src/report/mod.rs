//! The sim-to-real report: where a swept gain (beta0 by default) is optimal in the idealised
//! model, in the twin, along the embodiment ladder between them and in ablated twins, each with
//! its bootstrap interval; how flat each curve is; the shifts between them (paired where studies
//! share their seeds); and the paper's robot findings as named checks. Markdown with a plot, and
//! the same figures as JSON. It reads only each study's `results.csv`.

mod chart;
pub mod ladder;
mod summary;
pub mod sweep;

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::bootstrap::RESAMPLES;
use crate::curve::{FINE_POINTS, SPAN};
use crate::report::ladder::{Rung, read_ladder};
use crate::report::summary::{
    Check, FLAT_WITHIN, Interval, LadderRow, Shift, StudySummary, claim, end_below_optimum, shift,
    summarise,
};
use crate::report::sweep::{Sweep1d, read_sweep};

/// What the report is written from.
pub struct ReportInputs<'a> {
    /// The swept gain.
    pub parameter: &'a str,
    pub idealised: &'a Path,
    pub twin: &'a Path,
    /// Twin studies with one physical parameter changed: label and directory.
    pub ablations: &'a [(&'a str, &'a Path)],
    /// Twin studies under other perception models.
    pub perceptions: &'a [(&'a str, &'a Path)],
    /// The embodiment ladder file.
    pub ladder: Option<&'a Path>,
    /// Sweeps of alpha0 (idealised, twin) for the alpha0 checks.
    pub alpha0: Option<(&'a Path, &'a Path)>,
    /// The Markdown file; the plot goes beside it.
    pub out: &'a Path,
    /// The JSON file, if wanted.
    pub json: Option<&'a Path>,
}

/// The report's figures as `--json` writes them.
#[derive(Debug, Serialize)]
pub struct Report {
    pub parameter: String,
    pub studies: Vec<StudySummary>,
    pub shifts: Vec<Shift>,
    pub ladder: Vec<LadderRow>,
    pub checks: Vec<Check>,
    /// The alpha0 sweeps' rows, when given.
    pub alpha0_studies: Vec<StudySummary>,
}

/// A row of the ablation or perception tables.
struct Variant {
    study: usize,
    shift: usize,
}

/// The studies read so far, each once, with its resampling stream (its index).
struct Studies {
    sweeps: Vec<Sweep1d>,
    summaries: Vec<StudySummary>,
}

impl Studies {
    fn add(&mut self, label: &str, dir: &Path, parameter: &str) -> Result<usize, String> {
        if let Some(k) = self.sweeps.iter().position(|s| same_dir(&s.dir, dir)) {
            return Ok(k);
        }
        let sweep = read_sweep(label, dir, parameter)?;
        let stream = self.sweeps.len() as u64;
        self.summaries.push(summarise(&sweep, stream));
        self.sweeps.push(sweep);
        Ok(self.sweeps.len() - 1)
    }

    fn shift(&self, a: usize, b: usize) -> Shift {
        shift(
            (&self.sweeps[a], &self.summaries[a], a as u64),
            (&self.sweeps[b], &self.summaries[b], b as u64),
        )
    }
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// Writes the report (Markdown at `inputs.out`, the plot beside it, JSON if asked); returns the
/// Markdown and the figures.
pub fn write_report(inputs: &ReportInputs) -> Result<(String, Report), String> {
    let parameter = inputs.parameter;
    let mut studies = Studies {
        sweeps: Vec::new(),
        summaries: Vec::new(),
    };
    let ideal = studies.add("idealised model", inputs.idealised, parameter)?;
    let twin = studies.add("twin", inputs.twin, parameter)?;
    let rungs: Vec<Rung> = match inputs.ladder {
        Some(path) => read_ladder(path)?,
        None => Vec::new(),
    };
    let rung_ids: Vec<usize> = rungs
        .iter()
        .map(|r| studies.add(&r.name, &r.dir, parameter))
        .collect::<Result<_, _>>()?;
    let add_all = |studies: &mut Studies, list: &[(&str, &Path)]| {
        list.iter()
            .map(|(label, dir)| studies.add(label, dir, parameter))
            .collect::<Result<Vec<_>, _>>()
    };
    let ablated = add_all(&mut studies, inputs.ablations)?;
    let perceived = add_all(&mut studies, inputs.perceptions)?;

    let mut shifts = vec![studies.shift(twin, ideal)];
    // A variant's row: its label as given, its study, and its shift's index.
    let mut variant_rows = |ids: &[usize], list: &[(&str, &Path)]| -> Vec<Variant> {
        ids.iter()
            .zip(list)
            .map(|(&id, (label, _))| {
                let mut s = studies.shift(id, twin);
                s.label = label.to_string();
                shifts.push(s);
                Variant {
                    study: id,
                    shift: shifts.len() - 1,
                }
            })
            .collect()
    };
    let ablated = variant_rows(&ablated, inputs.ablations);
    let perceived = variant_rows(&perceived, inputs.perceptions);
    let ladder: Vec<LadderRow> = rungs
        .iter()
        .zip(&rung_ids)
        .map(|(rung, &id)| {
            let summary = &studies.summaries[id];
            let base = rung.against.map(|k| (rungs[k].name.clone(), rung_ids[k]));
            let step = base.as_ref().map(|&(_, b)| studies.shift(id, b));
            LadderRow {
                rung: rung.name.clone(),
                change: rung.change.clone(),
                optimum: summary.optimum.fitted,
                ci: summary.optimum.ci,
                against: base.map(|(name, _)| name),
                shift: step.as_ref().map(|s| s.shift),
                shift_ci: step.as_ref().and_then(|s| s.ci),
                paired: step.as_ref().is_some_and(|s| s.paired),
                shift_independent_ci: step.as_ref().and_then(|s| s.independent_ci),
                verdict: step.map_or("the ladder's first rung".into(), |s| {
                    summary::verdict(s.ci, "this rung's optimum", "the rung it is compared with")
                }),
            }
        })
        .collect();

    let mut checks = Vec::new();
    let ends = |sweep: &Sweep1d| {
        (
            sweep.values.first().copied().unwrap_or(f64::NAN),
            sweep.values.last().copied().unwrap_or(f64::NAN),
        )
    };
    // The curve's ends on the twin, the idealised model and every other rung of the ladder.
    let mut ended = vec![twin, ideal];
    for &k in &rung_ids {
        if !ended.contains(&k) {
            ended.push(k);
        }
    }
    for &k in &ended {
        let (lo, hi) = ends(&studies.sweeps[k]);
        for end in [lo, hi] {
            checks.push(end_below_optimum(
                &studies.sweeps[k],
                parameter,
                end,
                k as u64,
            ));
        }
    }
    let twin_vs_ideal = &shifts[0];
    checks.push(Check {
        name: "the twin's optimum is larger than the idealised model's".into(),
        verdict: claim(twin_vs_ideal.ci),
        ci: twin_vs_ideal.ci,
        estimate: twin_vs_ideal.shift,
    });
    if let Some(carrier) = carrying_rung(&ladder) {
        checks.push(carrier);
    }
    let mut alpha0_studies = Vec::new();
    if let Some((alpha_ideal, alpha_twin)) = inputs.alpha0 {
        let mut alpha = Studies {
            sweeps: Vec::new(),
            summaries: Vec::new(),
        };
        let t = alpha.add("twin, alpha0 sweep", alpha_twin, "alpha0")?;
        let i = alpha.add("idealised model, alpha0 sweep", alpha_ideal, "alpha0")?;
        for &k in &[t, i] {
            let (lo, hi) = ends(&alpha.sweeps[k]);
            for end in [lo, hi] {
                checks.push(end_below_optimum(
                    &alpha.sweeps[k],
                    "alpha0",
                    end,
                    100 + k as u64,
                ));
            }
        }
        alpha0_studies = alpha.summaries;
    }

    let report = Report {
        parameter: parameter.to_string(),
        studies: studies.summaries.clone(),
        shifts,
        ladder,
        checks,
        alpha0_studies,
    };
    let mut md = markdown(&report, &ablated, &perceived);
    let stem = inputs
        .out
        .file_stem()
        .map_or("report".into(), |s| s.to_string_lossy().into_owned());
    let png = inputs
        .out
        .with_file_name(format!("{stem}_polarization.png"));
    let svg = inputs
        .out
        .with_file_name(format!("{stem}_polarization.svg"));
    let plotted: Vec<&Sweep1d> = std::iter::once(ideal)
        .chain([twin])
        .chain(rung_ids.iter().copied())
        .fold(Vec::new(), |mut ids: Vec<usize>, k| {
            if !ids.contains(&k) {
                ids.push(k);
            }
            ids
        })
        .into_iter()
        .map(|k| &studies.sweeps[k])
        .collect();
    chart::draw_png(&png, parameter, &plotted)?;
    chart::draw_svg(&svg, parameter, &plotted)?;
    let _ = writeln!(
        md,
        "![polarization against {parameter}]({})",
        png.file_name().expect("named").to_string_lossy()
    );
    if let Some(json) = inputs.json {
        let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        crate::tables::write_atomically(json, &(text + "\n"))?;
    }
    crate::tables::write_atomically(inputs.out, &md)?;
    Ok((md, report))
}

/// The rung with the largest established rise of the optimum, as a check; without one, the
/// rung with the largest rise, not established.
fn carrying_rung(ladder: &[LadderRow]) -> Option<Check> {
    let stepped: Vec<&LadderRow> = ladder.iter().filter(|r| r.shift.is_some()).collect();
    let established = stepped
        .iter()
        .filter(|r| r.shift_ci.is_some_and(|(lo, _)| lo > 0.0))
        .max_by(|a, b| a.shift.unwrap_or(0.0).total_cmp(&b.shift.unwrap_or(0.0)));
    let largest = stepped
        .iter()
        .max_by(|a, b| a.shift.unwrap_or(0.0).total_cmp(&b.shift.unwrap_or(0.0)));
    let (row, verdict) = match (established, largest) {
        (Some(r), _) => (r, "reproduced"),
        (None, Some(r)) => (r, "not established"),
        (None, None) => return None,
    };
    Some(Check {
        name: format!(
            "a rung of the ladder raises the optimum: the largest rise is \"{}\" ({}) against \
             \"{}\"",
            row.rung,
            row.change,
            row.against.as_deref().unwrap_or("-")
        ),
        verdict,
        ci: row.shift_ci,
        estimate: row.shift.unwrap_or(f64::NAN),
    })
}

fn bracket(interval: Interval) -> String {
    interval.map_or("-".into(), |(lo, hi)| format!("[{}, {}]", num(lo), num(hi)))
}

/// A gain or shift to three significant places.
fn num(x: f64) -> String {
    if !x.is_finite() {
        return "-".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let digits = (2 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let text = format!("{x:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

fn signed(x: f64) -> String {
    if x > 0.0 {
        format!("+{}", num(x))
    } else {
        num(x)
    }
}

fn markdown(report: &Report, ablated: &[Variant], perceived: &[Variant]) -> String {
    let parameter = &report.parameter;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Where `{parameter}` is optimal: idealised model, embodiment ladder and twin\n"
    );
    let _ = writeln!(
        md,
        "Each row is one study's sweep of `{parameter}` at alpha0 = 0.9. The grid optimum is the \
         value with the best mean P over repetitions; the fitted optimum is the argmax of a local \
         quadratic regression of P's means against asinh({parameter} / s), s the smallest \
         positive grid value (each local fit on the nearest {:.0} % of the grid with tricube \
         weights, the argmax on {FINE_POINTS} points between the grid's ends; docs/running.md \
         says why). Intervals are 95 % bootstrap intervals ({RESAMPLES} resamples of the \
         repetitions, with replacement). \"Largest difference\" is the largest difference of P's \
         means across the grid, with its interval: a curve is \"flat within {FLAT_WITHIN}\" when \
         that interval lies under {FLAT_WITHIN}. Seeds are \"paired\" when every cell of a \
         repetition has the same seed (start placement, calibration spread and noise streams \
         shared). \"Runs without P\" had no time point left after the filter (at every one a robot \
         avoided a wall, as a robot held by the back-stop deadlock does); they are left out of the \
         means. Stand-off is the percent of robot-time standing off at the grid optimum.\n",
        SPAN * 100.0
    );
    study_table(&mut md, &report.studies);
    let twin_vs_ideal = &report.shifts[0];
    let (ideal, twin) = (&report.studies[0], &report.studies[1]);
    let ratio = if ideal.optimum.fitted > 0.0 {
        format!("{:.1}", twin.optimum.fitted / ideal.optimum.fitted)
    } else {
        "undefined (the idealised optimum is 0)".into()
    };
    let _ = writeln!(
        md,
        "**Twin against idealised model.** Fitted optima {} (twin) and {} (idealised), ratio {ratio}; \
         shift {} with 95 % interval {}, the two resampled independently (equal seed numbers \
         drive other random streams in another model). {}\n",
        num(twin.optimum.fitted),
        num(ideal.optimum.fitted),
        signed(twin_vs_ideal.shift),
        bracket(twin_vs_ideal.ci),
        summary::verdict(
            twin_vs_ideal.ci,
            "the twin's optimum",
            "the idealised model's"
        ),
    );
    if !report.ladder.is_empty() {
        let _ = writeln!(md, "## Embodiment ladder\n");
        let _ = writeln!(
            md,
            "Each rung is one study; it differs from the rung it is compared with by the change \
             named. The shift is its fitted optimum minus that rung's, paired where the two share \
             seeds within one model, otherwise resampled independently.\n"
        );
        let _ = writeln!(
            md,
            "| rung | what changed | compared with | fitted optimum | its interval | shift | shift's interval | paired | verdict | independent resamples' interval |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
        for r in &report.ladder {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.rung,
                r.change,
                r.against.as_deref().unwrap_or("-"),
                num(r.optimum),
                bracket(r.ci),
                r.shift.map_or("-".into(), signed),
                bracket(r.shift_ci),
                if r.paired { "yes" } else { "no" },
                r.verdict,
                bracket(r.shift_independent_ci)
            );
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md, "## The robots' findings, checked\n");
    let _ = writeln!(
        md,
        "Each check in plain words, with the 95 % interval of the difference it rests on (P \
         differences for the curve's ends, the shift of the optimum otherwise): \"reproduced\" \
         when the interval lies above 0, \"not reproduced\" when below 0 (or when the optimum is \
         at that end), \"not established\" when it includes 0.\n"
    );
    let _ = writeln!(md, "| check | estimate | 95 % interval | verdict |");
    let _ = writeln!(md, "|---|---|---|---|");
    for c in &report.checks {
        let _ = writeln!(
            md,
            "| {} | {} | {} | **{}** |",
            c.name,
            signed(c.estimate),
            bracket(c.ci),
            c.verdict
        );
    }
    let _ = writeln!(md);
    let variants = |md: &mut String, title: &str, intro: &str, ids: &[Variant]| {
        if ids.is_empty() {
            return;
        }
        let _ = writeln!(md, "## {title}\n");
        let _ = writeln!(
            md,
            "{intro}; the shift is its fitted optimum minus the twin's. Studies that share the \
             twin's seeds are resampled together with it over the repetitions they share \
             (paired); the last column is the interval the same repetitions give resampled \
             independently: what pairing buys.\n"
        );
        let _ = writeln!(
            md,
            "| study | repetitions | fitted optimum | shift | shift's 95 % interval | paired (repetitions) | verdict | independent resamples' interval |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
        for v in ids {
            let (s, k) = (&report.shifts[v.shift], v.study);
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                s.label,
                report.studies[k].repetitions,
                num(report.studies[k].optimum.fitted),
                signed(s.shift),
                bracket(s.ci),
                s.paired_repetitions
                    .map_or("no".into(), |n| format!("yes ({n})")),
                s.verdict,
                bracket(s.independent_ci)
            );
        }
        let _ = writeln!(md);
    };
    variants(
        &mut md,
        "Ablations",
        "Each ablation is the twin's sweep with one physical parameter changed",
        ablated,
    );
    variants(
        &mut md,
        "Perception models",
        "Each row is the twin's sweep with the oracle's boxes drawn from another perception model \
         (the twin's own rows use the robot model's estimated detector, which stands for the \
         robots' own); a fitted model stands for the detector model it was fitted to, which need \
         not be the robots'",
        perceived,
    );
    if !report.alpha0_studies.is_empty() {
        let _ = writeln!(md, "## The alpha0 sweep at beta0 = 1.25\n");
        let _ = writeln!(
            md,
            "The paper's second robot sweep, with the same columns as above (its checks are in \
             the table of findings).\n"
        );
        study_table(&mut md, &report.alpha0_studies);
    }
    let _ = writeln!(
        md,
        "Results: {}.\n",
        report
            .studies
            .iter()
            .chain(&report.alpha0_studies)
            .map(|s| format!("`{}`", s.results))
            .collect::<Vec<_>>()
            .join(", ")
    );
    md
}

/// The studies' table: header, one row each, a blank line.
fn study_table(md: &mut String, studies: &[StudySummary]) {
    let _ = writeln!(
        md,
        "| study | model | repetitions | runs without P | seeds | grid optimum | its interval | fitted optimum | its interval | P there (mean ± sd) | largest difference | its interval | flat | sd of the repetitions' optima | largest-cluster optimum | mean-distance optimum | R_o optimum | stand-off (%) |"
    );
    let _ = writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for s in studies {
        study_row(md, s);
    }
    let _ = writeln!(md);
}

fn study_row(md: &mut String, s: &StudySummary) {
    let other = |k: usize| s.other_optima.get(k).map_or("-".into(), |o| num(o.1));
    let _ = writeln!(
        md,
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3} ± {:.3} | {:.3} | {} | {} | {} | {} | {} | {} | {:.1} |",
        s.label,
        s.model,
        s.repetitions,
        s.runs_without_p,
        s.seeds,
        num(s.optimum.grid),
        bracket(s.optimum.grid_ci),
        num(s.optimum.fitted),
        bracket(s.optimum.ci),
        s.p_at_optimum.0,
        s.p_at_optimum.1,
        s.flat.largest_difference,
        s.flat
            .ci
            .map_or("-".into(), |(lo, hi)| format!("[{lo:.3}, {hi:.3}]")),
        s.flat
            .within
            .map_or("no".into(), |d| format!("flat within {d}")),
        num(s.optima_by_repetition_sd),
        other(0),
        other(1),
        other(2),
        s.stand_off_at_optimum
    );
}

#[cfg(test)]
mod tests;
