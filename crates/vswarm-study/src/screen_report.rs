//! The screen's table: each factor's response at both ends of its range and its paired effect,
//! from a screen study's finished runs (see [`crate::screen`]), as `screen.md` and `screen.json`.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::report::effects::ContrastFigure;
use crate::screen::Screen;
use crate::stats::Verdict;
use crate::stats::contrast;
use crate::store::RunRow;
use crate::study::Study;
use crate::value::{Assignment, value_text};

/// One factor's row: the response at each end, and the effect (high end minus low end).
#[derive(Clone, Debug, Serialize)]
pub struct FactorRow {
    pub factor: String,
    pub ends: [String; 2],
    pub response: [ContrastFigure; 2],
    /// Response at the second end minus at the first, paired by repetition.
    pub effect: ContrastFigure,
    /// The same effect on P before the wall-avoidance filter (the filter's definition as a
    /// factor); `None` where the runs did not keep it (the idealised model).
    pub effect_unfiltered: Option<ContrastFigure>,
}

/// The screen's figures as `screen.json` holds them.
#[derive(Clone, Debug, Serialize)]
pub struct ScreenReport {
    pub study: String,
    pub gain: String,
    pub low: Vec<f64>,
    pub high: Vec<f64>,
    /// The response at the defaults.
    pub defaults: ContrastFigure,
    /// The factors, largest |effect| first.
    pub factors: Vec<FactorRow>,
}

/// Which P a response is of.
#[derive(Clone, Copy)]
enum Filter {
    /// As the study summarised it (without wall avoidance, when its filter is on).
    AsSummarised,
    /// Before the wall-avoidance filter.
    Unfiltered,
}

/// Per repetition, the response of the runs of block `setting` (NaN where a run is missing or
/// has no P).
fn responses(
    screen: &Screen,
    study: &Study,
    rows: &[RunRow],
    setting: Option<&Assignment>,
    filter: Filter,
) -> Vec<f64> {
    let grid: Vec<f64> = screen.low.iter().chain(&screen.high).copied().collect();
    let reps = study.repetitions as usize;
    let mut p = vec![vec![f64::NAN; grid.len()]; reps];
    let factor_names: Vec<&str> = screen.factors.iter().map(|(n, _)| n.as_str()).collect();
    for row in rows {
        let in_block = factor_names.iter().all(|name| match setting {
            Some((s, v)) if s == name => row.values.get(*name) == Some(&value_text(v)),
            _ => !row.values.contains_key(*name),
        });
        let gain = row
            .values
            .get(&screen.gain)
            .and_then(|t| t.parse::<f64>().ok());
        let (Some(gain), true) = (gain, in_block) else {
            continue;
        };
        let (Some(j), Some(r)) = (
            grid.iter().position(|&g| g == gain),
            Some(row.repetition as usize).filter(|&r| r < reps),
        ) else {
            continue;
        };
        p[r][j] = match filter {
            Filter::AsSummarised => row
                .summary
                .as_ref()
                .map_or(f64::NAN, |s| s.polarization.mean),
            Filter::Unfiltered => row.unfiltered.as_ref().map_or(f64::NAN, |u| u.polarization),
        };
    }
    let low: Vec<usize> = (0..screen.low.len()).collect();
    let high: Vec<usize> = (screen.low.len()..grid.len()).collect();
    contrast::per_repetition(&p, &low, &high)
}

/// The screen of `study` from its finished `rows`.
pub fn screen_report(study: &Study, screen: &Screen, rows: &[RunRow]) -> ScreenReport {
    let seed = |purpose: &str| crate::stats::stream(&study.name, purpose);
    let defaults = responses(screen, study, rows, None, Filter::AsSummarised);
    let kept_unfiltered = rows.iter().any(|r| r.unfiltered.is_some());
    let mut factors: Vec<FactorRow> = screen
        .factors
        .iter()
        .enumerate()
        .map(|(k, (name, ends))| {
            let at = |end: usize, filter| {
                let setting = (name.clone(), ends[end].clone());
                responses(screen, study, rows, Some(&setting), filter)
            };
            let (a, b) = (at(0, Filter::AsSummarised), at(1, Filter::AsSummarised));
            let unfiltered = kept_unfiltered.then(|| {
                let (a, b) = (at(0, Filter::Unfiltered), at(1, Filter::Unfiltered));
                contrast::difference(&b, &a, true, seed(&format!("{name} unfiltered effect")))
                    .into()
            });
            FactorRow {
                factor: name.clone(),
                ends: [value_text(&ends[0]), value_text(&ends[1])],
                response: [
                    contrast::mean(&a, seed(&format!("{name} end 0"))).into(),
                    contrast::mean(&b, seed(&format!("{name} end 1"))).into(),
                ],
                effect: contrast::difference(&b, &a, true, seed(&format!("{name} effect {k}")))
                    .into(),
                effect_unfiltered: unfiltered,
            }
        })
        .collect();
    factors.sort_by(|x, y| y.effect.estimate.abs().total_cmp(&x.effect.estimate.abs()));
    ScreenReport {
        study: study.name.clone(),
        gain: screen.gain.clone(),
        low: screen.low.clone(),
        high: screen.high.clone(),
        defaults: contrast::mean(&defaults, seed("defaults")).into(),
        factors,
    }
}

fn cell(f: &ContrastFigure) -> String {
    let ci =
        f.ci.map_or("-".into(), |(lo, hi)| format!("[{lo:+.3}, {hi:+.3}]"));
    format!("{:+.3} {ci}", f.estimate)
}

/// The screen as Markdown.
pub fn markdown(report: &ScreenReport) -> String {
    let gains = |g: &[f64]| {
        g.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Screen of `{}`: what its response to {} depends on\n",
        report.study, report.gain
    );
    let _ = writeln!(
        md,
        "The response is P at {} = {} minus P at {} = {}, per repetition, with a 95 % \
         studentized bootstrap interval. Each factor is set to each end of its range with every \
         other setting at its default; its effect is the response at the second end minus at the \
         first, paired by repetition. Largest |effect| first. At the defaults the response is {} \
         ({} repetitions).\n",
        report.gain,
        gains(&report.high),
        report.gain,
        gains(&report.low),
        cell(&report.defaults),
        report.defaults.repetitions.0
    );
    let _ = writeln!(
        md,
        "| factor | first end | response there | second end | response there | effect | verdict | effect before the wall filter |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    for f in &report.factors {
        let verdict = match f.effect.verdict {
            Verdict::Above => "raises the response",
            Verdict::Below => "lowers the response",
            Verdict::NotEstablished => "not established",
            Verdict::NoData => "too few repetitions",
        };
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {} | {} | {} | {} |",
            f.factor,
            f.ends[0],
            cell(&f.response[0]),
            f.ends[1],
            cell(&f.response[1]),
            cell(&f.effect),
            verdict,
            f.effect_unfiltered.as_ref().map_or("-".into(), cell)
        );
    }
    md
}

/// Writes `screen.md` and `screen.json` into `dir`.
pub fn write_screen(
    study: &Study,
    screen: &Screen,
    rows: &[RunRow],
    dir: &Path,
) -> Result<(), String> {
    let report = screen_report(study, screen, rows);
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())? + "\n";
    vswarm_output::write_atomically(&dir.join("screen.json"), json.as_bytes())?;
    vswarm_output::write_atomically(&dir.join("screen.md"), markdown(&report).as_bytes())
}
