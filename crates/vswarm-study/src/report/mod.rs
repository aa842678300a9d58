//! The sim-to-real report: first whether P depends on the swept gain (beta0 by default) at all
//! in each study (a permutation test blocked by repetition, and the blocked ANOVA), and the
//! pre-registered contrast of high against low gains with its difference between each ladder rung
//! and the rung it is compared with; then, where an effect is detected, where the gain is optimal
//! in the idealised model, in the twin, along the embodiment ladder between them and in ablated
//! twins, each with its bootstrap interval; how flat each curve is; the shifts between them
//! (paired where studies share their seeds); each figure again without the repetitions that lost
//! a run, and P before the wall-avoidance filter; the paper's robot findings as named checks.
//! Markdown with a plot, and the same figures as JSON. It reads only each study's `results.csv`,
//! and every resampling's seed derives from the data resampled and its purpose, so no figure
//! depends on the order the studies are given in.

mod chart;
pub mod dose;
pub mod effects;
mod format;
pub mod ladder;
mod markdown;
mod summary;
pub mod sweep;

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::report::dose::{DoseSeries, dose_series};
use crate::report::effects::{Contrasted, RungContrast, contrast_indices, rung_contrast};
use crate::report::ladder::{ContrastSets, Ladder, read_ladder};
use crate::report::summary::{
    Check, LadderRow, Shift, StudySummary, end_below_optimum, shift, summarise,
};
use crate::report::sweep::{Sweep1d, read_sweep};
use crate::stats::Verdict;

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
    /// The ladder's pre-registered contrast, when it names one.
    pub contrast: Option<ContrastSets>,
    pub studies: Vec<StudySummary>,
    pub shifts: Vec<Shift>,
    pub ladder: Vec<LadderRow>,
    pub checks: Vec<Check>,
    /// The ladder's dose-response series: the optimum's ratio against the turn-rate multiplier.
    pub dose_response: Vec<DoseSeries>,
    /// The alpha0 sweeps' rows, when given.
    pub alpha0_studies: Vec<StudySummary>,
}

/// A row of the ablation or perception tables.
struct Variant {
    study: usize,
    shift: usize,
}

/// The studies read so far, each once, with the contrast's grid indices on each.
struct Studies<'a> {
    sweeps: Vec<Sweep1d>,
    summaries: Vec<StudySummary>,
    indices: Vec<Option<(Vec<usize>, Vec<usize>)>>,
    /// The contrast every study of the swept gain is judged by, and the ladder file naming it.
    contrast: Option<(&'a ContrastSets, String)>,
}

impl<'a> Studies<'a> {
    fn new(contrast: Option<(&'a ContrastSets, String)>) -> Self {
        Self {
            sweeps: Vec::new(),
            summaries: Vec::new(),
            indices: Vec::new(),
            contrast,
        }
    }

    fn add(&mut self, label: &str, dir: &Path, parameter: &str) -> Result<usize, String> {
        if let Some(k) = self.sweeps.iter().position(|s| same_dir(&s.dir, dir)) {
            return Ok(k);
        }
        let sweep = read_sweep(label, dir, parameter)?;
        let indices = match &self.contrast {
            Some((sets, ladder)) => Some(contrast_indices(&sweep, sets, parameter, ladder)?),
            None => None,
        };
        let ix = indices.as_ref().map(|(l, h)| (l.as_slice(), h.as_slice()));
        self.summaries.push(summarise(&sweep, ix));
        self.sweeps.push(sweep);
        self.indices.push(indices);
        Ok(self.sweeps.len() - 1)
    }

    fn shift(&self, a: usize, b: usize) -> Shift {
        shift(
            (&self.sweeps[a], &self.summaries[a]),
            (&self.sweeps[b], &self.summaries[b]),
        )
    }

    /// Study `k` with its contrast indices, when there is a contrast.
    fn with_indices(&self, k: usize) -> Option<Contrasted<'_>> {
        self.indices[k]
            .as_ref()
            .map(|(l, h)| (&self.sweeps[k], (l.as_slice(), h.as_slice())))
    }

