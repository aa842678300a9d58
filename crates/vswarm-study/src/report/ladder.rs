//! The embodiment ladder file: the rungs from the idealised model to the twin, each a study's
//! output directory, what changed and which rung it is compared with, and the pre-registered
//! contrast every rung is judged by: P at the high gains minus P at the low gains, differenced
//! between each rung and the rung it is compared with.
//!
//! ```toml
//! [contrast]
//! low = [0.1, 0.25]                # gains of every rung's grid
//! high = [1.75, 2.5, 4]
//!
//! [[rung]]
//! name = "idealised model"
//! study = "abm"                    # output directory, relative to this file
//! change = "the paper's model"
//!
//! [[rung]]
//! name = "+ robot timing"
//! study = "abm_timing"
//! change = "decisions at the camera's 5 Hz"
//! against = "idealised model"      # optional: the rung before
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// One rung as written in the file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RungEntry {
    name: String,
    study: PathBuf,
    change: String,
    against: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LadderFile {
    contrast: Option<ContrastSets>,
    rung: Vec<RungEntry>,
    #[serde(default)]
    dose_response: Vec<DoseEntry>,
}

/// A dose-response series as written: rungs by name, each with its turn-rate multiplier.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DoseEntry {
    name: String,
    rungs: Vec<String>,
    turn_scale: Vec<f64>,
}

/// A dose-response series: the rungs (indices into the ladder) whose only difference is the
/// turn-rate multiplier `k`, the first the reference. If the optimum were set by the turning
/// gain alone, it would scale as `k_ref / k`.
#[derive(Clone, Debug, PartialEq)]
pub struct DoseResponse {
    pub name: String,
    pub rungs: Vec<usize>,
    pub turn_scale: Vec<f64>,
}

/// The pre-registered contrast: P at the `high` gains minus P at the `low` gains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContrastSets {
    pub low: Vec<f64>,
    pub high: Vec<f64>,
}

/// A ladder file, read and checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Ladder {
    pub rungs: Vec<Rung>,
    pub contrast: Option<ContrastSets>,
    pub dose_response: Vec<DoseResponse>,
}

/// One rung, resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Rung {
    pub name: String,
    pub dir: PathBuf,
    pub change: String,
    /// Index of the rung it is compared with (`None` for the first).
    pub against: Option<usize>,
}

