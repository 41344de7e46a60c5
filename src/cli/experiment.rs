//! Experiment files from the command line: `list`, `check`, `run`.

use std::path::PathBuf;

use clap::Parser;

use super::options::parse_seconds;
use super::{CliError, CliResult, Runnable};
use crate::experiment::bundled::{description, BUNDLED};
use crate::experiment::load;
use crate::experiment::run::{resume, run, RunOptions};

/// List the bundled experiments (`soilbag run NAME` runs one; their files are in
/// experiments/).
#[derive(Debug, Parser)]
pub struct ListArgs {}

impl Runnable for ListArgs {
    fn run(self) -> CliResult {
        crate::outln!("bundled experiments (soilbag run NAME; their files are in experiments/):");
        for (name, text) in BUNDLED {
            crate::outln!("  {name:<24} {}", description(text));
        }
        Ok(())
    }
}

/// Check experiment files without running them: every key, value and sweep; then, for
/// every run, the configuration it resolves to and, per case, the scene built as the run
/// would build it (disks, bonds, time step), the steps it is expected to take and the time
/// that takes here (from a short timed run of that scene), refusing loadings the time step
/// cannot follow.
#[derive(Debug, Parser)]
pub struct CheckArgs {
    /// TOML files or names of bundled experiments.
    #[arg(required = true, value_name = "EXPERIMENT")]
    pub experiments: Vec<String>,
    /// Only read and check the files: build nothing, estimate nothing.
    #[arg(long)]
    pub no_estimate: bool,
    /// Do not print the resolved configurations.
    #[arg(long)]
    pub brief: bool,
}

impl Runnable for CheckArgs {
    fn run(self) -> CliResult {
        let mut failed: Option<CliError> = None;
        for arg in &self.experiments {
            match load(arg) {
                Ok(exp) => {
                    let runs = exp.points.len();
                    crate::outln!(
                        "{}: ok: {} test, {} run{}, outputs in {}",
                        exp.source.file,
                        exp.test().name(),
                        runs,
                        if runs == 1 { "" } else { "s" },
                        exp.default_dir().display()
                    );
                    if !self.brief {
                        for p in &exp.points {
                            print_config(exp.test(), p);
                        }
                    }
                    if self.no_estimate {
                        continue;
                    }
                    if let Err(e) = print_estimates(&exp) {
                        crate::errln!("error: {e}");
                        failed = Some(CliError { code: e.exit_code() as u8, message: String::new() });
                    }
                }
                Err(e) => {
                    // Every file is checked; the messages come as they are found.
                    crate::errln!("error: {e}");
                    failed = Some(CliError { code: e.exit_code() as u8, message: String::new() });
                }
            }
        }
        match failed {
            None => Ok(()),
            Some(e) => Err(e),
        }
    }
}

/// Prints the configuration `p` resolves to (the preset with the file's keys and the sweep
/// point's values), as TOML under the test's section: the file's keys, and those it may
/// leave to the preset.
fn print_config(test: crate::lab::TestKind, p: &crate::experiment::Point) {
    let head = if p.label.is_empty() { "resolved configuration".to_string() } else { format!("run {}", p.label) };
    let mut t = toml::Table::new();
    t.insert(test.name().to_string(), p.config.clone());
    match toml::to_string(&t) {
        Ok(t) => crate::outln!("# {head}\n{}", t.trim_end()),
        Err(e) => crate::outln!("# {head}: cannot be shown as TOML ({e})"),
    }
}

/// Builds and times every case of `exp`, printing each run's estimate as it comes, and on
/// stderr what it is doing meanwhile (building a scene, timing it: minutes on a paper
/// preset).
fn print_estimates(exp: &crate::experiment::Experiment) -> Result<(), crate::experiment::ExperimentError> {
    use crate::experiment::estimate::EstimateStep;
    use crate::lab::plan::human_duration;
    crate::outln!("estimates (each case built as the run builds it and timed for a few hundred steps here):");
    let clock = std::time::Instant::now();
    let at = |label: &str| if label.is_empty() { String::new() } else { format!(" [{label}]") };
    let runs = crate::experiment::estimate::estimate_experiment(exp, |step| match step {
        EstimateStep::Building(p) => {
            crate::errln!("  building the scenes of {}{} ...", exp.source.file, at(&p.label))
        }
        EstimateStep::Timing(p, c) => crate::errln!(
            "  timing {}{} ({} disks; {} s so far) ...",
            c.label,
            at(&p.label),
            c.model.particles.len(),
            clock.elapsed().as_secs()
        ),
        EstimateStep::Done(r) => {
            for c in &r.cases {
                crate::outln!("  {}{}, {} engine: {}", c.label, at(&r.label), r.engine.name(), c.details());
            }
        }
    })?;
    let total: f64 = runs.iter().flat_map(|r| &r.cases).map(|c| c.seconds).sum();
    crate::outln!(
        "  in all about {} of one core (cases run side by side where the file allows); estimated in {:.0} s",
        human_duration(total),
        clock.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Run an experiment (a TOML file or a bundled name), or continue an interrupted run from
/// its checkpoints.
#[derive(Debug, Parser)]
pub struct RunArgs {
    /// A TOML file or the name of a bundled experiment (see `soilbag list`).
    #[arg(value_name = "EXPERIMENT", required_unless_present = "resume", conflicts_with = "resume")]
    pub experiment: Option<String>,
    /// Continue the interrupted run in DIR from its checkpoints.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "force"])]
    pub resume: Option<PathBuf>,
    /// Output folder [default: the file's [output] dir, or out/NAME].
    #[arg(long, value_name = "DIR", value_parser = super::options::parse_out_dir)]
    pub out: Option<PathBuf>,
    /// Overwrite the results of an earlier run in the output folder.
    #[arg(long)]
    pub force: bool,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// Wall time between checkpoints (s) [default: the file's, or 300]; 0 checkpoints at every
    /// record.
    #[arg(long, value_name = "S", value_parser = parse_seconds, allow_negative_numbers = true)]
    pub checkpoint_seconds: Option<f64>,
}

impl Runnable for RunArgs {
    fn run(self) -> CliResult {
        let opts = RunOptions {
            out: self.out,
            force: self.force,
            quiet: self.quiet,
            checkpoint_seconds: self.checkpoint_seconds,
        };
        let report = match (self.resume, self.experiment) {
            (Some(dir), _) => resume(&dir, &opts)?,
            (None, Some(arg)) => {
                let exp = load(&arg)?;
                if !opts.quiet {
                    crate::errln!(
                        "{}: {} test, {} run{}",
                        exp.source.file,
                        exp.test().name(),
                        exp.points.len(),
                        if exp.points.len() == 1 { "" } else { "s" }
                    );
                }
                run(&exp, &opts)?
            }
            (None, None) => return Err(CliError::input("run needs an experiment (a TOML file or a bundled name)")),
        };
        if report.skipped > 0 {
            crate::outln!("{} run(s) were already complete", report.skipped);
        }
        if !report.table.is_empty() {
            crate::outln!("{}", report.table.trim_end());
        }
        crate::outln!("results in {}", report.dir.display());
        Ok(())
    }
}
