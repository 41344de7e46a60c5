//! The validation campaign: every test of the paper on both engines, each run's outputs kept
//! with a record of the code it came from, and a report that sets them side by side
//! ([`report`]).
//!
//! Layout under the campaign folder: `<preset>/<test>/<engine>/` holds one run (the test's
//! own `summary.json`, CSVs and PNGs, plus `run.json`: commit, date, wall time, command);
//! `REPORT.md` and `figures/` are built from whatever runs are there.

pub mod convergence;
pub mod quasi_static;
pub mod report;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::engine::EngineKind;
use crate::error::{Error, Result};
use crate::lab::context::RunContext;
use crate::lab::soil_biaxial::BiaxialSummary;
use crate::lab::soilbag::{draw_fig9, merge_soilbag_outputs, read_soilbag_summary, SoilPhi, Soilbag};
use crate::lab::test::read_json;
use crate::lab::{dispatch, LabTest, Preset, TestKind, TestVisitor};
use crate::output::{ensure_dir, write_json};

/// Rough wall time of one run of `test` on `engine` (s), measured on the project's 2-core
/// machine ([`LabTest::EXPECTED_SECONDS`]); only used to estimate the time left.
fn expected_seconds(test: TestKind, preset: Preset, engine: EngineKind) -> f64 {
    struct Expected(Preset, EngineKind);
    impl TestVisitor for Expected {
        type Output = f64;
        fn visit<T: LabTest>(self) -> f64 {
            crate::lab::test::expected_seconds::<T>(self.0, self.1)
        }
    }
    dispatch(test, Expected(preset, engine))
}

/// Where and how one run was made: `run.json` beside its outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// Test name.
    pub test: String,
    /// Engine name.
    pub engine: String,
    /// Preset name.
    pub preset: String,
    /// Git commit of the code (`unknown` outside a git checkout).
    pub commit: String,
    /// True if the working tree had uncommitted changes to tracked files.
    pub dirty: bool,
    /// Date and time the run finished (UTC, ISO 8601).
    pub finished_utc: String,
    /// Wall time of the run (s).
    pub wall_seconds: f64,
    /// How it was made.
    pub command: String,
}

impl RunInfo {
    /// Reads `dir/run.json`, if there.
    pub fn read(dir: &Path) -> Option<RunInfo> {
        let text = std::fs::read_to_string(dir.join("run.json")).ok()?;
        serde_json::from_str(&text).ok()
    }
}

/// What the campaign runs.
#[derive(Clone, Debug)]
pub struct Campaign {
    /// Paper or quick.
    pub preset: Preset,
    /// Engines, each runs every test.
    pub engines: Vec<EngineKind>,
    /// Tests to run.
    pub tests: Vec<TestKind>,
    /// Campaign folder (`validation/` for the committed report).
    pub root: PathBuf,
    /// Keep runs that already have a `run.json` instead of running them again.
    pub reuse: bool,
    /// No progress lines.
    pub quiet: bool,
}

impl Campaign {
    /// Every test on both engines.
    pub fn full(preset: Preset, root: impl Into<PathBuf>) -> Campaign {
        Campaign {
            preset,
            engines: vec![EngineKind::Reference, EngineKind::Rapier],
            tests: TestKind::campaign(),
            root: root.into(),
            reuse: false,
            quiet: false,
        }
    }
}

/// The folder of one run.
pub fn run_dir(root: &Path, preset: Preset, test: TestKind, engine: EngineKind) -> PathBuf {
    root.join(preset.name()).join(test.name()).join(engine.name())
}

/// One test of the campaign: its campaign preset on one engine, into one folder.
struct CampaignRun<'a> {
    preset: Preset,
    engine: EngineKind,
    ctx: &'a RunContext,
    dir: &'a Path,
}

impl TestVisitor for CampaignRun<'_> {
    type Output = Result<()>;
    /// A long test checkpoints into the run's folder (a campaign run again resumes it) and
    /// is watched by the wall-speed guard, as every command runs it.
    fn visit<T: LabTest>(self) -> Result<()> {
        let checkpoints = self.dir.join("checkpoints");
        let ctx = match T::CHECKPOINTED {
            true => self.ctx.clone().checkpointed(&checkpoints, crate::lab::checkpoint::DEFAULT_SECONDS),
            false => self.ctx.clone(),
        };
        let cfg = T::campaign(self.preset, self.engine);
        // What `check` refuses before building, refused before the run builds.
        T::check(&cfg)?;
        T::run(&cfg, &ctx, self.dir)?;
        if checkpoints.exists() {
            std::fs::remove_dir_all(&checkpoints).map_err(|e| Error::io(&checkpoints, e))?;
        }
        Ok(())
    }
}

