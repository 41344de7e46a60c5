//! The command line of the `soilbag` binary and of the examples, on one parser (clap): every
//! command has `--help` with its defaults, accepts `--key=value`, and ends with one of the
//! exit codes of [`exit`]. An example runs the same code as its subcommand, with the same
//! options ([`example_main`]).
//!
//! Nothing here ends the process: the commands return a [`CliError`] and the caller's
//! `main` turns it into its exit code.

pub mod bench;
pub mod campaign;
pub mod compare;
pub mod experiment;
pub mod export;
pub mod lab;
pub mod options;
pub mod soilbag;

use std::ffi::OsString;
use std::fmt;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::experiment::ExperimentError;

/// The exit codes of every command.
pub mod exit {
    /// Done.
    pub const OK: u8 = 0;
    /// A file could not be read or written.
    pub const FILE: u8 = 1;
    /// Bad input: an unknown option, a value out of range, a refused command.
    pub const INPUT: u8 = 2;
    /// A run failed: it became unstable or could not reach what was asked.
    pub const RUN: u8 = 3;
    /// `validate`: the report has checks that do not pass.
    pub const CHECKS: u8 = 4;
    /// A long run stopped by SIGINT or SIGTERM after saving its checkpoints: `--resume`
    /// continues it.
    pub const STOPPED: u8 = 5;
}

const EXIT_CODES: &str = "Exit codes: 0 done, 1 a file could not be read or written, 2 bad input or a \
                          refused command, 3 a failed run (unstable, not reached), 4 validation checks \
                          that do not pass, 5 a long run stopped by SIGINT or SIGTERM after saving its \
                          checkpoints (--resume continues it).";

/// Why a command stopped: the message for the user and the exit code.
#[derive(Clone, Debug, PartialEq)]
pub struct CliError {
    /// One of [`exit`].
    pub code: u8,
    /// What went wrong, and what to do about it where that is known.
    pub message: String,
}

impl CliError {
    /// Bad input ([`exit::INPUT`]).
    pub fn input(message: impl Into<String>) -> Self {
        CliError { code: exit::INPUT, message: message.into() }
    }

