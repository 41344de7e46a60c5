//! Running an experiment: the output folder (refused if it holds results, unless forced),
//! the runs of a sweep in parallel, results written as they go, checkpoints of the long tests
//! (compressions, stacked shear, wall) at intervals, a combined summary, and resuming an interrupted run.
//!
//! The folder holds `experiment.toml` (the file as run, which `--resume` reads back),
//! `run.json`, and the lab test's outputs (`summary.json`, CSVs, plots) with its
//! checkpoints in `checkpoints/`; a sweep puts each run's in `points/NN_key=value/` and
//! writes a combined `summary.json` and `summary.csv`. A finished run leaves `.complete`
//! and no checkpoints. The bag tensile and friction tests are short and have no
//! checkpoints: an interrupted one starts again.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use super::{locate, parse, Experiment, ExperimentError, Point, RunFailure, Source};
use crate::error::Error;
use crate::lab::context::RunContext;
use crate::lab::{dispatch, LabTest, SweepPoint, TestVisitor};
use crate::output::write_json;

/// How to run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// The output folder instead of the file's.
    pub out: Option<PathBuf>,
    /// Overwrite the results of an earlier run in the folder.
    pub force: bool,
    /// No progress lines.
    pub quiet: bool,
    /// Seconds between checkpoints instead of the file's.
    pub checkpoint_seconds: Option<f64>,
}

/// What a run produced.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// The output folder.
    pub dir: PathBuf,
    /// The summary: the lab test's for a single run, the combined one for a sweep.
    pub summary: Value,
    /// A table of the main results, one line per run.
    pub table: String,
    /// Runs that were already complete (resumed sweeps).
    pub skipped: usize,
}

/// Files of an earlier run that make a folder "hold results".
const MARKERS: [&str; 5] = ["summary.json", "checkpoints", "points", "experiment.toml", ".complete"];

/// Runs `exp` into its folder (or `opts.out`), refusing a folder that holds results
/// unless `opts.force`.
pub fn run(exp: &Experiment, opts: &RunOptions) -> Result<RunReport, ExperimentError> {
    let dir = opts.out.clone().unwrap_or_else(|| exp.default_dir());
    let mut held: Vec<&str> = MARKERS.iter().copied().filter(|m| dir.join(m).exists()).collect();
    if held == ["experiment.toml"] {
        // No results and no checkpoints: what is left of a run that failed (or was killed
        // before its first checkpoint), which nothing would resume.
        if !opts.quiet {
            crate::errln!(
                "{}: holds only the record of a run that did not finish (no results, no checkpoints); running again \
                 there",
                dir.display()
            );
        }
        held.clear();
    }
    if !held.is_empty() {
        if !opts.force {
            return Err(ExperimentError::Refused(format!(
                "{}: the output folder already holds results ({}); pass --force to overwrite them, \
                 `--resume {}` to continue that run, or --out DIR for another folder",
                dir.display(),
                held.join(", "),
                dir.display()
            )));
        }
        for m in held {
            let p = dir.join(m);
            let r = if p.is_dir() { std::fs::remove_dir_all(&p) } else { std::fs::remove_file(&p) };
            r.map_err(|e| io_error(exp, &p, e))?;
        }
    }
    std::fs::create_dir_all(&dir).map_err(|e| io_error(exp, &dir, e))?;
    crate::output::log::open(&dir, false).map_err(|e| run_error(exp, None, e))?;
    std::fs::write(dir.join("experiment.toml"), &exp.source.text)
        .map_err(|e| io_error(exp, &dir.join("experiment.toml"), e))?;
    let engine = exp.file.engine.unwrap_or(crate::engine::EngineKind::DEFAULT);
    let provenance = crate::output::Provenance::now(engine.name());
    let info = json!({
        "version": provenance.version,
        "commit": provenance.commit,
        "started_utc": provenance.started_utc,
        "command": provenance.command,
        "engine": provenance.engine,
        "name": exp.name,
        "file": exp.source.file,
        "text_hash": crate::output::fingerprint(&exp.source.text),
        "test": exp.test().name(),
        "runs": exp.points.iter().map(|p| p.label.clone()).collect::<Vec<_>>(),
    });
    write_json(dir.join("run.json"), &info).map_err(|e| run_error(exp, None, e))?;
    execute(exp, &dir, opts, false)
}

