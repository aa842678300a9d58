//! The report's Markdown: the effect tests and the pre-registered contrasts first, then the
//! wall filter, then the optima of the studies with a detectable effect, the ladder, the checked
//! findings and the variants. Every figure comes from [`Report`]; every number goes through
//! [`crate::report::format`].

use std::fmt::Write as _;

use crate::curve::{FINE_POINTS, SPAN};
use crate::report::effects::{ContrastFigure, EffectTests};
use crate::report::format::{bracket, num, p_value, percent, signed};
use crate::report::summary::{FLAT_WITHIN, StudySummary};
use crate::report::{Report, Variant};
use crate::stats::Verdict;
use crate::stats::bootstrap::RESAMPLES;
use crate::stats::effect::PERMUTATIONS;

/// What an optimum column says for a study without a detectable effect.
const NONE: &str = "none detectable";

/// `text` where the study has a detectable effect, [`NONE`] where it has not.
fn located(s: &StudySummary, text: String) -> String {
    if s.headline_optimum.is_some() {
        text
    } else {
        NONE.into()
    }
}

/// "p (verdict)" of a test, or "-".
fn test_cell(tests: &EffectTests) -> String {
    tests.effect_test.as_ref().map_or("-".into(), |t| {
        format!("{} ({})", p_value(t.p), tests.verdict().effect())
    })
}

fn anova_cell(tests: &EffectTests) -> String {
    tests.anova.as_ref().map_or("-".into(), |t| {
        let (d1, d2) = t.df.unwrap_or((f64::NAN, f64::NAN));
        format!("F({d1}, {d2}) = {:.2}, p {}", t.statistic, p_value(t.p))
    })
}

fn contrast_cell(c: &ContrastFigure) -> String {
    format!("{} {}", signed(c.estimate), bracket(c.ci))
}

/// Whether P depends on the gain, study by study, with the complete-case test where its verdict
/// differs.
fn effect_table(md: &mut String, parameter: &str, studies: &[StudySummary]) {
    let _ = writeln!(md, "## Does P depend on `{parameter}` at all?\n");
    let _ = writeln!(
        md,
        "Tested before anything is located. The permutation test shuffles each repetition's P \
         among its own grid cells ({PERMUTATIONS} shuffles; exact under \"no effect\" whatever \
         the distribution; statistic: the between-gain sum of squares of the repetition-centred \
         P), so a repetition's luck, shared by its cells under paired seeds, cannot pass for an \
         effect; the ANOVA is the two-way additive model (repetition + gain) fitted by least \
         squares on the cells present. An effect is detected at p <= 0.05 of the permutation \
         test; a study without one gets no optimum below. \"Without lost repetitions\" repeats \
         the test on the repetitions that lost no run, and is printed where its verdict \
         differs.\n"
    );
    let _ = writeln!(
        md,
        "| study | repetitions (complete) | permutation test p | ANOVA | without lost repetitions |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    for s in studies {
        let cc = &s.complete_case;
        let beside = if cc.tests.verdict() == s.tests.verdict() {
            "same verdict".into()
        } else {
            format!("{} repetitions: {}", cc.repetitions, test_cell(&cc.tests))
        };
        let _ = writeln!(
            md,
            "| {} | {} ({}) | {} | {} | {} |",
            s.label,
            s.repetitions,
            cc.repetitions,
            test_cell(&s.tests),
            anova_cell(&s.tests),
            beside
        );
    }
    let _ = writeln!(md);
}