/// Runs one test on one engine into `dir` and records `run.json` there.
pub fn run_one(preset: Preset, test: TestKind, engine: EngineKind, dir: &Path, quiet: bool) -> Result<RunInfo> {
    let clock = Instant::now();
    // Before the run writes anything: its outputs may be tracked files themselves.
    let (commit, dirty) = git_state();
    crate::output::provenance::mark_start();
    ensure_dir(dir)?;
    let paper = preset == Preset::Paper;
    let ctx = RunContext { quiet, ..RunContext::default() };
    dispatch(test, CampaignRun { preset, engine, ctx: &ctx, dir })?;
    let info = RunInfo {
        test: test.name().into(),
        engine: engine.name().into(),
        preset: preset.name().into(),
        commit,
        dirty,
        finished_utc: utc_now(),
        wall_seconds: clock.elapsed().as_secs_f64(),
        command: format!("cargo run --release --example validate -- {}", if paper { "--yes" } else { "--quick" }),
    };
    write_json(dir.join("run.json"), &info)?;
    Ok(info)
}

impl Campaign {
    /// What the campaign will run: each test with the engines it runs on (none where
    /// `reuse` keeps the runs there).
    pub fn todo(&self) -> Vec<(TestKind, Vec<EngineKind>)> {
        self.tests
            .iter()
            .map(|&t| {
                let engines = self
                    .engines
                    .iter()
                    .copied()
                    .filter(|&e| !(self.reuse && RunInfo::read(&run_dir(&self.root, self.preset, t, e)).is_some()))
                    .collect();
                (t, engines)
            })
            .collect()
    }

    /// The rough wall time of test `t` on `engines` (s): they run side by side, so a test
    /// costs its slower engine.
    pub fn expected_seconds(&self, t: TestKind, engines: &[EngineKind]) -> f64 {
        engines.iter().map(|&e| expected_seconds(t, self.preset, e)).fold(0.0, f64::max)
    }
}

/// Runs the campaign (each test on all its engines at once, in parallel threads; the tests
/// parallelise their own cases too), then writes the report.
pub fn run_campaign(c: &Campaign) -> Result<report::Report> {
    let todo = c.todo();
    let cost = |t: TestKind, es: &[EngineKind]| c.expected_seconds(t, es);
    let total: f64 = todo.iter().map(|(t, es)| cost(*t, es)).sum();
    let clock = Instant::now();
    let mut done_cost = 0.0;
    let mut made = Vec::new();
    for (t, engines) in &todo {
        if engines.is_empty() {
            if !c.quiet {
                crate::errln!("[validate] {}: kept the runs already in {}", t.name(), c.root.display());
            }
            continue;
        }
        if !c.quiet {
            let names: Vec<&str> = engines.iter().map(|e| e.name()).collect();
            crate::errln!("[validate] {} ({}) on {} ...", t.name(), c.preset.name(), names.join(" and "));
        }
        let results = crate::lab::jobs::map(0, engines, |&e| {
            run_one(c.preset, *t, e, &run_dir(&c.root, c.preset, *t, e), c.quiet)
        });
        for r in results {
            made.push(r?);
        }
        done_cost += cost(*t, engines);
        if !c.quiet {
            let elapsed = clock.elapsed().as_secs_f64();
            let left = elapsed * (total - done_cost) / done_cost.max(1e-9);
            crate::errln!("[validate] {} done; campaign elapsed {elapsed:.0} s, about {left:.0} s left", t.name());
        }
    }
    if !c.quiet {
        crate::errln!("[validate] {} runs made in {:.0} s", made.len(), clock.elapsed().as_secs_f64());
    }
    report::write_report(&c.root, c.preset)
}

