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
        println!("bundled experiments (soilbag run NAME; their files are in experiments/):");
        for (name, text) in BUNDLED {
            println!("  {name:<24} {}", description(text));
        }
        Ok(())
    }
}

/// Check experiment files without running them: every key, value and sweep.
#[derive(Debug, Parser)]
pub struct CheckArgs {
    /// TOML files or names of bundled experiments.
    #[arg(required = true, value_name = "EXPERIMENT")]
    pub experiments: Vec<String>,
}

impl Runnable for CheckArgs {
    fn run(self) -> CliResult {
        let mut failed: Option<CliError> = None;
        for arg in &self.experiments {
            match load(arg) {
                Ok(exp) => {
                    let runs = exp.points.len();
                    println!(
                        "{}: ok: {} test, {} run{}, outputs in {}",
                        exp.source.file,
                        exp.test().name(),
                        runs,
                        if runs == 1 { "" } else { "s" },
                        exp.default_dir().display()
                    );
                }
                Err(e) => {
                    // Every file is checked; the messages come as they are found.
                    eprintln!("error: {e}");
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
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Overwrite the results of an earlier run in the output folder.
    #[arg(long)]
    pub force: bool,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// Wall time between checkpoints (s) [default: the file's, or 60]; 0 checkpoints at every
    /// record.
    #[arg(long, value_name = "S", value_parser = parse_seconds)]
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
                    eprintln!(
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
            println!("{} run(s) were already complete", report.skipped);
        }
        print!("{}", report.table);
        println!("results in {}", report.dir.display());
        Ok(())
    }
}
