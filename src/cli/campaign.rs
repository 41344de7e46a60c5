//! The validation campaign and the soilbag's convergence study from the command line.

use std::path::PathBuf;

use clap::Parser;

use super::options::{parse_count, parse_engine, parse_seconds, Engines};
use super::soilbag::{read_soil_summary, COMMITTED_SOIL_SUMMARY};
use super::{exit, CliError, CliResult, Runnable};
use crate::engine::EngineKind;
use crate::lab::plan::human_duration;
use crate::lab::soilbag::SoilPhi;
use crate::lab::{Preset, TestKind};
use crate::validation::convergence::{plan, run_case, write_study_summary};
use crate::validation::report::{write_report, Status};
use crate::validation::{add_soilbag_seeds, merge_soilbag_runs, run_campaign, Campaign};

/// The validation campaign: every test of the paper on both engines, and REPORT.md with the
/// engines side by side. The paper presets (into validation/) take hours on a 2-core
/// machine; `--quick` runs the reduced ones (into out/validation_quick/) in minutes.
#[derive(Debug, Parser)]
pub struct ValidateArgs {
    /// The reduced presets instead of the paper's.
    #[arg(long)]
    pub quick: bool,
    /// Campaign folder [default: validation, or out/validation_quick with --quick].
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
    /// The engines.
    #[arg(long, value_enum, default_value = "both")]
    pub engine: Engines,
    /// The tests, comma-separated [default: the paper's four].
    #[arg(long, value_delimiter = ',', value_parser = parse_test)]
    pub tests: Vec<TestKind>,
    /// Keep runs that already have a run.json instead of running them again.
    #[arg(long)]
    pub reuse: bool,
    /// Only rebuild REPORT.md from the runs in the folder.
    #[arg(long)]
    pub report_only: bool,
    /// Start the paper campaign (hours); without it, `validate` says what it would run and
    /// how long that should take, and stops.
    #[arg(long)]
    pub yes: bool,
    /// Soilbag runs made a few pressures at a time (folders with a run.json), comma-separated,
    /// to merge into the campaign's soilbag run of their engine; then rebuilds the report.
    #[arg(long, value_name = "DIR,...", value_delimiter = ',')]
    pub merge_soilbag: Vec<PathBuf>,
    /// Soilbag runs of the campaign's configuration with other soil seeds (folders with a
    /// summary.json, e.g. the quasi-static study's runs of the preset), comma-separated:
    /// each pressure's strength becomes the seeds' mean, with their standard deviation;
    /// then rebuilds the report.
    #[arg(long, value_name = "DIR,...", value_delimiter = ',')]
    pub add_seeds: Vec<PathBuf>,
}

fn parse_test(s: &str) -> Result<TestKind, String> {
    let campaign = TestKind::campaign();
    match TestKind::parse(s.trim()) {
        Ok(t) if campaign.contains(&t) => Ok(t),
        _ => Err(format!("allowed: {}", campaign.iter().map(|t| t.name()).collect::<Vec<_>>().join(", "))),
    }
}

