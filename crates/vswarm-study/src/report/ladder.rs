//! The embodiment ladder file: the rungs from the idealised model to the twin, each a study's
//! output directory, what changed and which rung it is compared with.
//!
//! ```toml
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

use serde::Deserialize;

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
    rung: Vec<RungEntry>,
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

/// Reads the ladder file; the error names the file, the rung and the key.
pub fn read_ladder(path: &Path) -> Result<Vec<Rung>, String> {
    let at = |e: String| format!("{}: {e}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| at(e.to_string()))?;
    let file: LadderFile = toml::from_str(&text).map_err(|e| at(e.message().trim().to_string()))?;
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
    Ok(rungs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Vec<Rung>, String> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ladder.toml");
        std::fs::write(&path, text).unwrap();
        read_ladder(&path).map_err(|e| e.replace(&path.display().to_string(), "FILE"))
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
}