/// Continues the run in `dir` from its checkpoints: runs that completed are kept, the
/// others go on from their last checkpoint (or start again if they have none).
pub fn resume(dir: &Path, opts: &RunOptions) -> Result<RunReport, ExperimentError> {
    let file = dir.join("experiment.toml");
    let text = std::fs::read_to_string(&file).map_err(|e| {
        ExperimentError::Refused(format!(
            "{}: nothing to resume: no experiment.toml ({e}); `soilbag run FILE --out {}` starts a run there",
            dir.display(),
            dir.display()
        ))
    })?;
    let info = std::fs::read_to_string(dir.join("run.json")).ok().and_then(|t| serde_json::from_str::<Value>(&t).ok());
    let name = info
        .as_ref()
        .and_then(|v| v.get("name").and_then(|n| n.as_str()).map(String::from))
        .unwrap_or_else(|| "experiment".into());
    // Checkpoints continue the run they came from: not one of an edited file.
    if let Some(hash) = info.as_ref().and_then(|v| v.get("text_hash")).and_then(|h| h.as_str()) {
        if hash != crate::output::fingerprint(&text) {
            return Err(ExperimentError::Refused(format!(
                "{}: changed since the run started, so its checkpoints belong to another experiment; \
                 run the changed file into a new folder (or with --force)",
                file.display()
            )));
        }
    }
    let exp = parse(&name, Source { file: file.display().to_string(), text })?;
    crate::output::log::open(dir, true).map_err(|e| run_error(&exp, None, e))?;
    execute(&exp, dir, opts, true)
}

/// The folder of one run of a sweep: `points/NN_key=value`, with a safe name.
pub fn point_dir(dir: &Path, exp: &Experiment, k: usize) -> PathBuf {
    if exp.sweep.is_empty() {
        return dir.to_path_buf();
    }
    dir.join("points").join(format!("{k:02}_{}", safe_name(&exp.points[k].label)))
}

/// A name safe in a path: letters, digits and `._=-+` kept, the rest `_`.
pub fn safe_name(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || "._=-+".contains(c) { c } else { '_' }).collect()
}

fn io_error(exp: &Experiment, path: &Path, e: impl std::fmt::Display) -> ExperimentError {
    run_error(exp, None, Error::io(path, e))
}

pub(super) fn run_error(exp: &Experiment, point: Option<&Point>, error: Error) -> ExperimentError {
    // A value the lab test rejects at run time (a porosity it cannot reach, say) is still
    // the file's mistake: locate it.
    if let Some(ie) = locate(&exp.source, exp.test(), &exp.sweep, &error) {
        if matches!(error, Error::InvalidInput { .. } | Error::NotReached { .. }) {
            let mut ie = ie;
            if let Some(p) = point.filter(|p| !p.label.is_empty()) {
                ie.message = format!("{} (sweep point {})", ie.message, p.label);
            }
            return ExperimentError::Input(ie);
        }
    }
    let advice = matches!(error, Error::Unstable { .. }).then(|| super::stability_advice(exp.test()));
    ExperimentError::Run(Box::new(RunFailure {
        file: exp.source.file.clone(),
        point: point.map(|p| p.label.clone()).filter(|l| !l.is_empty()),
        error,
        advice,
    }))
}