impl Runnable for ValidateArgs {
    fn run(self) -> CliResult {
        let preset = if self.quick { Preset::Quick } else { Preset::Paper };
        let default_dir = if self.quick { "out/validation_quick" } else { "validation" };
        let mut c = Campaign::full(preset, self.dir.clone().unwrap_or_else(|| default_dir.into()));
        c.reuse = self.reuse;
        c.engines = self.engine.list();
        if !self.tests.is_empty() {
            c.tests = self.tests.clone();
        }
        if !self.merge_soilbag.is_empty() {
            let info = merge_soilbag_runs(&c.root, &self.merge_soilbag)?;
            crate::errln!("[validate] soilbag on {}: {}", info.engine, info.command);
        }
        if !self.add_seeds.is_empty() {
            add_soilbag_seeds(&c.root, &self.add_seeds)?;
            eprintln!("[validate] soilbag: {} runs of other seeds added", self.add_seeds.len());
        }
        let report = if self.report_only || !self.merge_soilbag.is_empty() || !self.add_seeds.is_empty() {
            write_report(&c.root, preset)?
        } else {
            if preset == Preset::Paper && !self.yes {
                return Err(ask_first(&c));
            }
            run_campaign(&c)?
        };
        let ran = report.checks.iter().filter(|c| c.status != Status::NotRun).count();
        if ran == 0 {
            return Err(CliError::input(format!(
                "{}: no runs of the {} preset there to report on (run `validate{}` without --report-only first)",
                c.root.display(),
                preset.name(),
                if self.quick { " --quick" } else { "" }
            )));
        }
        for c in report.checks.iter().filter(|c| c.status != Status::Pass) {
            crate::outln!("{:>6} {:<8} {}", c.id, format!("{:?}", c.status), c.what);
        }
        let pass = report.checks.iter().filter(|c| c.status == Status::Pass).count();
        let fail = report.checks.iter().filter(|c| c.status == Status::Fail).count();
        crate::outln!("{pass} of {} checks pass; report: {}", report.checks.len(), report.path.display());
        if fail > 0 {
            return Err(CliError {
                code: exit::CHECKS,
                message: format!("{fail} check(s) fail; see {}", report.path.display()),
            });
        }
        Ok(())
    }
}

/// What the paper campaign `c` would run and how long that should take, and the refusal to
/// start it without `--yes`: it takes hours and writes into its folder (the tracked
/// `validation/` by default).
fn ask_first(c: &Campaign) -> CliError {
    let mut total = 0.0;
    crate::errln!("the {} campaign would run, into {}:", c.preset.name(), c.root.display());
    for (t, engines) in c.todo() {
        let names: Vec<&str> = engines.iter().map(|e| e.name()).collect();
        if names.is_empty() {
            crate::errln!("  {}: kept (--reuse)", t.name());
            continue;
        }
        let s = c.expected_seconds(t, &engines);
        total += s;
        crate::errln!("  {} on {}: about {}", t.name(), names.join(" and "), human_duration(s));
    }
    crate::errln!("  in all about {} on this machine", human_duration(total));
    CliError::input(format!(
        "the paper campaign takes hours and writes into {}: pass --yes to start it (--quick runs the small \
         presets into out/validation_quick in minutes)",
        c.root.display()
    ))
}

/// The soilbag's studies of its loading: the convergence study (rate, damping, density
/// scaling, seeds, a stiff bag) or the quasi-static study (damping settings against the
/// rate, for the zero-rate strength). Their runs (or those named), each at one pressure,
/// `--jobs` at a time, checkpointing as they go so that an interrupted study resumes where it
/// stopped; then the study's summary.json and rate figure.
#[derive(Debug, Parser)]
pub struct ConvergenceArgs {
    /// The study: `convergence` or `quasi-static`.
    #[arg(long, default_value = "convergence", value_parser = ["convergence", "quasi-static"])]
    pub study: String,
    /// List the runs (of the chosen groups) and stop.
    #[arg(long)]
    pub list: bool,
    /// Only rewrite summary.json and the figure from the finished runs.
    #[arg(long)]
    pub summary: bool,
    /// Runs by name, comma-separated (see --list) [default: all of the chosen groups].
    #[arg(long, value_name = "NAME,...", value_delimiter = ',')]
    pub runs: Vec<String>,
    /// Groups of runs, comma-separated: rate, damping, scaling, seed, stiff_bag; the
    /// quasi-static study has one, quasi_static [default: all].
    #[arg(long, value_name = "GROUP,...", value_delimiter = ',')]
    pub groups: Vec<String>,
    /// Runs at a time (each on one core).
    #[arg(long, value_name = "N", default_value = "1", value_parser = parse_count, allow_negative_numbers = true)]
    pub jobs: usize,
    /// The engine: the study's runs in validation/studies are the reference engine's, so
    /// it is this command's default, unlike the others' (rapier); both give the same bits.
    #[arg(long, default_value = "reference", value_parser = parse_engine)]
    pub engine: EngineKind,
    /// The study's folder [default: validation/studies/soilbag_STUDY].
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
    /// Where the runs checkpoint [default: validation/in_progress/soilbag_STUDY].
    #[arg(long, value_name = "DIR")]
    pub checkpoints: Option<PathBuf>,
    /// Wall time between checkpoints (s).
    #[arg(long, value_name = "S", default_value_t = crate::lab::checkpoint::DEFAULT_SECONDS, value_parser = parse_seconds, allow_negative_numbers = true)]
    pub checkpoint_seconds: f64,
    /// The soil test's summary.json for the theory lines' friction angles.
    #[arg(long, value_name = "FILE", default_value = COMMITTED_SOIL_SUMMARY)]
    pub soil_summary: PathBuf,
}