    /// A file error ([`exit::FILE`]).
    pub fn file(message: impl Into<String>) -> Self {
        CliError { code: exit::FILE, message: message.into() }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<crate::Error> for CliError {
    fn from(e: crate::Error) -> Self {
        let code = match e {
            crate::Error::InvalidInput { .. } => exit::INPUT,
            crate::Error::Io { .. } => exit::FILE,
            crate::Error::Unstable { .. } | crate::Error::NotReached { .. } => exit::RUN,
        };
        CliError { code, message: e.to_string() }
    }
}

impl From<ExperimentError> for CliError {
    fn from(e: ExperimentError) -> Self {
        CliError { code: e.exit_code() as u8, message: e.to_string() }
    }
}

/// The result of a command.
pub type CliResult = Result<(), CliError>;

/// A command the binary and an example can both run.
pub trait Runnable {
    /// Runs it.
    fn run(self) -> CliResult;
}

/// `soilbag`: two-dimensional DEM of geotextile soilbags.
#[derive(Debug, Parser)]
#[command(name = "soilbag", version, about, long_about = None, after_help = EXIT_CODES, disable_help_subcommand = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Commands,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Commands {
    /// The soil biaxial test: friction angle from four confining pressures (Figs. 1-3).
    SoilBiaxial(lab::SoilBiaxialArgs),
    /// The bag tensile test: a strip pulled to failure (Fig. 4).
    BagTensile(lab::BagTensileArgs),
    /// The bag interface friction test, overlapping and non-overlapping disks (Figs. 5-6).
    BagFriction(lab::BagFrictionArgs),
    /// The soilbag biaxial test against the Matsuoka-Liu theory (Figs. 8-10): the main job.
    #[command(visible_alias = "soilbag")]
    SoilbagBiaxial(soilbag::SoilbagArgs),
    /// Beyond the paper: two stacked soilbags, the upper one pushed over the lower one.
    StackedShear(lab::StackedShearArgs),
    /// Beyond the paper: a wall of three courses of three soilbags under a top plate.
    SoilbagWall(lab::SoilbagWallArgs),
    /// List the bundled experiment files.
    List(experiment::ListArgs),
    /// Check experiment files without running them: every key and sweep, the resolved
    /// configuration, and per case the disks, time step, expected steps and run time here.
    Check(experiment::CheckArgs),
    /// Run an experiment file (or a bundled one), or resume one from its checkpoints.
    Run(experiment::RunArgs),
    /// The validation campaign: every test on both engines, and REPORT.md.
    Validate(campaign::ValidateArgs),
    /// The soilbag's convergence study (rate, damping, density scaling, seeds, a stiff bag).
    Convergence(campaign::ConvergenceArgs),
    /// Throughput and memory of the engines on standard scenes.
    Bench(bench::BenchArgs),
    /// One scene on both engines side by side: how far they drift apart.
    Compare(compare::CompareArgs),
    /// Export a scene to another code (LAMMPS), and check our engines against it.
    Export(export::ExportArgs),
    /// Print the help of the tool or of a command (`soilbag help run`, `soilbag help export
    /// lammps`).
    Help(HelpArgs),
}

/// `soilbag help [COMMAND]...`: what `--help` prints, as a command of its own (so that it has
/// a `--help` too).
#[derive(Debug, clap::Args)]
pub struct HelpArgs {
    /// The command (and subcommand) whose help to print [default: the tool's].
    #[arg(value_name = "COMMAND")]
    pub command: Vec<String>,
}

impl Runnable for HelpArgs {
    fn run(self) -> CliResult {
        use clap::CommandFactory;
        let mut cmd = Cli::command();
        cmd.build();
        let mut at = &mut cmd;
        for name in &self.command {
            let known: Vec<String> = at.get_subcommands().map(|c| c.get_name().to_string()).collect();
            at = at.find_subcommand_mut(name).ok_or_else(|| {
                CliError::input(format!("help {name}: no such command; allowed: {}", known.join(", ")))
            })?;
        }
        at.print_long_help().map_err(|e| CliError::file(e.to_string()))
    }
}

impl Runnable for Commands {
    fn run(self) -> CliResult {
        match self {
            Commands::SoilBiaxial(a) => a.run(),
            Commands::BagTensile(a) => a.run(),
            Commands::BagFriction(a) => a.run(),
            Commands::SoilbagBiaxial(a) => a.run(),
            Commands::StackedShear(a) => a.run(),
            Commands::SoilbagWall(a) => a.run(),
            Commands::List(a) => a.run(),
            Commands::Check(a) => a.run(),
            Commands::Run(a) => a.run(),
            Commands::Validate(a) => a.run(),
            Commands::Convergence(a) => a.run(),
            Commands::Bench(a) => a.run(),
            Commands::Compare(a) => a.run(),
            Commands::Export(a) => a.run(),
            Commands::Help(a) => a.run(),
        }
    }
}

/// The binary's `main`: parses `args` (with the program name first) and runs the command.
pub fn main<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    quiet_on_a_closed_pipe();
    match Cli::try_parse_from(args) {
        Ok(cli) => finish(cli.command.run()),
        Err(e) => clap_exit(e),
    }
}

/// An example's `main`: the command `A` under the example's `name`, on the process's
/// arguments.
pub fn example_main<A: Parser + Runnable>(name: &'static str) -> ExitCode {
    quiet_on_a_closed_pipe();
    let mut cmd = A::command().name(name).bin_name(name).version(env!("CARGO_PKG_VERSION")).after_help(EXIT_CODES);
    let parsed = cmd.try_get_matches_from_mut(std::env::args_os()).and_then(|m| A::from_arg_matches(&m));
    match parsed {
        Ok(a) => finish(a.run()),
        Err(e) => clap_exit(e.format(&mut cmd)),
    }
}

/// A closed pipe on the output (`soilbag check FILE | head -2`) ends the program quietly, as
/// it ends `ls`: SIGPIPE gets its default action back (Rust ignores it, and printing to the
/// closed pipe would panic).
fn quiet_on_a_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to its default, before any other thread runs.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn clap_exit(e: clap::Error) -> ExitCode {
    let _ = e.print();
    ExitCode::from(e.exit_code().clamp(0, 255) as u8)
}

fn finish(result: CliResult) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // Whatever a case reports, a signal stopped the run.
        Err(e) if crate::lab::checkpoint::stop_requested() => {
            crate::errln!("error: {}", e.message);
            ExitCode::from(exit::STOPPED)
        }
        Err(e) => {
            // An empty message: the command has already said what went wrong.
            if !e.message.is_empty() {
                crate::errln!("error: {}", e.message);
            }
            ExitCode::from(e.code)
        }
    }
}