fn execute(exp: &Experiment, dir: &Path, opts: &RunOptions, resuming: bool) -> Result<RunReport, ExperimentError> {
    let every = opts.checkpoint_seconds.unwrap_or_else(|| exp.checkpoint_seconds());
    let indices: Vec<usize> = (0..exp.points.len()).collect();
    let n = exp.points.len();
    let outcomes = crate::lab::jobs::map(if exp.parallel() { 0 } else { 1 }, &indices, |&k| {
        let pdir = point_dir(dir, exp, k);
        let p = &exp.points[k];
        if resuming && pdir.join(".complete").exists() {
            return read_summary(exp, &pdir).map(|s| (s, true));
        }
        if !opts.quiet && n > 1 {
            crate::errln!("[run {}/{n}] {}: started, outputs in {}", k + 1, p.label, pdir.display());
        }
        if !opts.quiet && resuming {
            let cps: Vec<String> = std::fs::read_dir(pdir.join("checkpoints"))
                .map(|rd| {
                    rd.flatten()
                        .map(|e| e.path())
                        .filter(|p| p.extension().is_some_and(|x| x == "json"))
                        .map(|p| p.display().to_string())
                        .collect()
                })
                .unwrap_or_default();
            if cps.is_empty() {
                crate::errln!("{}: no checkpoint, starting again", pdir.display());
            } else {
                crate::errln!("resuming from {}", cps.join(", "));
            }
        }
        let s = run_point(exp, p, &pdir, every, opts.quiet)?;
        if !opts.quiet && n > 1 {
            crate::errln!("[run {}/{n}] {}: done", k + 1, p.label);
        }
        Ok((s, false))
    });
    let mut summaries = Vec::with_capacity(n);
    let mut skipped = 0;
    for o in outcomes {
        let (s, was_done) = o?;
        skipped += was_done as usize;
        summaries.push(s);
    }
    let headline = dispatch(exp.test(), Headline);
    let mut rows: Vec<Vec<String>> = Vec::new();
    let mut header: Vec<String> = Vec::new();
    if !exp.sweep.is_empty() {
        header.push("run".into());
    }
    header.extend(headline.iter().map(|h| h.to_string()));
    rows.push(header);
    let mut csv_rows: Vec<Vec<(String, String)>> = Vec::new();
    let mut points_json = Vec::new();
    for (k, s) in summaries.iter().enumerate() {
        let p = &exp.points[k];
        let cells: Vec<String> = headline.iter().map(|h| render(s.get(*h))).collect();
        let mut row: Vec<String> = Vec::new();
        if !exp.sweep.is_empty() {
            row.push(p.label.clone());
        }
        row.extend(cells.iter().cloned());
        rows.push(row);
        let swept: Vec<(String, Value)> =
            p.values.iter().map(|(key, v)| (key.clone(), serde_json::to_value(v).unwrap_or(Value::Null))).collect();
        csv_rows.extend(super::summary_csv::run_rows(&swept, headline, s));
        let values: serde_json::Map<String, Value> =
            p.values.iter().map(|(key, v)| (key.clone(), serde_json::to_value(v).unwrap_or(Value::Null))).collect();
        let rel = point_dir(dir, exp, k).strip_prefix(dir).map(|r| r.display().to_string()).unwrap_or_default();
        points_json.push(json!({ "label": p.label, "values": values, "dir": rel, "summary": s }));
    }
    let columns = rows.iter().map(|r| r.len()).max().unwrap_or(0);
    let widths: Vec<usize> =
        (0..columns).map(|c| rows.iter().filter_map(|r| r.get(c)).map(|x| x.len()).max().unwrap_or(0)).collect();
    let mut table = String::new();
    for r in &rows {
        let line: Vec<String> = r.iter().zip(&widths).map(|(x, w)| format!("{x:<w$}")).collect();
        table.push_str(line.join("  ").trim_end());
        table.push('\n');
    }
    let summary = if exp.sweep.is_empty() {
        summaries.into_iter().next().unwrap_or(Value::Null)
    } else {
        let engine = exp.file.engine.unwrap_or(crate::engine::EngineKind::DEFAULT);
        let combined = json!({
            "experiment": exp.name,
            "test": exp.test().name(),
            "sweep": exp.sweep.iter().map(|s| s.key.clone()).collect::<Vec<_>>(),
            "runs": points_json,
            "provenance": crate::output::Provenance::now(engine.name()),
        });
        write_json(dir.join("summary.json"), &combined).map_err(|e| run_error(exp, None, e))?;
        let path = dir.join("summary.csv");
        super::summary_csv::write_sweep_csv(&path, &csv_rows).map_err(|e| io_error(exp, &path, e))?;
        let points: Vec<SweepPoint> = (0..exp.points.len())
            .map(|k| SweepPoint {
                label: exp.points[k].label.clone(),
                values: exp.points[k]
                    .values
                    .iter()
                    .map(|(key, v)| (key.clone(), serde_json::to_value(v).unwrap_or(Value::Null)))
                    .collect(),
                dir: point_dir(dir, exp, k),
            })
            .collect();
        dispatch(exp.test(), SweepFigures(&points, dir)).map_err(|e| run_error(exp, None, e))?;
        combined
    };
    Ok(RunReport { dir: dir.to_path_buf(), summary, table, skipped })
}

