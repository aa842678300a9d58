//! Outcomes of cases, counted per file.

use std::collections::BTreeMap;
use std::fmt;

use serde::Serialize;

/// One case's outcome: its name and, if it failed, each kind of difference with a description
/// of the first one (inputs and both outputs).
#[derive(Clone, Debug, Default)]
pub struct CaseOutcome {
    pub case: String,
    pub failures: BTreeMap<&'static str, String>,
}

impl CaseOutcome {
    pub fn new(case: String) -> Self {
        Self {
            case,
            failures: BTreeMap::new(),
        }
    }

    /// Records a difference of `kind`, keeping the first description of each kind.
    pub fn fail(&mut self, kind: &'static str, detail: impl FnOnce() -> String) {
        self.failures.entry(kind).or_insert_with(detail);
    }
}

/// The first failing case of a file.
#[derive(Clone, Debug, Serialize)]
pub struct FirstFailure {
    pub case: String,
    pub kinds: Vec<String>,
    /// The inputs and both outputs where the case first differs, per kind.
    pub details: BTreeMap<String, String>,
}

/// One file's cases and failures.
#[derive(Clone, Debug, Serialize)]
pub struct FileReport {
    pub file: String,
    pub cases: usize,
    pub failed: usize,
    /// Failing cases per kind of difference (a case can differ in several kinds).
    pub failures_by_kind: BTreeMap<String, usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_failure: Option<FirstFailure>,
}

impl FileReport {
    pub(crate) fn new(file: &str) -> Self {
        Self {
            file: file.to_string(),
            cases: 0,
            failed: 0,
            failures_by_kind: BTreeMap::new(),
            first_failure: None,
        }
    }

    pub(crate) fn add(&mut self, outcome: CaseOutcome) {
        self.cases += 1;
        if outcome.failures.is_empty() {
            return;
        }
        self.failed += 1;
        for kind in outcome.failures.keys() {
            *self.failures_by_kind.entry(kind.to_string()).or_default() += 1;
        }
        if self.first_failure.is_none() {
            self.first_failure = Some(FirstFailure {
                case: outcome.case,
                kinds: outcome.failures.keys().map(|k| k.to_string()).collect(),
                details: outcome
                    .failures
                    .into_iter()
                    .map(|(k, d)| (k.to_string(), d))
                    .collect(),
            });
        }
    }
}

/// Every file's report and the total of failing cases.
#[derive(Clone, Debug, Serialize)]
pub struct ConformanceReport {
    pub files: Vec<FileReport>,
    pub failed: usize,
}

impl ConformanceReport {
    pub(crate) fn new(files: Vec<FileReport>) -> Self {
        let failed = files.iter().map(|f| f.failed).sum();
        Self { files, failed }
    }
}

impl fmt::Display for ConformanceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for file in &self.files {
            writeln!(
                f,
                "{:<20} {:>5} cases  {:>5} failed",
                file.file, file.cases, file.failed
            )?;
            for (kind, n) in &file.failures_by_kind {
                writeln!(f, "    {kind}: {n}")?;
            }
            if let Some(first) = &file.first_failure {
                writeln!(f, "    first failing case: {}", first.case)?;
                for (kind, detail) in &first.details {
                    writeln!(f, "      {kind}: {detail}")?;
                }
            }
        }
        let cases: usize = self.files.iter().map(|f| f.cases).sum();
        write!(f, "{cases} cases, {} failed", self.failed)
    }
}