/// Adds soilbag runs made elsewhere, one or a few pressures each (so a long campaign can be
/// split over machines or sessions), to the soilbag run folder of `root` for their engine and
/// preset, keeping the pressures already there. Each part needs its own `run.json`; the
/// merged `run.json` names every part's commit and command and sums their wall times.
/// Fig. 9 gets the theory line with the friction angle that engine's soil biaxial run in
/// `root` measured, if there is one.
pub fn merge_soilbag_runs(root: &Path, parts: &[PathBuf]) -> Result<RunInfo> {
    let Some(first) = parts.first() else {
        return Err(Error::invalid("soilbag runs to merge", "none", "at least one output folder"));
    };
    let s = read_soilbag_summary(first)?;
    let engine = EngineKind::parse(&s.engine)?;
    let preset = Preset::parse(&s.preset)?;
    let dest = run_dir(root, preset, TestKind::Soilbag, engine);
    let mut dirs: Vec<PathBuf> = Vec::new();
    if RunInfo::read(&dest).is_some() && dest.join("summary.json").exists() {
        dirs.push(dest.clone());
    }
    for d in parts {
        let same = |a: &Path| a.canonicalize().ok() == d.canonicalize().ok();
        if !dirs.iter().any(|x| same(x)) {
            dirs.push(d.clone());
        }
    }
    let infos = dirs
        .iter()
        .map(|d| {
            RunInfo::read(d).ok_or_else(|| {
                Error::invalid(
                    format!("{}/run.json", d.display()),
                    "missing or unreadable",
                    "a record of the commit, date, wall time and command of that run",
                )
            })
        })
        .collect::<Result<Vec<_>>>()?;
    // The theory lines (b)-(d) take the campaign's own soil test's angles, per pressure,
    // whatever the runs were given.
    let soil =
        read_json::<BiaxialSummary>(&run_dir(root, preset, TestKind::SoilBiaxial, engine).join("summary.json")).ok();
    let soil_phi = soil.as_ref().map(SoilPhi::from_biaxial).unwrap_or_default();
    let refs: Vec<&Path> = dirs.iter().map(|d| d.as_path()).collect();
    let merged = merge_soilbag_outputs(&refs, &dest, soil.map(|s| (s.phi_deg, "measured")), &soil_phi)?;
    let info = RunInfo {
        test: TestKind::Soilbag.name().into(),
        engine: engine.name().into(),
        preset: preset.name().into(),
        commit: merged_commits(infos.iter().map(|i| i.commit.as_str())),
        dirty: infos.iter().any(|i| i.dirty),
        finished_utc: infos.iter().map(|i| i.finished_utc.clone()).max().unwrap_or_default(),
        wall_seconds: infos.iter().map(|i| i.wall_seconds).sum(),
        command: {
            let mut pieces = Vec::new();
            for i in &infos {
                merged_parts(&i.commit, &i.command, &mut pieces);
            }
            format!("{} parts merged (pressures {:?} kPa): {}", pieces.len(), merged.confining_kpa, pieces.join(" ; "))
        },
    };
    write_json(dest.join("run.json"), &info)?;
    Ok(info)
}

/// The most seeds [`add_soilbag_seeds`] looks through to tell a run's seed.
const MOST_SEEDS: u64 = 1000;

/// Adds soilbag runs of the campaign's configuration with other soil seeds (output folders
/// with a `summary.json`, e.g. the quasi-static study's runs of the preset) to the
/// campaign's soilbag run of their engine: each pressure's `sigma1_at_break_kpa` becomes the
/// seeds' mean, with `seeds` and `sigma1_at_break_std_kpa` beside it, and Fig. 9 draws the
/// bars. A run whose configuration is not the campaign's with another seed (fingerprints
/// compared seed by seed up to [`MOST_SEEDS`]) is refused; a study's run is judged by the
/// configuration its `study_run.json` names, built by this code (its summary's fingerprint
/// is of the configuration's form when it ran).
pub fn add_soilbag_seeds(root: &Path, parts: &[PathBuf]) -> Result<()> {
    let Some(first) = parts.first() else {
        return Err(Error::invalid("soilbag runs of other seeds", "none", "at least one output folder"));
    };
    let first = read_soilbag_summary(first)?;
    let engine = EngineKind::parse(&first.engine)?;
    let preset = Preset::parse(&first.preset)?;
    let dest = run_dir(root, preset, TestKind::Soilbag, engine);
    let mut s = read_soilbag_summary(&dest)?;
    let campaign_with = |seed: u64| {
        let mut c = Soilbag::campaign(preset, engine);
        c.soil.seed = seed;
        c.fingerprint()
    };
    let by_fingerprint = |fingerprint: &str| (1..=MOST_SEEDS).find(|&seed| campaign_with(seed) == fingerprint);
    let seed_of = |dir: &str, summary: &crate::lab::soilbag::SoilbagSummary| {
        by_fingerprint(&summary.config_fingerprint).or_else(|| {
            let run = read_json::<convergence::StudyRun>(&Path::new(dir).join("study_run.json")).ok()?;
            let seed = run.case.seed;
            (run.case.config(engine).fingerprint() == campaign_with(seed)).then_some(seed)
        })
    };
    let Some(own_seed) = by_fingerprint(&s.config_fingerprint) else {
        return Err(Error::invalid(
            format!("{}/summary.json: config_fingerprint", dest.display()),
            &s.config_fingerprint,
            format!(
                "the {} preset's on {} (run the campaign's soilbag test again first)",
                preset.name(),
                engine.name()
            ),
        ));
    };
    let others =
        parts.iter().map(|d| Ok((d.display().to_string(), read_soilbag_summary(d)?))).collect::<Result<Vec<_>>>()?;
    s.add_seeds(&others, seed_of, own_seed)?;
    // The theory lines take the campaign's own soil test's angles, as a merge gives them.
    let soil =
        read_json::<BiaxialSummary>(&run_dir(root, preset, TestKind::SoilBiaxial, engine).join("summary.json")).ok();
    if let Some(soil) = &soil {
        s.apply_soil_phi(&SoilPhi::from_biaxial(soil));
    }
    draw_fig9(&s, &dest, soil.map(|x| (x.phi_deg, "measured")))?;
    // Still the campaign's run, with more seeds: its provenance stays.
    crate::output::rewrite_summary(&dest, &s)
}