/// A summary value, short: numbers to 4 significant digits, lists joined with `;`.
fn render(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => "-".into(),
        Some(Value::Number(n)) => match n.as_f64() {
            Some(x) if n.is_f64() => format!("{x:.4}"),
            _ => n.to_string(),
        },
        Some(Value::Array(a)) => a.iter().map(|x| render(Some(x))).collect::<Vec<_>>().join(";"),
        Some(Value::String(s)) => s.clone(),
        Some(other) => other.to_string(),
    }
}

/// The summary keys the table shows: the test's [`LabTest::HEADLINE`].
struct Headline;

impl TestVisitor for Headline {
    type Output = &'static [&'static str];
    fn visit<T: LabTest>(self) -> Self::Output {
        T::HEADLINE
    }
}

/// Draws the figures of a sweep.
struct SweepFigures<'a>(&'a [SweepPoint], &'a Path);

impl TestVisitor for SweepFigures<'_> {
    type Output = crate::error::Result<()>;
    fn visit<T: LabTest>(self) -> Self::Output {
        T::sweep_figures(self.0, self.1)?;
        if let Some((field, label)) = T::SWEEP_STRENGTH {
            crate::lab::sweep::save_strength_figure(
                self.0,
                field,
                label,
                self.1,
                &format!("sweep_{}_strength.png", T::NAME),
            )?;
        }
        Ok(())
    }
}

/// Reads the summary of a completed run in a folder, as the table shows it.
struct ReadSummary<'a>(&'a Path);

impl TestVisitor for ReadSummary<'_> {
    type Output = crate::Result<Value>;
    fn visit<T: LabTest>(self) -> Self::Output {
        Ok(T::table_summary(&T::read_summary(self.0)?))
    }
}

fn read_summary(exp: &Experiment, pdir: &Path) -> Result<Value, ExperimentError> {
    dispatch(exp.test(), ReadSummary(pdir)).map_err(|e| run_error(exp, None, e))
}

/// Runs one point of an experiment into a folder and gives its summary as the table shows
/// it: the long tests with checkpoints and the wall-speed guard.
struct RunPoint<'a> {
    point: &'a Point,
    ctx: RunContext,
    checkpoints: &'a Path,
    every: f64,
    dir: &'a Path,
}

impl TestVisitor for RunPoint<'_> {
    type Output = crate::Result<Value>;
    fn visit<T: LabTest>(self) -> Self::Output {
        let cfg = self.point.config::<T>()?;
        let mut ctx = self.ctx;
        if T::threads(&cfg) > 0 {
            ctx.threads = T::threads(&cfg);
        }
        if T::CHECKPOINTED {
            ctx = ctx.checkpointed(self.checkpoints, self.every);
        }
        Ok(T::table_summary(&T::run(&cfg, &ctx, self.dir)?))
    }
}

/// Runs one point into `pdir` and returns its summary.
fn run_point(exp: &Experiment, p: &Point, pdir: &Path, every: f64, quiet: bool) -> Result<Value, ExperimentError> {
    let fail = |e: Error| run_error(exp, Some(p), e);
    std::fs::create_dir_all(pdir).map_err(|e| io_error(exp, pdir, e))?;
    let ctx = RunContext { quiet, parallel: exp.parallel(), ..RunContext::default() };
    let cp = pdir.join("checkpoints");
    let summary = dispatch(exp.test(), RunPoint { point: p, ctx, checkpoints: &cp, every, dir: pdir }).map_err(fail)?;
    if cp.exists() {
        std::fs::remove_dir_all(&cp).map_err(|e| io_error(exp, &cp, e))?;
    }
    let done = pdir.join(".complete");
    std::fs::write(&done, b"").map_err(|e| io_error(exp, &done, e))?;
    Ok(summary)
}
