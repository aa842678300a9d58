//! The study file: model, fixed and swept parameters, run length, repetitions; and the runs it
//! lays out, each with its own seed.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Value;
use vswarm_sim::VisionSource;
use vswarm_spec::{Perception, Range};

use crate::error::StudyError;
use crate::hash::stable_hash;
use crate::screen::Screen;
pub use crate::value::{Assignment, value_text};

/// Which model a study runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    /// The idealised agent-based model.
    Abm,
    /// The physics twin with the onboard controller and this vision source.
    Twin(VisionSource),
}

/// How long each run lasts and which part of it the metrics cover.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RunLength {
    Abm {
        steps: u64,
        transient_steps: u64,
        /// Steps after the transient that the metrics cover; `None`: to the end.
        window_steps: Option<u64>,
    },
    Twin {
        duration_s: f64,
        transient_s: f64,
        /// Seconds after the transient that the metrics cover; `None`: to the end.
        window_s: Option<f64>,
    },
}

/// How a study's runs get their seeds (`seeds = "hashed" | "paired"` in the study file).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SeedScheme {
    /// A hash of the study seed, the cell's swept values and the repetition (the default): every
    /// run has its own seed, and adding values to the grid leaves the other runs' seeds alone.
    #[default]
    Hashed,
    /// A hash of the study seed and the repetition only: repetition r of every cell, and of every
    /// study with the same study seed, shares its start placement, calibration spread and noise
    /// streams, so that differences between cells and between studies are paired.
    Paired,
}

impl SeedScheme {
    fn parse(text: &str) -> Result<Self, String> {
        match text {
            "hashed" => Ok(SeedScheme::Hashed),
            "paired" => Ok(SeedScheme::Paired),
            other => Err(format!(
                "key `seeds` = \"{other}\": expected \"paired\" or \"hashed\""
            )),
        }
    }
}

/// A validated study.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// The file it was read from (relative paths inside it are relative to its directory).
    pub path: PathBuf,
    pub name: String,
    pub model: ModelKind,
    pub seed: u64,
    /// How the runs' seeds derive from `seed`.
    pub seeds: SeedScheme,
    pub repetitions: u32,
    pub length: RunLength,
    /// Twin only: summarise only the samples at which no robot avoids a wall (the paper's robot
    /// analysis).
    pub exclude_wall_avoidance: bool,
    /// Twin only: arena and robot model files.
    pub arena: PathBuf,
    pub robot_model: PathBuf,
    /// Parameters set in every run, in file order.
    pub fixed: Vec<Assignment>,
    /// Swept parameters with their values, in file order; the cells are their full grid.
    pub swept: Vec<(String, Vec<Value>)>,
    /// The screen: the grid again at each end of each factor (see [`crate::screen`]).
    pub screen: Option<Screen>,
    /// See [`Study::fingerprint`]; worked out once, as it reads the twin's files.
    fingerprint: String,
}

/// One run of a study: its cell of the grid, its repetition and its seed.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Position of the cell in the grid (the last swept parameter varies fastest).
    pub cell: usize,
    /// The swept parameters' values in this cell.
    pub values: Vec<Assignment>,
    pub repetition: u32,
    pub seed: u64,
    /// Unique within the study: the hashed seed of the run's cell and repetition (its seed, unless
    /// the seeds are paired).
    pub id: u64,
}