/// Appends the parts of one run record to `out`, each as `"[commit] command"`: a record that
/// is itself a merge (`"N parts merged (pressures [..] kPa): [c] cmd ; [c] cmd"`) gives its own
/// parts, so that merging into a merged folder lists every run once, not a merge inside a merge.
fn merged_parts(commit: &str, command: &str, out: &mut Vec<String>) {
    let body = command.split_once(" parts merged (pressures ").and_then(|(count, rest)| {
        count.parse::<usize>().ok()?;
        rest.split_once(" kPa): ").map(|(_, body)| body)
    });
    match body {
        Some(body) => {
            for piece in body.split(" ; ") {
                match piece.strip_prefix('[').and_then(|p| p.split_once("] ")) {
                    Some((c, cmd)) => merged_parts(c, cmd, out),
                    None => out.push(piece.to_string()),
                }
            }
        }
        None => out.push(format!("[{commit}] {command}")),
    }
}

/// The commits of merged parts, each once, in order of first appearance. A part that is
/// itself a merge records a `" + "` list, which is split so that a commit it shares with
/// another part is not repeated.
fn merged_commits<'a>(parts: impl Iterator<Item = &'a str>) -> String {
    let mut commits: Vec<&str> = Vec::new();
    for c in parts.flat_map(|c| c.split(" + ")) {
        if !commits.contains(&c) {
            commits.push(c);
        }
    }
    commits.join(" + ")
}

/// The commit (short hash) and whether tracked files outside `validation/` had uncommitted
/// changes (the campaign writes its outputs there, so those are not the code's), read once per
/// process: a run that goes on for hours runs the code it started with, whatever is committed
/// meanwhile.
pub(crate) fn git_state() -> (String, bool) {
    static STATE: std::sync::OnceLock<(String, bool)> = std::sync::OnceLock::new();
    STATE.get_or_init(read_git_state).clone()
}

fn read_git_state() -> (String, bool) {
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match run(&["rev-parse", "--short", "HEAD"]) {
        Some(commit) => {
            let dirty =
                run(&["status", "--porcelain", "--untracked-files=no", "--", ":(top)", ":(top,exclude)validation"])
                    .is_some_and(|s| !s.is_empty());
            (commit, dirty)
        }
        None => ("unknown".into(), false),
    }
}

/// Now, as `YYYY-MM-DDTHH:MM:SSZ`.
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_campaign_run_passes_the_checks_it_makes_before_building() {
        struct Check(Preset, EngineKind);
        impl TestVisitor for Check {
            type Output = Result<()>;
            fn visit<T: LabTest>(self) -> Result<()> {
                T::check(&T::campaign(self.0, self.1))
            }
        }
        for &t in TestKind::ALL {
            for p in Preset::ALL {
                for e in [EngineKind::Reference, EngineKind::Rapier] {
                    dispatch(t, Check(p, e)).unwrap_or_else(|err| panic!("{} {p:?} {e:?}: {err}", t.name()));
                }
            }
        }
    }

    #[test]
    fn merged_commits_are_listed_once_each() {
        let parts = ["6fee27a + b91f4db", "b91f4db", "b91f4db + 104ae16"];
        assert_eq!(merged_commits(parts.into_iter()), "6fee27a + b91f4db + 104ae16");
        assert_eq!(merged_commits(["e78588a"].into_iter()), "e78588a");
    }

    #[test]
    fn a_merge_into_a_merge_lists_each_run_once() {
        let mut pieces = Vec::new();
        let nested = "2 parts merged (pressures [25.0, 50.0] kPa): [a1] 1 parts merged (pressures [25.0] kPa): \
                      [a1] run 25 ; [b2] run 50";
        merged_parts("a1 + b2", nested, &mut pieces);
        merged_parts("c3", "run 75 (resumed at d4)", &mut pieces);
        assert_eq!(pieces, ["[a1] run 25", "[b2] run 50", "[c3] run 75 (resumed at d4)"]);
    }

    #[test]
    fn utc_date_has_the_iso_shape() {
        let s = utc_now();
        assert_eq!(s.len(), 20, "{s}");
        assert!(s.starts_with("20") && s.ends_with('Z'), "{s}");
    }
}