impl Runnable for ConvergenceArgs {
    fn run(self) -> CliResult {
        let soil_phi = SoilPhi::from_biaxial(&read_soil_summary(&self.soil_summary)?);
        let quasi_static = self.study == "quasi-static";
        let folder = if quasi_static { "soilbag_quasi_static" } else { "soilbag_convergence" };
        let dir = self.dir.clone().unwrap_or_else(|| PathBuf::from("validation/studies").join(folder));
        let checkpoints =
            self.checkpoints.clone().unwrap_or_else(|| PathBuf::from("validation/in_progress").join(folder));
        let summarise = |dir: &std::path::Path| -> crate::Result<usize> {
            if quasi_static {
                Ok(crate::validation::quasi_static::write_summary(dir, &soil_phi)?.runs.len())
            } else {
                Ok(write_study_summary(dir, &soil_phi)?.runs.len())
            }
        };
        let all = if quasi_static { crate::validation::quasi_static::plan() } else { plan() };
        for n in &self.runs {
            if !all.iter().any(|c| &c.name == n) {
                return Err(CliError::input(format!("--runs: no run '{n}' in the study (see --list)")));
            }
        }
        for g in &self.groups {
            if !all.iter().any(|c| &c.group == g) {
                return Err(CliError::input(format!(
                    "--groups: no group '{g}'; allowed: rate, damping, scaling, seed, stiff_bag"
                )));
            }
        }
        let chosen: Vec<_> = all
            .iter()
            .filter(|c| self.runs.is_empty() || self.runs.contains(&c.name))
            .filter(|c| self.groups.is_empty() || self.groups.contains(&c.group))
            .cloned()
            .collect();
        if self.summary {
            let runs = summarise(&dir)?;
            crate::errln!("{}: {runs} finished runs", dir.join("summary.json").display());
            return Ok(());
        }
        if self.list {
            for c in &chosen {
                crate::outln!("{:10} {}", c.group, c.name);
            }
            return Ok(());
        }
        crate::errln!(
            "{} runs, {} at a time, on the {} engine, into {}",
            chosen.len(),
            self.jobs,
            self.engine.name(),
            dir.display()
        );
        let failures: Vec<String> = crate::lab::jobs::map(self.jobs, &chosen, |case| {
            let mut failed = Vec::new();
            match run_case(case, self.engine, &dir, &checkpoints, self.checkpoint_seconds, &soil_phi) {
                Ok(r) => crate::errln!(
                    "{}: sigma1 = {:.2} kPa at strain {:.4} ({:.0} s)",
                    case.name,
                    r.sigma1_at_first_break_kpa,
                    r.axial_strain_at_break,
                    r.wall_seconds
                ),
                Err(e) => failed.push(format!("{}: {e}", case.name)),
            }
            if let Err(e) = summarise(&dir) {
                failed.push(format!("summary: {e}"));
            }
            failed
        })
        .concat();
        if !failures.is_empty() {
            return Err(CliError { code: exit::RUN, message: failures.join("\n") });
        }
        Ok(())
    }
}
