//! The validation campaign: every test of the paper on both engines, and `REPORT.md` with
//! the engines side by side.
//!
//! `cargo run --release --example validate -- [--quick] [--dir DIR] [--engine reference|rapier|both]
//!  [--tests soil_biaxial,bag_tensile,bag_friction,soilbag] [--reuse] [--report-only]
//!  [--merge-soilbag DIR[,DIR...]]`
//!
//! Without `--quick` it runs the paper presets into `validation/` (hours on a 2-core
//! machine); `--quick` runs the reduced presets into `out/validation_quick/` in minutes.
//! `--reuse` keeps runs that already have a `run.json`; `--report-only` only rebuilds the
//! report from the runs there. `--merge-soilbag DIR[,DIR...]` adds soilbag runs made one or
//! a few pressures at a time (each folder with its `run.json`) to the campaign's soilbag run
//! of their engine, then rebuilds the report.

use soilbag::cli::{fail, Args};
use soilbag::lab::{Preset, TestKind};
use soilbag::validation::report::{write_report, Status};
use soilbag::validation::{merge_soilbag_runs, run_campaign, Campaign};
use soilbag::EngineKind;

const USAGE: &str = "validate [--quick] [--dir DIR] [--engine reference|rapier|both] \
                     [--tests soil_biaxial,bag_tensile,bag_friction,soilbag] [--reuse] [--report-only] \
                     [--merge-soilbag DIR[,DIR...]]";

fn main() {
    let args = Args::from_env(&["dir", "engine", "tests", "merge-soilbag"], &["quick", "reuse", "report-only"], USAGE);
    let preset = if args.flag("quick") { Preset::Quick } else { Preset::Paper };
    let default_dir = if preset == Preset::Quick { "out/validation_quick" } else { "validation" };
    let mut c = Campaign::full(preset, args.get("dir").unwrap_or(default_dir));
    c.reuse = args.flag("reuse");
    match args.get("engine").unwrap_or("both") {
        "both" => {}
        s => c.engines = vec![EngineKind::parse(s).unwrap_or_else(|e| fail(&format!("{e} (or both)")))],
    }
    if let Some(list) = args.get("tests") {
        c.tests = list.split(',').map(|t| TestKind::parse(t.trim()).unwrap_or_else(|e| fail(&e.to_string()))).collect();
    }
    if let Some(list) = args.get("merge-soilbag") {
        let parts: Vec<std::path::PathBuf> = list.split(',').map(|d| d.trim().into()).collect();
        let info = merge_soilbag_runs(&c.root, &parts).unwrap_or_else(|e| fail(&e.to_string()));
        eprintln!("[validate] soilbag on {}: {}", info.engine, info.command);
    }
    let report = if args.flag("report-only") || args.get("merge-soilbag").is_some() {
        write_report(&c.root, preset)
    } else {
        run_campaign(&c)
    };
    match report {
        Ok(r) => {
            for c in r.checks.iter().filter(|c| c.status != Status::Pass) {
                println!("{:>6} {:<8} {}", c.id, format!("{:?}", c.status), c.what);
            }
            let pass = r.checks.iter().filter(|c| c.status == Status::Pass).count();
            println!("{pass} of {} checks pass; report: {}", r.checks.len(), r.path.display());
        }
        Err(e) => fail(&e.to_string()),
    }
}
