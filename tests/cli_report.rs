//! The `report` subcommand on studies whose `results.csv` is written here with a known shape: it
//! tests for an effect before it locates an optimum, gives the ladder's pre-registered contrast
//! and its difference-in-differences, the complete-case figures and P before the wall filter;
//! its figures do not depend on the order the studies are given in; a bad contrast is refused.

mod common;

use common::{assert_ok, vswarm};
use std::collections::BTreeMap;
use std::path::Path;

const GRID: [f64; 5] = [0.0, 0.1, 0.25, 1.75, 4.0];

/// A deterministic noise in [-0.5, 0.5) from two counters.
fn noise(a: usize, b: usize) -> f64 {
    let mut h = (a as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ (b as u64).wrapping_add(0x1234);
    h ^= h >> 31;
    h = h.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h ^= h >> 29;
    (h >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// Writes `dir/results.csv` of a twin (`twin`) or idealised study of `reps` repetitions whose
/// mean P at gain index j is `0.5 + curve(j)`; the runs `lost` (repetition, index) have no P.
fn write_results(
    dir: &Path,
    twin: bool,
    reps: usize,
    salt: usize,
    curve: impl Fn(usize) -> f64,
    lost: &[(usize, usize)],
) {
    std::fs::create_dir_all(dir).unwrap();
    let mut text = String::from(
        "beta0,alpha0,repetition,seed,polarization,mean_distance,overlap_percent,circularity,\
         largest_cluster,stand_off_percent,samples,fault_count,polarization_unfiltered,\
         samples_unfiltered\n",
    );
    for (j, gain) in GRID.iter().enumerate() {
        for r in 0..reps {
            let luck = 0.1 * noise(r, 999);
            let p = 0.5 + curve(j) + luck + 0.1 * noise(salt * 1000 + r, j);
            let (p, samples) = if lost.contains(&(r, j)) {
                ("NaN".to_string(), 0)
            } else {
                (p.to_string(), 900)
            };
            let seed = if twin { 7000 + r } else { r };
            let (faults, unfiltered, before) = if twin {
                ("0".to_string(), (0.45 + luck).to_string(), "1000")
            } else {
                ("NaN".to_string(), "NaN".to_string(), "NaN")
            };
            text += &format!(
                "{gain},0.9,{r},{seed},{p},1,0,0.5,5,10,{samples},{faults},{unfiltered},{before}\n"
            );
        }
    }
    std::fs::write(dir.join("results.csv"), text).unwrap();
}

const CONTRAST: &str = "[contrast]\nlow = [0.1, 0.25]\nhigh = [1.75, 4]\n";

/// Five studies: an idealised one with a clear interior peak, and four twin ones sharing seeds
/// (flat, peaked, high-gain rise, flat with lost runs).
fn studies(dir: &Path) {
    let peak = |j: usize| [0.0, 0.15, 0.2, 0.05, -0.05][j];
    write_results(&dir.join("ideal"), false, 12, 1, peak, &[]);
    write_results(&dir.join("flat"), true, 12, 2, |_| 0.0, &[]);
    write_results(&dir.join("peaked"), true, 12, 3, peak, &[]);
    write_results(&dir.join("rising"), true, 12, 4, |j| 0.06 * j as f64, &[]);
    write_results(&dir.join("lossy"), true, 12, 5, |_| 0.0, &[(0, 4), (3, 1)]);
}

fn rung(name: &str, study: &str, against: Option<&str>) -> String {
    let against = against.map_or(String::new(), |a| format!("against = \"{a}\"\n"));
    format!("[[rung]]\nname = \"{name}\"\nstudy = \"{study}\"\nchange = \"{name}\"\n{against}")
}

fn report(dir: &Path, ladder: &str, ablations: &[&str], out: &str) -> serde_json::Value {
    let ladder_file = format!("{out}_ladder.toml");
    std::fs::write(dir.join(&ladder_file), ladder).unwrap();
    let md = format!("{out}.md");
    let json = format!("{out}.json");
    let mut args = vec!["report", "--idealised", "ideal", "--twin", "flat"];
    for a in ablations {
        args.extend(["--ablation", a]);
    }
    args.extend(["--ladder", &ladder_file, "--out", &md, "--json", &json]);
    assert_ok(&vswarm(&args, dir));
    serde_json::from_slice(&std::fs::read(dir.join(&json)).unwrap()).unwrap()
}

/// Each list of the report's JSON keyed by its label, so that order does not count.
fn by_label(
    json: &serde_json::Value,
    list: &str,
    key: &str,
) -> BTreeMap<String, serde_json::Value> {
    json[list]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| (v[key].as_str().unwrap().to_string(), v.clone()))
        .collect()
}

#[test]
fn the_report_tests_for_an_effect_before_it_locates_and_differences_the_contrast() {
    let dir = tempfile::tempdir().unwrap();
    studies(dir.path());
    let ladder = format!(
        "{CONTRAST}{}{}{}{}{}{}",
        rung("ideal", "ideal", None),
        rung("flat twin", "flat", None),
        rung("peaked twin", "peaked", Some("flat twin")),
        rung("rising twin", "rising", Some("flat twin")),
        rung("peaked again", "peaked", Some("flat twin")),
        "[[dose_response]]\nname = \"turns\"\n\
         rungs = [\"peaked twin\", \"peaked again\", \"flat twin\", \"rising twin\"]\n\
         turn_scale = [1, 1, 0.5, 0.25]\n",
    );
    let json = report(dir.path(), &ladder, &["lossy=lossy"], "r");
    // The dose-response series: the same study at the same k is consistent with 1/k, a flat one
    // is not tested, and the rising one has its ratio against the prediction of 4.
    let points = json["dose_response"][0]["points"].as_array().unwrap();
    assert_eq!(points[0]["verdict"], "the reference");
    assert_eq!(points[1]["verdict"], "consistent with 1/k");
    assert_eq!(points[1]["ratio"], 1.0);
    assert_eq!(points[1]["paired"], true);
    assert_eq!(
        points[2]["verdict"],
        "not tested: no detectable effect of the gain here"
    );
    assert_eq!(points[3]["predicted"], 4.0);
    let ratio = points[3]["ratio"].as_f64().unwrap();
    assert!(ratio > 1.0, "{}", points[3]);
    let expected = if points[3]["ratio_ci"][1].as_f64().unwrap() < 4.0 {
        "moves less than 1/k"
    } else if points[3]["ratio_ci"][0].as_f64().unwrap() > 4.0 {
        "moves more than 1/k"
    } else {
        "consistent with 1/k"
    };
    assert_eq!(points[3]["verdict"], expected);
    let studies = by_label(&json, "studies", "label");
    let effect = |label: &str| studies[label]["effect_test"].clone();
    for label in [
        "idealised model",
        "twin",
        "peaked twin",
        "rising twin",
        "lossy",
    ] {
        let test = effect(label);
        assert_eq!(test["method"], "permutation within repetitions", "{label}");
        assert!(test["statistic"].as_f64().unwrap() >= 0.0, "{label}");
        assert!(studies[label]["anova"]["p"].as_f64().is_some(), "{label}");
    }
    // The flat twin: no effect, so no headline optimum, though the fitted one is in the JSON.
    assert!(
        effect("twin")["p"].as_f64().unwrap() > 0.05,
        "{}",
        effect("twin")
    );
    assert!(studies["twin"]["headline_optimum"].is_null());
    assert!(studies["twin"]["optimum"]["fitted"].as_f64().is_some());
    // The peaked ones: an effect, and an optimum.
    for label in ["idealised model", "peaked twin", "rising twin"] {
        assert!(
            effect(label)["p"].as_f64().unwrap() < 0.01,
            "{label}: {}",
            effect(label)
        );
        assert!(
            studies[label]["headline_optimum"].as_f64().is_some(),
            "{label}"
        );
    }
    // The rungs' contrasts: the rising twin's high-minus-low exceeds the flat one's, paired.
    let rungs = by_label(&json, "ladder", "rung");
    let rising = &rungs["rising twin"]["contrast"];
    assert_eq!(rising["low"], serde_json::json!([0.1, 0.25]));
    assert_eq!(rising["high"], serde_json::json!([1.75, 4.0]));
    assert_eq!(rising["paired"], true);
    // The truth: (0.06 (3 + 4) / 2) - (0.06 (1 + 2) / 2) = 0.12, less the flat twin's noise.
    let estimate = rising["estimate"].as_f64().unwrap();
    let ci = rising["ci"].as_array().unwrap();
    assert!((estimate - 0.12).abs() < 0.06, "{rising}");
    assert!(ci[0].as_f64().unwrap() > 0.0, "{rising}");
    assert_eq!(rising["verdict"], "above");
    // The idealised rung against nothing: its own contrast; the ideal is not paired with a twin.
    assert!(rungs["ideal"]["contrast"]["estimate"].as_f64().unwrap() < 0.0);
    // Complete-case figures: the lossy study lost two repetitions.
    assert_eq!(studies["lossy"]["complete_case"]["repetitions"], 10);
    assert_eq!(studies["twin"]["complete_case"]["repetitions"], 12);
    assert!(
        studies["lossy"]["complete_case"]["effect_test"]["p"]
            .as_f64()
            .is_some()
    );
    // P before the wall filter, with the share of time points kept (900 of 1000).
    let wall = &studies["twin"]["wall_filter"];
    assert_eq!(wall["p_unfiltered"].as_array().unwrap().len(), GRID.len());
    assert!(
        (wall["time_points_kept"].as_f64().unwrap() - 0.9).abs() < 1e-12,
        "{wall}"
    );
    assert_eq!(
        studies["idealised model"]["wall_filter"]["time_points_kept"],
        1.0
    );
    // The Markdown says it in words.
    let md = std::fs::read_to_string(dir.path().join("r.md")).unwrap();
    assert!(md.contains("## Does P depend on `beta0` at all?"), "{md}");
    assert!(md.contains("no effect detectable"), "{md}");
    assert!(md.contains("## The pre-registered contrast"), "{md}");
    assert!(md.contains("## P with and without the wall filter"), "{md}");
    assert!(
        md.contains("## Dose and response: the turn rate times k"),
        "{md}"
    );
    assert!(
        md.lines()
            .any(|l| l.starts_with("| twin | twin | 12 |") && l.contains("none detectable")),
        "{md}"
    );
    assert!(
        md.contains("**Twin against idealised model.** Not compared: the twin has no detectable"),
        "{md}"
    );
}

#[test]
fn the_reports_figures_do_not_depend_on_the_order_of_its_studies() {
    let dir = tempfile::tempdir().unwrap();
    studies(dir.path());
    let first = format!(
        "{CONTRAST}{}{}{}{}",
        rung("ideal", "ideal", None),
        rung("flat twin", "flat", None),
        rung("peaked twin", "peaked", Some("flat twin")),
        rung("rising twin", "rising", Some("flat twin")),
    );
    let reordered = format!(
        "{CONTRAST}{}{}{}{}",
        rung("ideal", "ideal", None),
        rung("flat twin", "flat", None),
        rung("rising twin", "rising", Some("flat twin")),
        rung("peaked twin", "peaked", Some("flat twin")),
    );
    let a = report(dir.path(), &first, &["lossy=lossy", "again=peaked"], "a");
    let b = report(
        dir.path(),
        &reordered,
        &["again=peaked", "lossy=lossy"],
        "b",
    );
    assert_eq!(
        by_label(&a, "studies", "label"),
        by_label(&b, "studies", "label")
    );
    assert_eq!(
        by_label(&a, "ladder", "rung"),
        by_label(&b, "ladder", "rung")
    );
    assert_eq!(
        by_label(&a, "shifts", "label"),
        by_label(&b, "shifts", "label")
    );
    assert_eq!(
        by_label(&a, "checks", "name"),
        by_label(&b, "checks", "name")
    );
    // Without the ladder, the twin's own figures are still the same.
    let md = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
    assert!(md("a.md").contains("## Ablations") && md("b.md").contains("## Ablations"));
}

#[test]
fn a_contrast_off_the_grid_or_an_empty_set_is_refused_and_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    studies(dir.path());
    let rungs = format!(
        "{}{}",
        rung("ideal", "ideal", None),
        rung("twin", "flat", None)
    );
    for (contrast, needle) in [
        (
            "[contrast]\nlow = [0.3]\nhigh = [4]\n",
            "contrast.low = 0.3 is not on the beta0 grid of study \"idealised model\" (ideal/results.csv)",
        ),
        (
            "[contrast]\nlow = [0.1]\nhigh = [5]\n",
            "contrast.high = 5 is not on the beta0 grid",
        ),
        (
            "[contrast]\nlow = []\nhigh = [4]\n",
            "contrast.low = []: list at least one gain",
        ),
        (
            "[contrast]\nlow = [0.1]\nhigh = []\n",
            "contrast.high = []: list at least one gain",
        ),
    ] {
        std::fs::write(dir.path().join("bad.toml"), format!("{contrast}{rungs}")).unwrap();
        let o = vswarm(
            &[
                "report",
                "--idealised",
                "ideal",
                "--twin",
                "flat",
                "--ladder",
                "bad.toml",
                "--out",
                "bad.md",
                "--json",
                "bad.json",
            ],
            dir.path(),
        );
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{contrast}: {stderr}");
        assert!(
            stderr.contains("bad.toml") && stderr.contains(needle),
            "{contrast}: {stderr}"
        );
        for file in ["bad.md", "bad.json", "bad_polarization.png"] {
            assert!(
                !dir.path().join(file).exists(),
                "{file} written for {contrast}"
            );
        }
    }
}
