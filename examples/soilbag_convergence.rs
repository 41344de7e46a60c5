//! The soilbag's convergence study: runs the study's cases (or those named), each at one
//! pressure, `--jobs` at a time, checkpointing as they go so that an interrupted study
//! resumes where it stopped; then rewrites the study's `summary.json` and rate figure.
//!
//! `cargo run --release --example soilbag_convergence -- [--list] [--runs NAME,...]
//!  [--groups rate,damping,scaling,seed,stiff_bag] [--jobs N] [--engine reference|rapier]
//!  [--dir DIR] [--checkpoints DIR] [--checkpoint-seconds S] [--soil-summary FILE]`

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use soilbag::cli::{fail, Args};
use soilbag::lab::soil_biaxial::BiaxialSummary;
use soilbag::lab::soilbag::SoilPhi;
use soilbag::validation::convergence::{plan, run_case, write_study_summary};
use soilbag::EngineKind;

const USAGE: &str = "soilbag_convergence [--list] [--summary (only rewrite summary.json)] [--runs NAME,...] [--groups rate,damping,scaling,seed,stiff_bag] \
                     [--jobs N (1)] [--engine reference|rapier (reference)] \
                     [--dir DIR (validation/studies/soilbag_convergence)] \
                     [--checkpoints DIR (validation/in_progress/soilbag_convergence)] [--checkpoint-seconds S (600)] \
                     [--soil-summary FILE (validation/paper/soil_biaxial/reference/summary.json)]";

fn main() {
    let args = Args::from_env(
        &["runs", "groups", "jobs", "engine", "dir", "checkpoints", "checkpoint-seconds", "soil-summary"],
        &["list", "summary"],
        USAGE,
    );
    let engine = args.engine(EngineKind::Reference);
    let root = PathBuf::from(args.get("dir").unwrap_or("validation/studies/soilbag_convergence"));
    let store = PathBuf::from(args.get("checkpoints").unwrap_or("validation/in_progress/soilbag_convergence"));
    let every: f64 = args
        .get("checkpoint-seconds")
        .map(|s| {
            s.parse().ok().filter(|&x: &f64| x >= 0.0).unwrap_or_else(|| fail("--checkpoint-seconds: seconds >= 0"))
        })
        .unwrap_or(600.0);
    let jobs: usize = args
        .get("jobs")
        .map(|s| s.parse().ok().filter(|&k| k >= 1).unwrap_or_else(|| fail("--jobs: a whole number >= 1")))
        .unwrap_or(1);
    // The soil test's friction angles per pressure, for the theory lines (b)-(d).
    let soil_summary = args.get("soil-summary").unwrap_or("validation/paper/soil_biaxial/reference/summary.json");
    let soil_phi = match std::fs::read_to_string(soil_summary) {
        Ok(text) => {
            let s: BiaxialSummary = serde_json::from_str(&text)
                .unwrap_or_else(|e| fail(&format!("--soil-summary {soil_summary}: not a soil test summary: {e}")));
            SoilPhi::from_biaxial(&s)
        }
        Err(e) => fail(&format!("--soil-summary {soil_summary}: {e}")),
    };
    let all = plan();
    let split = |s: &str| s.split(',').map(|x| x.trim().to_string()).collect::<Vec<_>>();
    let names = args.get("runs").map(split);
    let groups = args.get("groups").map(split);
    for n in names.iter().flatten() {
        if !all.iter().any(|c| &c.name == n) {
            fail(&format!("--runs: no run '{n}' in the study (see --list)"));
        }
    }
    let chosen: Vec<_> = all
        .iter()
        .filter(|c| names.as_ref().is_none_or(|n| n.contains(&c.name)))
        .filter(|c| groups.as_ref().is_none_or(|g| g.contains(&c.group)))
        .cloned()
        .collect();
    if args.flag("summary") {
        let s = write_study_summary(&root, &soil_phi).unwrap_or_else(|e| fail(&e.to_string()));
        eprintln!("{}: {} finished runs", root.join("summary.json").display(), s.runs.len());
        return;
    }
    if args.flag("list") {
        for c in &chosen {
            println!("{:10} {}", c.group, c.name);
        }
        return;
    }
    eprintln!("{} runs, {jobs} at a time, on the {} engine, into {}", chosen.len(), engine.name(), root.display());
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some(case) = chosen.get(k) else { break };
                match run_case(case, engine, &root, &store, every, &soil_phi) {
                    Ok(r) => eprintln!(
                        "{}: sigma1 = {:.2} kPa at strain {:.4} ({:.0} s)",
                        case.name, r.sigma1_at_first_break_kpa, r.axial_strain_at_break, r.wall_seconds
                    ),
                    Err(e) => failures.lock().unwrap().push(format!("{}: {e}", case.name)),
                }
                if let Err(e) = write_study_summary(&root, &soil_phi) {
                    failures.lock().unwrap().push(format!("summary: {e}"));
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    if !failures.is_empty() {
        fail(&failures.join("\n"));
    }
}