impl RunSpec {
    /// The name of the run's file in a run store: its id in hex.
    pub fn key(&self) -> String {
        format!("{:016x}", self.id)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    name: Option<String>,
    model: String,
    vision: Option<String>,
    perception: Option<String>,
    #[serde(default)]
    seed: u64,
    seeds: Option<String>,
    #[serde(default = "one")]
    repetitions: u32,
    duration_s: Option<f64>,
    transient_s: Option<f64>,
    window_s: Option<f64>,
    steps: Option<u64>,
    transient_steps: Option<u64>,
    window_steps: Option<u64>,
    exclude_wall_avoidance: Option<bool>,
    arena: Option<PathBuf>,
    robot_model: Option<PathBuf>,
    #[serde(default)]
    fixed: toml::Table,
    #[serde(default)]
    sweep: toml::Table,
    screen: Option<toml::Table>,
}

fn one() -> u32 {
    1
}

impl Study {
    /// Reads and checks the study file at `path`. Arena and robot model paths it gives are
    /// relative to its directory; without them the twin uses `default_files` (arena, robot model).
    pub fn load(path: &Path, default_files: (&Path, &Path)) -> Result<Self, StudyError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| StudyError(format!("study file {}: {e}", path.display())))?;
        Self::parse(&text, path, default_files)
    }

    /// Parses study text; `path` names it in messages and anchors its relative paths.
    pub fn parse(
        text: &str,
        path: &Path,
        default_files: (&Path, &Path),
    ) -> Result<Self, StudyError> {
        let at = |message: String| StudyError(format!("study file {}: {message}", path.display()));
        let file: StudyFile =
            toml::from_str(text).map_err(|e| at(vswarm_spec::toml_error(text, &e)))?;
        let model = match (file.model.as_str(), file.vision.as_deref()) {
            ("abm", None) => ModelKind::Abm,
            ("abm", Some(v)) => {
                return Err(at(format!(
                    "key `vision` = \"{v}\" applies to model \"twin\" only"
                )));
            }
            ("twin", vision) => ModelKind::Twin(
                vision
                    .map_or(Ok(VisionSource::Oracle), str::parse)
                    .map_err(|e| at(format!("key `vision`: {e}")))?,
            ),
            (other, _) => {
                return Err(at(format!(
                    "key `model` = \"{other}\": expected \"abm\" (the idealised model) or \"twin\""
                )));
            }
        };
        let seeds = file
            .seeds
            .as_deref()
            .map_or(Ok(SeedScheme::Hashed), SeedScheme::parse)
            .map_err(at)?;
        if file.repetitions == 0 {
            return Err(at("key `repetitions` = 0: expected at least 1".into()));
        }
        let length = run_length(&file, model).map_err(at)?;
        let twin_only = [
            (
                "exclude_wall_avoidance",
                file.exclude_wall_avoidance.is_some(),
            ),
            ("arena", file.arena.is_some()),
            ("robot_model", file.robot_model.is_some()),
        ];
        if model == ModelKind::Abm
            && let Some((key, _)) = twin_only.iter().find(|(_, set)| *set)
        {
            return Err(at(format!("key `{key}` applies to model \"twin\" only")));
        }
        let base = path.parent().unwrap_or(Path::new("."));
        let relative = |p: Option<PathBuf>, default: &Path| match p {
            Some(p) if p.is_absolute() => p,
            Some(p) => base.join(p),
            None => default.to_path_buf(),
        };

        let mut fixed: Vec<Assignment> = file.fixed.into_iter().collect();
        if let Some(text) = &file.perception {
            if model == ModelKind::Abm {
                return Err(at(format!(
                    "key `perception` = \"{text}\" applies to model \"twin\" only"
                )));
            }
            let perception = text
                .parse::<Perception>()
                .map_err(|e: String| at(format!("key `perception`: {e}")))?
                .relative_to(base);
            if let Perception::Fitted(file) = &perception {
                vswarm_spec::load_fitted_perception(file)
                    .map_err(|e| at(format!("key `perception` = \"{text}\": {e}")))?;
            }
            // The perception is a shorthand for robot-model settings: they join [fixed], so the
            // fingerprint and the runs see them as any fixed parameter.
            for (name, value) in perception.robot_settings() {
                if fixed.iter().any(|(f, _)| f == name) {
                    return Err(at(format!(
                        "key `perception` = \"{text}\" sets `{name}` itself; remove it from [fixed]"
                    )));
                }
                fixed.push((name.to_string(), value));
            }
        }
        let mut swept = Vec::new();
        for (name, values) in file.sweep {
            if fixed.iter().any(|(f, _)| *f == name) {
                return Err(at(format!(
                    "parameter `{name}` is both in [fixed] and in [sweep]"
                )));
            }
            let values = sweep_values(&name, values).map_err(at)?;
            swept.push((name, values));
        }
        let screen = file
            .screen
            .map(|table| Screen::parse(table, &swept, &fixed))
            .transpose()
            .map_err(at)?;
        let mut study = Self {
            screen,
            path: path.to_path_buf(),
            name: file.name.unwrap_or_else(|| {
                path.file_stem()
                    .map_or("study".into(), |s| s.to_string_lossy().into_owned())
            }),
            model,
            seed: file.seed,
            seeds,
            repetitions: file.repetitions,
            length,
            exclude_wall_avoidance: file.exclude_wall_avoidance.unwrap_or(false),
            arena: relative(file.arena, default_files.0),
            robot_model: relative(file.robot_model, default_files.1),
            fixed,
            swept,
            fingerprint: String::new(),
        };
        study.fingerprint = study.work_out_fingerprint();
        Ok(study)
    }

    /// Number of cells: the grid's, times the screen's blocks.
    pub fn cell_count(&self) -> usize {
        self.grid_count() * self.screen.as_ref().map_or(1, Screen::blocks)
    }

    fn grid_count(&self) -> usize {
        self.swept.iter().map(|(_, v)| v.len()).product()
    }

    /// The swept values of cell `index` (the last swept parameter varies fastest), with the
    /// screen's factor setting of its block.
    pub fn cell(&self, index: usize) -> Vec<Assignment> {
        let grid = self.grid_count();
        let mut values = self.grid_cell(index % grid);
        if let Some(setting) = self.screen.as_ref().and_then(|s| s.setting(index / grid)) {
            values.push(setting);
        }
        values
    }

    fn grid_cell(&self, index: usize) -> Vec<Assignment> {
        let mut rest = index;
        let mut values: Vec<Assignment> = self
            .swept
            .iter()
            .rev()
            .map(|(name, list)| {
                let v = list[rest % list.len()].clone();
                rest /= list.len();
                (name.clone(), v)
            })
            .collect();
        values.reverse();
        values
    }

    /// Every run, cell by cell, repetitions within each cell.
    pub fn runs(&self) -> Vec<RunSpec> {
        (0..self.cell_count())
            .flat_map(|cell| {
                let values = self.cell(cell);
                (0..self.repetitions).map(move |repetition| RunSpec {
                    cell,
                    seed: self.run_seed(&values, repetition),
                    id: self.hashed_seed(&values, repetition),
                    values: values.clone(),
                    repetition,
                })
            })
            .collect()
    }

    /// The seed of repetition `repetition` of the cell with these swept values (see
    /// [`SeedScheme`]).
    pub fn run_seed(&self, values: &[Assignment], repetition: u32) -> u64 {
        match self.seeds {
            SeedScheme::Hashed => self.hashed_seed(values, repetition),
            SeedScheme::Paired => {
                let (seed, rep) = (self.seed.to_string(), repetition.to_string());
                stable_hash(&[&seed, &rep])
            }
        }
    }

    /// A hash of the study seed, the values and the repetition.
    fn hashed_seed(&self, values: &[Assignment], repetition: u32) -> u64 {
        let seed = self.seed.to_string();
        let rep = repetition.to_string();
        let texts: Vec<String> = values
            .iter()
            .map(|(k, v)| format!("{k}={}", value_text(v)))
            .collect();
        let mut parts: Vec<&str> = vec![&seed, &rep];
        parts.extend(texts.iter().map(String::as_str));
        stable_hash(&parts)
    }

    /// Names of every parameter set by the study: swept ones first, then fixed ones.
    pub fn parameter_names(&self) -> Vec<&str> {
        self.swept
            .iter()
            .map(|(n, _)| n.as_str())
            .chain(self.fixed.iter().map(|(n, _)| n.as_str()))
            .collect()
    }

    /// A fingerprint of everything that makes a run's result, besides its cell and seed (the
    /// model, run length, filter, fixed parameters and the twin's arena and robot files): runs
    /// stored under another fingerprint belong to another study.
    pub fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    fn work_out_fingerprint(&self) -> String {
        let fixed: Vec<String> = self
            .fixed
            .iter()
            .map(|(k, v)| format!("{k}={}", value_text(v)))
            .collect();
        let files = match self.model {
            ModelKind::Abm => String::new(),
            ModelKind::Twin(_) => format!(
                "{}|{}",
                std::fs::read_to_string(&self.arena).unwrap_or_default(),
                std::fs::read_to_string(&self.robot_model).unwrap_or_default()
            ),
        };
        let mut parts = vec![
            format!("{:?}", self.model),
            format!("{:?}", self.length),
            self.exclude_wall_avoidance.to_string(),
            fixed.join(";"),
            files,
        ];
        // Hashed seeds leave the fingerprints of studies written before the choice existed alone.
        if self.seeds == SeedScheme::Paired {
            parts.push("seeds=paired".into());
        }
        let refs: Vec<&str> = parts.iter().map(String::as_str).collect();
        format!("{:016x}", stable_hash(&refs))
    }
}