/// The pre-registered contrast of every study and every rung's difference from its compared one.
fn contrast_tables(md: &mut String, report: &Report) {
    let Some(sets) = &report.contrast else {
        return;
    };
    let gains = |g: &[f64]| g.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ");
    let _ = writeln!(md, "## The pre-registered contrast\n");
    let _ = writeln!(
        md,
        "Named in the ladder file before the figures were read: P at the high gains ({}) minus P \
         at the low gains ({}), per repetition (the mean of its cells in each set), then its mean \
         over repetitions with a 95 % studentized bootstrap interval ({RESAMPLES} resamples). A \
         rung's primary figure is the difference of its contrast from the compared rung's (the \
         difference-in-differences): paired over the repetitions the two share when they share \
         their seeds, each resampled on its own otherwise. \"Without lost repetitions\" keeps \
         only the repetitions with a P in every cell, and is printed where its verdict differs.\n",
        gains(&sets.high),
        gains(&sets.low)
    );
    let _ = writeln!(
        md,
        "| study | contrast | its interval | verdict | without lost repetitions |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    for s in &report.studies {
        let Some(c) = &s.contrast else { continue };
        let beside = match &s.complete_case.contrast {
            Some(cc) if cc.verdict != c.verdict => {
                format!("{} repetitions: {}", cc.repetitions.0, contrast_cell(cc))
            }
            _ => "same verdict".into(),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            s.label,
            signed(c.estimate),
            bracket(c.ci),
            contrast_verdict(c.verdict),
            beside
        );
    }
    let _ = writeln!(md);
    if report.ladder.iter().all(|r| r.contrast.is_none()) {
        return;
    }
    let _ = writeln!(
        md,
        "| rung | compared with | its contrast | difference-in-differences | its interval | paired (repetitions) | verdict | without lost repetitions |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
    for r in &report.ladder {
        let Some(c) = &r.contrast else { continue };
        if r.against.is_none() {
            continue;
        }
        let beside = if c.complete_case.verdict == c.verdict {
            "same verdict".into()
        } else {
            format!(
                "{} repetitions: {}",
                c.complete_case.repetitions.0,
                contrast_cell(&c.complete_case)
            )
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.rung,
            r.against.as_deref().unwrap_or("-"),
            contrast_cell(&c.own),
            signed(c.estimate),
            bracket(c.ci),
            if c.paired {
                format!("yes ({})", c.repetitions.0)
            } else {
                format!("no ({} and {})", c.repetitions.0, c.repetitions.1)
            },
            difference_verdict(c.verdict),
            beside
        );
    }
    let _ = writeln!(md);
}

fn contrast_verdict(v: Verdict) -> &'static str {
    match v {
        Verdict::Above => "high gains give the higher P",
        Verdict::Below => "low gains give the higher P",
        Verdict::NotEstablished => "not established",
        Verdict::NoData => "too few repetitions to resample",
    }
}

/// The rung table's verdict on a difference of contrasts.
fn difference_verdict(v: Verdict) -> String {
    match v {
        Verdict::NoData => "Too few repetitions to resample.".into(),
        v => v.comparison("this rung's contrast", "the compared rung's"),
    }
}

