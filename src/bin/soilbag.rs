//! The soilbag command-line tool: run, check and list experiment files.
//!
//! ```text
//! soilbag list
//! soilbag check EXPERIMENT...
//! soilbag run EXPERIMENT [--out DIR] [--force] [--quiet] [--checkpoint-seconds S]
//! soilbag run --resume DIR [--quiet] [--checkpoint-seconds S]
//! soilbag export lammps SCENE [--out DIR]
//! ```
//!
//! EXPERIMENT is a TOML file or the name of a bundled experiment. Exit codes: 0 done, 2 bad
//! input or a refused command, 3 a failed run (unstable, not reached), 1 a file error.

use std::path::PathBuf;
use std::process::ExitCode;

use soilbag::experiment::bundled::{description, BUNDLED};
use soilbag::experiment::run::{resume, run, RunOptions};
use soilbag::experiment::{load, ExperimentError};

const USAGE: &str = "usage:
  soilbag list                              the bundled experiments
  soilbag check EXPERIMENT...               check experiment files without running them
  soilbag run EXPERIMENT [options]          run one (a TOML file or a bundled name)
  soilbag run --resume DIR [options]        continue an interrupted run from its checkpoints
  soilbag export lammps SCENE [--out DIR]   write a scene as a LAMMPS deck (docs/LAMMPS.md);
                                            SCENE: box, bag_tensile, bag_tensile_paper, soilbag_quick
options:
  --out DIR                 output folder (default: [output] dir of the file, or out/NAME)
  --force                   overwrite the results of an earlier run in the output folder
  --quiet                   no progress lines
  --checkpoint-seconds S    wall time between checkpoints (default: the file's, or 60; 0 = every record)";

fn usage_error(msg: &str) -> ExitCode {
    eprintln!("error: {msg}\n{USAGE}");
    ExitCode::from(2)
}

fn report(e: &ExperimentError) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(e.exit_code() as u8)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(command) = args.first() else { return usage_error("no command") };
    let rest = &args[1..];
    match command.as_str() {
        "help" | "--help" | "-h" => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        "list" => {
            if !rest.is_empty() {
                return usage_error("list takes no arguments");
            }
            println!("bundled experiments (soilbag run NAME; their files are in experiments/):");
            for (name, text) in BUNDLED {
                println!("  {name:<24} {}", description(text));
            }
            ExitCode::SUCCESS
        }
        "check" => {
            if rest.is_empty() {
                return usage_error("check needs at least one experiment");
            }
            let mut code = ExitCode::SUCCESS;
            for arg in rest {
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
                    Err(e) => code = report(&e),
                }
            }
            code
        }
        "run" => run_command(rest),
        "export" => export_command(rest),
        other => usage_error(&format!("unknown command '{other}'")),
    }
}

fn run_command(rest: &[String]) -> ExitCode {
    let mut opts = RunOptions::default();
    let mut resume_dir: Option<PathBuf> = None;
    let mut experiment: Option<String> = None;
    let mut it = rest.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--force" => opts.force = true,
            "--quiet" => opts.quiet = true,
            "--out" | "--resume" | "--checkpoint-seconds" => {
                let Some(v) = it.next() else { return usage_error(&format!("{a} needs a value")) };
                match a.as_str() {
                    "--out" => opts.out = Some(v.into()),
                    "--resume" => resume_dir = Some(v.into()),
                    _ => match v.parse::<f64>() {
                        Ok(s) if s.is_finite() && s >= 0.0 => opts.checkpoint_seconds = Some(s),
                        _ => {
                            return usage_error(&format!("--checkpoint-seconds {v}: allowed a number of seconds >= 0"))
                        }
                    },
                }
            }
            s if s.starts_with("--") => return usage_error(&format!("unknown option '{s}'")),
            s => {
                if experiment.is_some() {
                    return usage_error(&format!("one experiment at a time ('{s}' is a second one)"));
                }
                experiment = Some(s.to_string());
            }
        }
    }
    let result = match (resume_dir, experiment) {
        (Some(dir), None) => {
            if opts.out.is_some() || opts.force {
                return usage_error("--resume continues in its own folder: no --out or --force with it");
            }
            resume(&dir, &opts)
        }
        (Some(_), Some(_)) => return usage_error("give an experiment or --resume DIR, not both"),
        (None, None) => return usage_error("run needs an experiment (a TOML file or a bundled name)"),
        (None, Some(arg)) => match load(&arg) {
            Ok(exp) => {
                if !opts.quiet {
                    eprintln!(
                        "{}: {} test, {} run{}",
                        exp.source.file,
                        exp.test().name(),
                        exp.points.len(),
                        if exp.points.len() == 1 { "" } else { "s" }
                    );
                }
                run(&exp, &opts)
            }
            Err(e) => Err(e),
        },
    };
    match result {
        Ok(r) => {
            if r.skipped > 0 {
                println!("{} run(s) were already complete", r.skipped);
            }
            print!("{}", r.table);
            println!("results in {}", r.dir.display());
            ExitCode::SUCCESS
        }
        Err(e) => report(&e),
    }
}

/// `soilbag export lammps SCENE [--out DIR]`: the deck of one of `export::scenes`.
fn export_command(rest: &[String]) -> ExitCode {
    use soilbag::export::{lammps::deck_from_model, scenes};
    match rest.first().map(String::as_str) {
        Some("lammps") => {}
        Some(other) => return usage_error(&format!("export {other}: the one format is 'lammps'")),
        None => return usage_error("export needs a format: lammps"),
    }
    let (mut name, mut out): (Option<&str>, Option<PathBuf>) = (None, None);
    let mut it = rest[1..].iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => match it.next() {
                Some(v) => out = Some(v.into()),
                None => return usage_error("--out needs a value"),
            },
            s if s.starts_with("--") => return usage_error(&format!("unknown option '{s}'")),
            s if name.is_some() => return usage_error(&format!("one scene at a time ('{s}' is a second one)")),
            s => name = Some(s),
        }
    }
    let Some(name) = name else {
        return usage_error(&format!("export lammps needs a scene: {}", scenes::SCENES.join(", ")));
    };
    let written = scenes::scene(name).and_then(|sc| {
        let deck = deck_from_model(&sc.model, &sc.options)?;
        let dir = out.unwrap_or_else(|| PathBuf::from("out/lammps").join(name));
        let input = deck.write(&dir)?;
        Ok((deck, dir, input))
    });
    match written {
        Ok((deck, dir, input)) => {
            println!("wrote {} and {}", dir.join(deck.data_file()).display(), input.display());
            for n in &deck.notes {
                println!("note: {n}");
            }
            println!(
                "run: cd {} && lmp -in {}   (or mpirun -np 2 lmp -in {})",
                dir.display(),
                deck.input_file(),
                deck.input_file()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            // As elsewhere here: 1 a file error, 3 a failed run (the soilbag's filling), 2 bad input.
            ExitCode::from(match e {
                soilbag::Error::Io { .. } => 1,
                soilbag::Error::InvalidInput { .. } => 2,
                _ => 3,
            })
        }
    }
}