fn run_length(file: &StudyFile, model: ModelKind) -> Result<RunLength, String> {
    let positive = |key: &str, v: f64| {
        Range::POSITIVE
            .check(v)
            .map_err(|e| format!("key `{key}`: {e} (seconds)"))
    };
    match model {
        ModelKind::Abm => {
            if let Some(key) = [
                ("duration_s", file.duration_s.is_some()),
                ("transient_s", file.transient_s.is_some()),
                ("window_s", file.window_s.is_some()),
            ]
            .iter()
            .find(|(_, set)| *set)
            .map(|(k, _)| k)
            {
                return Err(format!(
                    "key `{key}` applies to model \"twin\"; the idealised model counts `steps`, `transient_steps`, `window_steps`"
                ));
            }
            let steps = file.steps.unwrap_or(20_000);
            if steps == 0 {
                return Err("key `steps` = 0: expected at least 1".into());
            }
            let transient_steps = file.transient_steps.unwrap_or(steps / 2);
            let window_steps = file.window_steps;
            if transient_steps + window_steps.unwrap_or(1).max(1) > steps {
                return Err(format!(
                    "keys `transient_steps` = {transient_steps} and `window_steps` = {}: together at most `steps` = {steps}",
                    window_steps.map_or("(rest)".into(), |w| w.to_string())
                ));
            }
            Ok(RunLength::Abm {
                steps,
                transient_steps,
                window_steps,
            })
        }
        ModelKind::Twin(_) => {
            if let Some(key) = [
                ("steps", file.steps.is_some()),
                ("transient_steps", file.transient_steps.is_some()),
                ("window_steps", file.window_steps.is_some()),
            ]
            .iter()
            .find(|(_, set)| *set)
            .map(|(k, _)| k)
            {
                return Err(format!(
                    "key `{key}` applies to model \"abm\"; the twin counts `duration_s`, `transient_s`, `window_s`"
                ));
            }
            let duration_s = positive("duration_s", file.duration_s.unwrap_or(600.0))?;
            let transient_s = file.transient_s.unwrap_or(duration_s / 2.0);
            if !(transient_s.is_finite() && (0.0..duration_s).contains(&transient_s)) {
                return Err(format!(
                    "key `transient_s` = {transient_s}: expected 0 or more and less than `duration_s` = {duration_s}"
                ));
            }
            let window_s = file.window_s.map(|w| positive("window_s", w)).transpose()?;
            if let Some(w) = window_s
                && transient_s + w > duration_s + 1e-9
            {
                return Err(format!(
                    "keys `transient_s` = {transient_s} and `window_s` = {w}: together at most `duration_s` = {duration_s}"
                ));
            }
            Ok(RunLength::Twin {
                duration_s,
                transient_s,
                window_s,
            })
        }
    }
}

