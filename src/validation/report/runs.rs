//! The runs a report reads: a test's summary and files on each engine, where they exist,
//! and whether two CSV files agree.

use std::path::{Path, PathBuf};

use super::ENGINES;
use crate::engine::EngineKind;
use crate::error::Result;
use crate::lab::{LabTest, Preset, Registered, TestKind};
use crate::output::CsvTable;
use crate::validation::{run_dir, RunInfo};

/// One run found in the campaign folder, with its typed summary.
pub(super) struct Run<S> {
    pub(super) dir: PathBuf,
    pub(super) info: RunInfo,
    pub(super) summary: S,
}

impl<S> Run<S> {
    /// The run of `test` on `engine`, if it has a `run.json`; its summary read by `read`,
    /// which fails (naming the file and the field) on a summary that lacks a field.
    pub(super) fn load(
        root: &Path,
        preset: Preset,
        test: TestKind,
        engine: EngineKind,
        read: impl Fn(&Path) -> Result<S>,
    ) -> Result<Option<Run<S>>> {
        let dir = run_dir(root, preset, test, engine);
        let Some(info) = RunInfo::read(&dir) else { return Ok(None) };
        let summary = read(&dir)?;
        Ok(Some(Run { dir, info, summary }))
    }

    pub(super) fn table(&self, name: &str) -> Option<CsvTable> {
        CsvTable::read(&self.dir.join(name)).ok()
    }
}

/// The runs of one test on both engines.
pub(super) struct Pair<S>(pub(super) [Option<Run<S>>; 2]);

impl<S> Pair<S> {
    /// The runs of test `T`, read by its own [`LabTest::read_summary`].
    pub(super) fn load<T: LabTest<Summary = S> + Registered>(root: &Path, preset: Preset) -> Result<Pair<S>> {
        Self::load_with(root, preset, T::KIND, T::read_summary)
    }

    /// The runs of `test`, their summaries read by `read`.
    pub(super) fn load_with(
        root: &Path,
        preset: Preset,
        test: TestKind,
        read: impl Fn(&Path) -> Result<S>,
    ) -> Result<Pair<S>> {
        let [a, b] = ENGINES;
        Ok(Pair([Run::load(root, preset, test, a, &read)?, Run::load(root, preset, test, b, &read)?]))
    }

    pub(super) fn any(&self) -> bool {
        self.0.iter().any(|r| r.is_some())
    }

    pub(super) fn runs(&self) -> impl Iterator<Item = (EngineKind, &Run<S>)> {
        ENGINES.into_iter().zip(&self.0).filter_map(|(e, r)| r.as_ref().map(|r| (e, r)))
    }

    /// The summary of the first engine that ran.
    pub(super) fn first(&self) -> Option<&S> {
        self.runs().next().map(|(_, r)| &r.summary)
    }

    pub(super) fn value(&self, f: impl Fn(&Run<S>) -> Option<f64>) -> [Option<f64>; 2] {
        [self.0[0].as_ref().and_then(&f), self.0[1].as_ref().and_then(&f)]
    }

    /// The run table's rows of this test.
    pub(super) fn info_rows(&self) -> [Option<&RunInfo>; 2] {
        [self.0[0].as_ref().map(|r| &r.info), self.0[1].as_ref().map(|r| &r.info)]
    }
}

/// Compares the CSVs that `a` and `b` (and their subfolders) both have: how many, whether
/// all are the same bytes, and how many only one of them has.
pub(super) fn csv_identical(a: &Path, b: &Path) -> Option<(usize, bool, usize)> {
    pub(super) fn walk(dir: &Path, rel: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
        entries.sort();
        for p in entries {
            let name = rel.join(p.file_name().unwrap_or_default());
            if p.is_dir() {
                walk(&p, &name, out);
            } else if p.extension().is_some_and(|x| x == "csv") {
                out.push(name);
            }
        }
    }
    let (mut in_a, mut in_b) = (Vec::new(), Vec::new());
    walk(a, Path::new(""), &mut in_a);
    walk(b, Path::new(""), &mut in_b);
    let shared: Vec<&PathBuf> = in_a.iter().filter(|f| in_b.contains(f)).collect();
    if shared.is_empty() {
        return None;
    }
    let same = shared.iter().all(|f| match (std::fs::read(a.join(f)), std::fs::read(b.join(f))) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    });
    Some((shared.len(), same, in_a.len() + in_b.len() - 2 * shared.len()))
}