    /// The contrast of rung `a` against rung `b`, when the ladder names one.
    fn rung_contrast(&self, a: usize, b: Option<usize>) -> Option<RungContrast> {
        let (sets, _) = self.contrast.as_ref()?;
        let against = match b {
            Some(b) => Some(self.with_indices(b)?),
            None => None,
        };
        Some(rung_contrast(sets, self.with_indices(a)?, against))
    }
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// Writes the report (Markdown at `inputs.out`, the plot beside it, JSON if asked); returns the
/// Markdown and the figures. Every input is read and checked before anything is written.
pub fn write_report(inputs: &ReportInputs) -> Result<(String, Report), String> {
    let parameter = inputs.parameter;
    let ladder_file: Option<Ladder> = inputs.ladder.map(read_ladder).transpose()?;
    let contrast = ladder_file.as_ref().and_then(|l| {
        let file = inputs.ladder.expect("read from it").display().to_string();
        l.contrast.as_ref().map(|c| (c, file))
    });
    let mut studies = Studies::new(contrast);
    let ideal = studies.add("idealised model", inputs.idealised, parameter)?;
    let twin = studies.add("twin", inputs.twin, parameter)?;
    let rungs = ladder_file.as_ref().map_or(&[][..], |l| l.rungs.as_slice());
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
                headline_optimum: summary.headline_optimum,
                ci: summary.optimum.ci,
                contrast: studies.rung_contrast(id, base.as_ref().map(|&(_, b)| b)),
                against: base.map(|(name, _)| name),
                shift: step.as_ref().map(|s| s.shift),
                shift_ci: step.as_ref().and_then(|s| s.ci),
                paired: step.as_ref().is_some_and(|s| s.paired),
                shift_independent_ci: step.as_ref().and_then(|s| s.independent_ci),
                verdict: step.map_or("the ladder's first rung".into(), |s| {
                    Verdict::of_interval(s.ci)
                        .comparison("this rung's optimum", "the rung it is compared with")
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
    let end_checks = |checks: &mut Vec<Check>, sweep: &Sweep1d, parameter: &str| {
        let (lo, hi) = ends(sweep);
        for end in [lo, hi] {
            let stream = sweep.stream(&format!("{parameter} = {end} below the optimum"));
            checks.push(end_below_optimum(sweep, parameter, end, stream));
        }
    };
    // The curve's ends on the twin, the idealised model and every other rung of the ladder.
    let mut ended = vec![twin, ideal];
    for &k in &rung_ids {
        if !ended.contains(&k) {
            ended.push(k);
        }
    }
    for &k in &ended {
        end_checks(&mut checks, &studies.sweeps[k], parameter);
    }
    let twin_vs_ideal = &shifts[0];
    checks.push(Check {
        name: "the twin's optimum is larger than the idealised model's".into(),
        verdict: Verdict::of_interval(twin_vs_ideal.ci).claim(),
        ci: twin_vs_ideal.ci,
        estimate: twin_vs_ideal.shift,
    });
    if let Some(carrier) = carrying_rung(&ladder) {
        checks.push(carrier);
    }
    let mut alpha0_studies = Vec::new();
    if let Some((alpha_ideal, alpha_twin)) = inputs.alpha0 {
        let mut alpha = Studies::new(None);
        let t = alpha.add("twin, alpha0 sweep", alpha_twin, "alpha0")?;
        let i = alpha.add("idealised model, alpha0 sweep", alpha_ideal, "alpha0")?;
        for &k in &[t, i] {
            end_checks(&mut checks, &alpha.sweeps[k], "alpha0");
        }
        alpha0_studies = alpha.summaries;
    }

    let rung_names: Vec<String> = rungs.iter().map(|r| r.name.clone()).collect();
    let dose_response = ladder_file
        .as_ref()
        .map_or(&[][..], |l| l.dose_response.as_slice())
        .iter()
        .map(|d| {
            dose_series(
                d,
                &rung_names,
                &rung_ids,
                &studies.sweeps,
                &studies.summaries,
            )
        })
        .collect();
    let report = Report {
        dose_response,
        parameter: parameter.to_string(),
        contrast: studies.contrast.as_ref().map(|(c, _)| (*c).clone()),
        studies: studies.summaries.clone(),
        shifts,
        ladder,
        checks,
        alpha0_studies,
    };
    let mut md = markdown::markdown(&report, &ablated, &perceived);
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

#[cfg(test)]
mod tests;