/// P with and without the wall-avoidance filter.
fn wall_filter_table(md: &mut String, studies: &[StudySummary]) {
    let _ = writeln!(md, "## P with and without the wall filter\n");
    let _ = writeln!(
        md,
        "The twin's P is taken, like the robots', only at the time points where no robot avoids a \
         wall; this is the share of the window's time points the filter kept, P's mean over the \
         grid with and without it, and the effect test on each (\"not recorded\": the study's \
         results.csv predates the unfiltered columns; the idealised model has no filter).\n"
    );
    let _ = writeln!(
        md,
        "| study | time points kept | mean P, filtered | mean P, unfiltered | permutation p, filtered | permutation p, unfiltered |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    let grid_mean = |p: &[f64]| crate::stats::mean(p);
    for s in studies {
        let w = &s.wall_filter;
        let p_of = |t: &EffectTests| t.effect_test.as_ref().map_or("-".into(), |t| p_value(t.p));
        let (kept, unfiltered, unfiltered_p) = match (&w.p_unfiltered, &w.unfiltered) {
            (Some(p), Some(t)) => (
                w.time_points_kept.map_or("-".into(), percent),
                format!("{:.3}", grid_mean(p)),
                p_of(t),
            ),
            _ if s.model == "idealised" => ("no filter".into(), "-".into(), "-".into()),
            _ => (
                "not recorded".into(),
                "not recorded".into(),
                "not recorded".into(),
            ),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {} | {} | {} |",
            s.label,
            kept,
            grid_mean(&w.p),
            unfiltered,
            p_of(&s.tests),
            unfiltered_p
        );
    }
    let _ = writeln!(md);
}

/// The twin's optimum against the idealised model's, when both have a detectable effect.
fn twin_against_idealised(md: &mut String, report: &Report) {
    let twin_vs_ideal = &report.shifts[0];
    let (ideal, twin) = (&report.studies[0], &report.studies[1]);
    let (Some(t), Some(i)) = (twin.headline_optimum, ideal.headline_optimum) else {
        let without: Vec<&str> = [(twin, "the twin"), (ideal, "the idealised model")]
            .iter()
            .filter(|(s, _)| s.headline_optimum.is_none())
            .map(|(_, name)| *name)
            .collect();
        let _ = writeln!(
            md,
            "**Twin against idealised model.** Not compared: {} {} no detectable effect of the \
             gain, so there is no optimum to compare and no ratio; the fitted optima ({} twin, {} \
             idealised) and their shift ({} {}, the two resampled independently) stay in the JSON.\n",
            without.join(" and "),
            if without.len() == 1 { "has" } else { "have" },
            num(twin.optimum.fitted),
            num(ideal.optimum.fitted),
            signed(twin_vs_ideal.shift),
            bracket(twin_vs_ideal.ci),
        );
        return;
    };
    let ratio = if i > 0.0 {
        format!("{:.1}", t / i)
    } else {
        "undefined (the idealised optimum is 0)".into()
    };
    let _ = writeln!(
        md,
        "**Twin against idealised model.** Fitted optima {} (twin) and {} (idealised), ratio {ratio}; \
         shift {} with 95 % interval {}, the two resampled independently (equal seed numbers \
         drive other random streams in another model). {}\n",
        num(t),
        num(i),
        signed(twin_vs_ideal.shift),
        bracket(twin_vs_ideal.ci),
        Verdict::of_interval(twin_vs_ideal.ci)
            .comparison("the twin's optimum", "the idealised model's"),
    );
}

pub(super) fn markdown(report: &Report, ablated: &[Variant], perceived: &[Variant]) -> String {
    let parameter = &report.parameter;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Whether and where `{parameter}` matters: idealised model, embodiment ladder and twin\n"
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
    effect_table(&mut md, parameter, &report.studies);
    contrast_tables(&mut md, report);
    wall_filter_table(&mut md, &report.studies);
    let _ = writeln!(md, "## Where `{parameter}` is optimal\n");
    let _ = writeln!(
        md,
        "A study without a detectable effect of `{parameter}` has no optimum: its optimum columns \
         say \"none detectable\" and its fitted figures stay in the JSON (`optimum`).\n"
    );
    study_table(&mut md, &report.studies);
    twin_against_idealised(&mut md, report);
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
            "| rung | what changed | compared with | optimum | its interval | shift | shift's interval | paired | verdict | independent resamples' interval |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
        for r in &report.ladder {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.rung,
                r.change,
                r.against.as_deref().unwrap_or("-"),
                r.headline_optimum.map_or(NONE.into(), num),
                if r.headline_optimum.is_some() {
                    bracket(r.ci)
                } else {
                    "-".into()
                },
                r.shift.map_or("-".into(), signed),
                bracket(r.shift_ci),
                if r.paired { "yes" } else { "no" },
                r.verdict,
                bracket(r.shift_independent_ci)
            );
        }
        let _ = writeln!(md);
    }
    dose_table(&mut md, report);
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
            "| study | repetitions | optimum | shift | shift's 95 % interval | paired (repetitions) | verdict | independent resamples' interval |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
        for v in ids {
            let (s, k) = (&report.shifts[v.shift], v.study);
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                s.label,
                report.studies[k].repetitions,
                report.studies[k].headline_optimum.map_or(NONE.into(), num),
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
        located(s, num(s.optimum.grid)),
        located(s, bracket(s.optimum.grid_ci)),
        located(s, num(s.optimum.fitted)),
        located(s, bracket(s.optimum.ci)),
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

/// The dose-response series: each point's optimum over the reference's against `k_ref / k`.
fn dose_table(md: &mut String, report: &Report) {
    if report.dose_response.is_empty() {
        return;
    }
    let _ = writeln!(md, "## Dose and response: the turn rate times k\n");
    let _ = writeln!(
        md,
        "Studies that differ only in the turn-rate multiplier k. If the optimal gain were set by \
         the turning rate alone, the optimum at k would be the reference's times k_ref / k. The \
         ratio of fitted optima has a 95 % bootstrap interval (paired over the repetitions the \
         two share); the verdict says where the predicted ratio lies. A study without a \
         detectable effect of the gain has no optimum and is not tested.\n"
    );
    let _ = writeln!(
        md,
        "| series | rung | k | permutation p | fitted optimum | its interval | ratio to the reference | its interval | predicted (k_ref / k) | verdict |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
    for series in &report.dose_response {
        for p in &series.points {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                series.name,
                p.rung,
                num(p.turn_scale),
                p.effect_p.map_or("-".into(), p_value),
                num(p.fitted_optimum),
                bracket(p.ci),
                num(p.ratio),
                bracket(p.ratio_ci),
                num(p.predicted),
                p.verdict
            );
        }
    }
    let _ = writeln!(md);
}