/// The values of a swept parameter: a list, or `{ from, to, count }` evenly spaced.
fn sweep_values(name: &str, spec: Value) -> Result<Vec<Value>, String> {
    let key = format!("sweep.{name}");
    let values = match spec {
        Value::Array(list) => list,
        Value::Table(t) => {
            let number = |k: &str| {
                t.get(k)
                    .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                    .ok_or_else(|| format!("key `{key}.{k}`: expected a number"))
            };
            if let Some(extra) = t
                .keys()
                .find(|k| !["from", "to", "count"].contains(&k.as_str()))
            {
                return Err(format!(
                    "key `{key}.{extra}`: unknown; a range has `from`, `to` and `count`"
                ));
            }
            let (from, to) = (number("from")?, number("to")?);
            let count = t
                .get("count")
                .and_then(Value::as_integer)
                .filter(|&c| c >= 1)
                .ok_or_else(|| format!("key `{key}.count`: expected a whole number, at least 1"))?;
            (0..count)
                .map(|i| {
                    let f = if count == 1 {
                        0.0
                    } else {
                        i as f64 / (count - 1) as f64
                    };
                    Value::Float(from + (to - from) * f)
                })
                .collect()
        }
        other => {
            return Err(format!(
                "key `{key}` = {other}: expected a list of values or {{ from, to, count }}"
            ));
        }
    };
    if values.is_empty() {
        return Err(format!(
            "key `{key}` is an empty list: give at least one value"
        ));
    }
    let kinds = |pred: fn(&Value) -> bool| values.iter().filter(|v| pred(v)).count();
    let numbers = kinds(|v| v.is_float() || v.is_integer());
    let texts = kinds(Value::is_str);
    let flags = kinds(Value::is_bool);
    if ![numbers, texts, flags].contains(&values.len()) {
        return Err(format!(
            "key `{key}`: values must all be numbers, all text or all true/false"
        ));
    }
    let mut seen: Vec<String> = Vec::new();
    for v in &values {
        let text = value_text(v);
        if seen.contains(&text) {
            return Err(format!(
                "key `{key}`: value {text} appears twice (a duplicate cell)"
            ));
        }
        seen.push(text);
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Study, StudyError> {
        Study::parse(
            text,
            Path::new("studies/test.toml"),
            (Path::new("arena.toml"), Path::new("robot.toml")),
        )
    }

    #[test]
    fn the_grid_is_the_product_of_the_swept_lists_with_stable_seeds() {
        let study = parse(
            "model = \"abm\"\nrepetitions = 2\nseed = 7\n[fixed]\nfov = 0.5\n[sweep]\nalpha0 = [0.5, 1]\nbeta0 = { from = 0, to = 1, count = 3 }\n",
        )
        .unwrap();
        assert_eq!(study.cell_count(), 6);
        let runs = study.runs();
        assert_eq!(runs.len(), 12);
        assert_eq!(
            runs[2].values,
            vec![
                ("alpha0".to_string(), Value::Float(0.5)),
                ("beta0".to_string(), Value::Float(0.5))
            ]
        );
        let seeds: std::collections::HashSet<u64> = runs.iter().map(|r| r.seed).collect();
        assert_eq!(seeds.len(), 12);
        // A value added to a list moves no other run's seed.
        let wider = parse(
            "model = \"abm\"\nrepetitions = 2\nseed = 7\n[fixed]\nfov = 0.5\n[sweep]\nalpha0 = [0.25, 0.5, 1]\nbeta0 = { from = 0, to = 1, count = 3 }\n",
        )
        .unwrap();
        let wider_seeds: std::collections::HashSet<u64> =
            wider.runs().iter().map(|r| r.seed).collect();
        assert!(seeds.is_subset(&wider_seeds));
        // 1 and 1.0 are the same cell value.
        let int = parse("model = \"abm\"\nseed = 7\n[sweep]\nalpha0 = [1]\n").unwrap();
        let float = parse("model = \"abm\"\nseed = 7\n[sweep]\nalpha0 = [1.0]\n").unwrap();
        assert_eq!(int.runs()[0].seed, float.runs()[0].seed);
    }

    #[test]
    fn paired_seeds_repeat_across_cells_and_studies_and_hashed_ones_stay() {
        let grid = "model = \"abm\"\nrepetitions = 3\nseed = 7\n[sweep]\nbeta0 = [0, 0.5, 1]\n";
        let hashed = parse(grid).unwrap();
        let named = parse(&format!("seeds = \"hashed\"\n{grid}")).unwrap();
        // `hashed` is the default: the same seeds, keys and fingerprint as without the key.
        assert_eq!(hashed.seeds, SeedScheme::Hashed);
        assert_eq!(hashed.runs(), named.runs());
        assert_eq!(hashed.fingerprint(), named.fingerprint());
        assert!(hashed.runs().iter().all(|r| r.id == r.seed));
        let paired = parse(&format!("seeds = \"paired\"\n{grid}")).unwrap();
        let runs = paired.runs();
        for r in &runs {
            let first = runs.iter().find(|o| o.repetition == r.repetition).unwrap();
            assert_eq!(
                r.seed, first.seed,
                "repetition {} of cell {}",
                r.repetition, r.cell
            );
        }
        let distinct: std::collections::HashSet<u64> = runs.iter().map(|r| r.seed).collect();
        assert_eq!(distinct.len(), 3, "one seed per repetition");
        // Keys stay unique (the hashed seeds), so a run store holds every run.
        let keys: std::collections::HashSet<String> = runs.iter().map(|r| r.key()).collect();
        assert_eq!(keys.len(), 9);
        assert_eq!(keys, hashed.runs().iter().map(|r| r.key()).collect());
        assert_ne!(paired.fingerprint(), hashed.fingerprint());
        // Another study with the same study seed shares them, whatever it sweeps.
        let other = parse("seeds = \"paired\"\nmodel = \"abm\"\nrepetitions = 3\nseed = 7\n[sweep]\nalpha0 = [0.25]\n").unwrap();
        let other_seeds: Vec<u64> = other.runs().iter().map(|r| r.seed).collect();
        let own: Vec<u64> = runs
            .iter()
            .filter(|r| r.cell == 0)
            .map(|r| r.seed)
            .collect();
        assert_eq!(other_seeds, own);
        let err = parse(&format!("seeds = \"random\"\n{grid}")).unwrap_err();
        assert!(
            err.0
                .contains("key `seeds` = \"random\": expected \"paired\" or \"hashed\""),
            "{err}"
        );
    }

    #[test]
    fn exact_perception_is_a_shorthand_for_fixed_robot_settings() {
        let exact = parse("model = \"twin\"\nperception = \"exact\"\n").unwrap();
        let names: Vec<&str> = exact.fixed.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "robot.detector.reach.max_range_m",
                "robot.detector.reach.min_box_px",
                "robot.detector.errors.enabled"
            ]
        );
        let estimated = parse("model = \"twin\"\nperception = \"estimated\"\n").unwrap();
        assert!(estimated.fixed.is_empty());
        assert_ne!(exact.fingerprint(), estimated.fingerprint());
    }

    #[test]
    fn a_fitted_perception_is_found_beside_the_study_file() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let study = root.join("studies/perception_validation/fitted.toml");
        let text = "model = \"twin\"\nperception = \"../../robot_models/perception/thymio_ssd_fitted.toml\"\n";
        let defaults = (Path::new("arena.toml"), Path::new("robot.toml"));
        let fitted = Study::parse(text, &study, defaults).unwrap();
        assert_eq!(fitted.fixed.len(), 1);
        let (name, value) = &fitted.fixed[0];
        assert_eq!(name, "robot.detector.fitted");
        let path = value.as_str().unwrap();
        assert!(Path::new(path).is_file(), "{path}");
    }

    #[test]
    fn bad_study_files_are_refused_naming_the_key() {
        let cases = [
            (
                "model = \"abm\"\n[sweep]\nbeta0 = []\n",
                "`sweep.beta0` is an empty list",
            ),
            (
                "model = \"abm\"\n[sweep]\nbeta0 = [0.1, 0.2, 0.1]\n",
                "value 0.1 appears twice",
            ),
            ("model = \"ode\"\n", "key `model` = \"ode\""),
            (
                "model = \"abm\"\nduration_s = 60\n",
                "key `duration_s` applies to model \"twin\"",
            ),
            (
                "model = \"twin\"\nsteps = 60\n",
                "key `steps` applies to model \"abm\"",
            ),
            (
                "model = \"twin\"\nvision = \"camera\"\n",
                "key `vision`: `camera` is not one of `oracle`, `render+gt`, `render+detector`",
            ),
            ("model = \"abm\"\nrepetitions = 0\n", "`repetitions` = 0"),
            ("model = \"abm\"\nrepeats = 2\n", "unknown field `repeats`"),
            (
                "model = \"twin\"\nduration_s = 60\ntransient_s = 60\n",
                "key `transient_s` = 60",
            ),
            (
                "model = \"abm\"\n[fixed]\nbeta0 = 1\n[sweep]\nbeta0 = [1, 2]\n",
                "both in [fixed] and in [sweep]",
            ),
            (
                "model = \"abm\"\n[sweep]\nboundary = [\"torus\", 1]\n",
                "must all be numbers, all text",
            ),
            (
                "model = \"abm\"\nperception = \"exact\"\n",
                "key `perception` = \"exact\" applies to model \"twin\" only",
            ),
            (
                "model = \"twin\"\nperception = \"fuzzy\"\n",
                "key `perception`: unknown perception 'fuzzy': expected exact, estimated or a fitted",
            ),
            (
                "model = \"twin\"\nperception = \"absent.toml\"\n",
                "key `perception` = \"absent.toml\": studies/absent.toml: cannot read",
            ),
            (
                "model = \"twin\"\nperception = \"exact\"\n[fixed]\n\"robot.detector.reach.min_box_px\" = 6\n",
                "sets `robot.detector.reach.min_box_px` itself",
            ),
        ];
        for (text, expected) in cases {
            let err = parse(text).unwrap_err().to_string();
            assert!(
                err.starts_with("study file studies/test.toml: ") && err.contains(expected),
                "{text:?}: {err}"
            );
        }
    }
}