/// Reads the ladder file; the error names the file, the rung or set and the key. That the
/// contrast's gains are on each rung's grid is checked when the rungs' results are read.
pub fn read_ladder(path: &Path) -> Result<Ladder, String> {
    let at = |e: String| format!("{}: {e}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| at(e.to_string()))?;
    let file: LadderFile =
        toml::from_str(&text).map_err(|e| at(vswarm_spec::toml_error(&text, &e)))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let mut rungs: Vec<Rung> = Vec::new();
    for (k, entry) in file.rung.into_iter().enumerate() {
        if rungs.iter().any(|r| r.name == entry.name) {
            return Err(at(format!(
                "rung[{k}]: name = \"{}\" is used twice",
                entry.name
            )));
        }
        let against = match entry.against {
            Some(name) => Some(rungs.iter().position(|r| r.name == name).ok_or_else(|| {
                at(format!(
                    "rung[{k}]: against = \"{name}\" names no rung before it; rungs \
                             before: {:?}",
                    rungs.iter().map(|r| r.name.as_str()).collect::<Vec<_>>()
                ))
            })?),
            None => k.checked_sub(1),
        };
        rungs.push(Rung {
            name: entry.name,
            dir: base.join(entry.study),
            change: entry.change,
            against,
        });
    }
    if rungs.is_empty() {
        return Err(at("no [[rung]]".into()));
    }
    if let Some(sets) = &file.contrast {
        for (key, set) in [("low", &sets.low), ("high", &sets.high)] {
            if set.is_empty() {
                return Err(at(format!(
                    "contrast.{key} = []: list at least one gain of the rungs' grid"
                )));
            }
            if let Some(bad) = set.iter().find(|g| !g.is_finite() || **g < 0.0) {
                return Err(at(format!(
                    "contrast.{key}: {bad} is not a gain; expected finite numbers >= 0"
                )));
            }
        }
        if let Some(both) = sets.low.iter().find(|g| sets.high.contains(g)) {
            return Err(at(format!(
                "contrast: {both} is in both low and high; the two sets must not overlap"
            )));
        }
    }
    let mut dose_response = Vec::new();
    for (k, entry) in file.dose_response.into_iter().enumerate() {
        let key = |field: &str| format!("dose_response[{k}] (\"{}\").{field}", entry.name);
        if entry.rungs.len() < 2 || entry.rungs.len() != entry.turn_scale.len() {
            return Err(at(format!(
                "{} and turn_scale: expected two or more rungs, each with its multiplier; got {} \
                 rungs and {} multipliers",
                key("rungs"),
                entry.rungs.len(),
                entry.turn_scale.len()
            )));
        }
        if let Some(bad) = entry
            .turn_scale
            .iter()
            .find(|k| !(k.is_finite() && **k > 0.0))
        {
            return Err(at(format!(
                "{} = {bad}: expected finite numbers > 0",
                key("turn_scale")
            )));
        }
        let ids = entry
            .rungs
            .iter()
            .map(|name| {
                rungs.iter().position(|r| &r.name == name).ok_or_else(|| {
                    at(format!(
                        "{}: \"{name}\" names no rung; rungs: {:?}",
                        key("rungs"),
                        rungs.iter().map(|r| r.name.as_str()).collect::<Vec<_>>()
                    ))
                })
            })
            .collect::<Result<_, _>>()?;
        dose_response.push(DoseResponse {
            name: entry.name,
            rungs: ids,
            turn_scale: entry.turn_scale,
        });
    }
    Ok(Ladder {
        rungs,
        contrast: file.contrast,
        dose_response,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_ladder(text: &str) -> Result<Ladder, String> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ladder.toml");
        std::fs::write(&path, text).unwrap();
        read_ladder(&path).map_err(|e| e.replace(&path.display().to_string(), "FILE"))
    }

    fn parse(text: &str) -> Result<Vec<Rung>, String> {
        parse_ladder(text).map(|l| l.rungs)
    }

    #[test]
    fn rungs_compare_with_the_one_before_unless_told() {
        let rungs = parse(
            "[[rung]]\nname = \"a\"\nstudy = \"x\"\nchange = \"start\"\n\
             [[rung]]\nname = \"b\"\nstudy = \"y\"\nchange = \"one\"\n\
             [[rung]]\nname = \"c\"\nstudy = \"z\"\nchange = \"two\"\nagainst = \"a\"\n",
        )
        .unwrap();
        let against: Vec<Option<usize>> = rungs.iter().map(|r| r.against).collect();
        assert_eq!(against, [None, Some(0), Some(0)]);
        assert!(rungs[1].dir.ends_with("y"));
    }

    #[test]
    fn bad_ladders_are_named() {
        let err = parse("[[rung]]\nname = \"a\"\nstudy = \"x\"\nchange = \"s\"\nagainst = \"b\"\n")
            .unwrap_err();
        assert!(
            err.contains("FILE: rung[0]: against = \"b\" names no rung"),
            "{err}"
        );
        let err = parse("[[rung]]\nname = \"a\"\nstudy = \"x\"\n").unwrap_err();
        assert!(err.contains("missing field `change`"), "{err}");
        let err = parse("rung = []\n").unwrap_err();
        assert!(err.contains("no [[rung]]"), "{err}");
    }

    #[test]
    fn the_contrast_is_read_and_bad_sets_are_named() {
        let rung = "[[rung]]\nname = \"a\"\nstudy = \"x\"\nchange = \"s\"\n";
        let ladder =
            parse_ladder(&format!("[contrast]\nlow = [0.1]\nhigh = [2, 4]\n{rung}")).unwrap();
        assert_eq!(
            ladder.contrast,
            Some(ContrastSets {
                low: vec![0.1],
                high: vec![2.0, 4.0]
            })
        );
        assert_eq!(parse_ladder(rung).unwrap().contrast, None);
        let err = parse_ladder(&format!("[contrast]\nlow = []\nhigh = [4]\n{rung}")).unwrap_err();
        assert!(
            err.starts_with("FILE: contrast.low = []: list at least one gain"),
            "{err}"
        );
        let err = parse_ladder(&format!("[contrast]\nlow = [1]\nhigh = []\n{rung}")).unwrap_err();
        assert!(err.contains("contrast.high = []"), "{err}");
        let err =
            parse_ladder(&format!("[contrast]\nlow = [1]\nhigh = [1, 2]\n{rung}")).unwrap_err();
        assert!(err.contains("contrast: 1 is in both low and high"), "{err}");
        let err = parse_ladder(&format!("[contrast]\nlow = [-1]\nhigh = [2]\n{rung}")).unwrap_err();
        assert!(err.contains("contrast.low: -1 is not a gain"), "{err}");
        let err = parse_ladder(&format!(
            "[contrast]\nlow = [1]\nmid = [2]\nhigh = [3]\n{rung}"
        ))
        .unwrap_err();
        assert!(err.contains("unknown field `mid`"), "{err}");
    }

    #[test]
    fn dose_response_series_name_their_rungs_and_positive_multipliers() {
        let rungs = "[[rung]]\nname = \"a\"\nstudy = \"x\"\nchange = \"s\"\n\
                     [[rung]]\nname = \"b\"\nstudy = \"y\"\nchange = \"k\"\n";
        let series = |names: &str, ks: &str| {
            parse_ladder(&format!(
                "{rungs}[[dose_response]]\nname = \"d\"\nrungs = {names}\nturn_scale = {ks}\n"
            ))
        };
        let ladder = series("[\"a\", \"b\"]", "[1, 0.25]").unwrap();
        assert_eq!(ladder.dose_response[0].rungs, [0, 1]);
        assert_eq!(ladder.dose_response[0].turn_scale, [1.0, 0.25]);
        for (names, ks, needle) in [
            (
                "[\"a\", \"b\"]",
                "[1, 0]",
                "dose_response[0] (\"d\").turn_scale = 0: expected",
            ),
            (
                "[\"a\", \"b\"]",
                "[1, -0.5]",
                "turn_scale = -0.5: expected finite numbers > 0",
            ),
            ("[\"a\", \"c\"]", "[1, 0.5]", "\"c\" names no rung"),
            ("[\"a\"]", "[1]", "expected two or more rungs"),
            ("[\"a\", \"b\"]", "[1]", "got 2 rungs and 1 multipliers"),
        ] {
            let err = series(names, ks).unwrap_err();
            assert!(err.starts_with("FILE: ") && err.contains(needle), "{err}");
        }
    }
}
