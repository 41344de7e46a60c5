//! `export lammps`: a scene as a LAMMPS deck (docs/LAMMPS.md), and the cross-checks that
//! run LAMMPS beside the reference engine (validation/lammps/).

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use super::options::parse_count;
use super::{exit, CliError, CliResult, Runnable};
use crate::export::crosscheck::{box_check, friction_check, lammps_run_dir, soilbag_check, tensile_check, Check};
use crate::export::lammps::{column, read_csv, run_lmp};
use crate::export::scenes::{experiment_scenes, scene, SCENES};
use crate::lab::bag::BagSpacing;
use crate::lab::bag_friction::FrictionConfig;
use crate::lab::bag_tensile::TensileConfig;
use crate::output::write_json;

/// Export a scene to another code.
#[derive(Debug, Parser)]
pub struct ExportArgs {
    /// The format.
    #[command(subcommand)]
    pub format: ExportFormat,
}

/// The formats.
#[derive(Debug, Subcommand)]
pub enum ExportFormat {
    /// A LAMMPS 2021 data file and input script (docs/LAMMPS.md says what LAMMPS cannot do
    /// exactly), or the cross-checks against LAMMPS.
    Lammps(LammpsArgs),
}

/// Writes DIR/data.NAME and DIR/in.NAME and prints what LAMMPS does differently; with
/// `--run`, runs `lmp` there, which writes history.csv and final.csv. An experiment gets a
/// deck per case, each in its own folder, and DIR/run_all.sh to run them all.
#[derive(Debug, Parser)]
pub struct LammpsArgs {
    /// An experiment to export: a bundled one's name (`soilbag list`) or a file. Every case
    /// of every run (each pressure, normal force, sweep point) gets its own deck, started
    /// from where our test starts its loading (minutes for the paper's specimens).
    #[arg(value_name = "EXPERIMENT", conflicts_with = "scene")]
    pub experiment: Option<String>,
    /// Instead of an experiment, one of the cross-checks' scenes: box, bag_tensile,
    /// bag_tensile_paper, soilbag_quick or soilbag_paper (the soilbags at 50 kPa) [default:
    /// box].
    #[arg(long, value_parser = parse_scene)]
    pub scene: Option<String>,
    /// Output folder [default: out/lammps/EXPERIMENT or out/lammps/SCENE].
    #[arg(long, value_name = "DIR", value_parser = super::options::parse_out_dir)]
    pub out: Option<PathBuf>,
    /// Run `lmp` on the deck (on each deck in turn).
    #[arg(long)]
    pub run: bool,
    /// MPI ranks for `--run`.
    #[arg(long, value_name = "N", default_value = "1", value_parser = parse_count, allow_negative_numbers = true)]
    pub np: usize,
    /// Instead: run the cross-checks (the dense box on 1 and 2 ranks, the quick strip, the
    /// quick friction test's two bags) in DIR/runs/ and write DIR/summary.json.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["plot", "run", "out", "experiment", "scene"])]
    pub check: Option<PathBuf>,
    /// With --check: also the quick soilbag (minutes of CPU per LAMMPS run: an ensemble of
    /// --soilbag-runs runs on each side) and its figure.
    #[arg(long, requires = "check")]
    pub soilbag: bool,
    /// With --soilbag: the runs on each side, the first from the exported state, the others
    /// nudged (the same states on both sides); at least 2.
    #[arg(long, value_name = "N", default_value = "16", value_parser = parse_count, allow_negative_numbers = true, requires = "soilbag")]
    pub soilbag_runs: usize,
    /// With --soilbag: runs at a time on each side (each on one core).
    #[arg(long, value_name = "N", default_value = "1", value_parser = parse_count, allow_negative_numbers = true, requires = "soilbag")]
    pub jobs: usize,
    /// With --check: also the paper's strip.
    #[arg(long, requires = "check")]
    pub paper: bool,
    /// Instead: draw the soilbag figure again from the runs of DIR.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["run", "out", "experiment", "scene"])]
    pub plot: Option<PathBuf>,
}

fn parse_scene(s: &str) -> Result<String, String> {
    if SCENES.contains(&s) {
        Ok(s.to_string())
    } else {
        Err(format!("allowed: {}", SCENES.join(", ")))
    }
}

impl Runnable for ExportArgs {
    fn run(self) -> CliResult {
        match self.format {
            ExportFormat::Lammps(a) => a.run(),
        }
    }
}

impl Runnable for LammpsArgs {
    fn run(self) -> CliResult {
        if let Some(dir) = &self.plot {
            return plot_soilbag(dir);
        }
        if let Some(dir) = &self.check {
            return check(dir, self.soilbag.then_some((self.soilbag_runs, self.jobs)), self.paper);
        }
        let (name, decks) = match &self.experiment {
            Some(arg) => {
                let exp = crate::experiment::load(arg)?;
                crate::errln!(
                    "exporting {} ({} run(s)): building each case's starting state",
                    exp.name,
                    exp.points.len()
                );
                (exp.name.clone(), experiment_scenes(&exp, false)?)
            }
            None => {
                let name = self.scene.clone().unwrap_or_else(|| "box".into());
                let sc = scene(&name)?;
                (name, vec![(PathBuf::new(), sc)])
            }
        };
        let dir = self.out.clone().unwrap_or_else(|| PathBuf::from("out/lammps").join(&name));
        let mut written = Vec::new();
        for (sub, sc) in &decks {
            let d = dir.join(sub);
            let deck = sc.write(&d)?;
            crate::outln!("wrote {} and {}", d.join(deck.data_file()).display(), d.join(deck.input_file()).display());
            written.push((sub.clone(), d, deck));
        }
        // The notes are the same for every case of one test: say each once.
        let mut said: Vec<&String> = Vec::new();
        for n in written.iter().flat_map(|w| &w.2.notes) {
            if !said.contains(&n) {
                crate::outln!("note: {n}");
                said.push(n);
            }
        }
        if self.experiment.is_some() {
            let script = dir.join("run_all.sh");
            write_run_all(&script, &written.iter().map(|w| (w.0.clone(), w.2.input_file())).collect::<Vec<_>>())?;
            crate::outln!("run them all with: sh {} [ranks]", script.display());
        } else {
            let (_, d, deck) = &written[0];
            crate::outln!(
                "run it with: cd {} && lmp -in {}   (or mpirun -np 2 lmp -in {})",
                d.display(),
                deck.input_file(),
                deck.input_file()
            );
        }
        if self.run {
            for (_, d, deck) in &written {
                crate::errln!("running lmp on {} ({} rank(s))", d.join(deck.input_file()).display(), self.np);
                run_lmp(d, deck, self.np)?;
                crate::outln!("done: {}", d.join("history.csv").display());
            }
        }
        Ok(())
    }
}

/// Writes a POSIX shell script that runs every deck (folder, input file) in turn, on the
/// ranks its first argument gives (default 1).
fn write_run_all(path: &Path, decks: &[(PathBuf, String)]) -> CliResult {
    let mut s = String::from(
        "#!/bin/sh\n# Runs every deck of this export in turn (written by soilbag export lammps).\n\
         # Usage: sh run_all.sh [ranks]   (mpirun -np ranks lmp; each folder gets its history.csv)\n\
         set -e\nnp=${1:-1}\nif [ \"$np\" = 1 ]; then lmp=\"lmp\"; else lmp=\"mpirun -np $np lmp\"; fi\n\
         cd \"$(dirname \"$0\")\"\n",
    );
    for (sub, input) in decks {
        let sub = sub.display();
        s.push_str(&format!(
            "echo \"== {sub}\"\n(cd '{sub}' && $lmp -nocite -log log.lammps -in {input} > screen.txt)\n"
        ));
    }
    std::fs::write(path, s).map_err(|e| CliError::file(format!("{}: {e}", path.display())))?;
    Ok(())
}

/// LAMMPS's soilbag runs drawn beside our first one: more would hide each other.
const SOILBAG_RUNS_DRAWN: usize = 3;

/// Draws sigma1 and sigma2 against axial strain of the quick soilbag, our first run and
/// LAMMPS's first three (the first from the same state as ours), up to the first break, from
/// `dir/runs/soilbag_quick/` into `dir/soilbag_quick_50kpa.png` and `.svg`.
fn plot_soilbag(dir: &Path) -> CliResult {
    let runs = dir.join("runs/soilbag_quick");
    type Table = (Vec<String>, Vec<Vec<f64>>);
    let col = |t: &Table, c: &str| column(&t.0, &t.1, c);
    let pts = |t: &Table, y: &str, n: usize| -> crate::Result<Vec<(f64, f64)>> {
        Ok(col(t, "axial_strain")?.into_iter().zip(col(t, y)?).take(n).skip(1).collect())
    };
    let ours = read_csv(&runs.join("ours_history.csv"))?;
    let on = ours.1.len();
    let s1_ours = pts(&ours, "sigma1_kpa", on)?;
    let mut top = s1_ours.iter().map(|p| p.1).fold(0.0, f64::max);
    let mut plot = crate::plot::LinePlot::new(
        "Quick soilbag at 50 kPa to the first break, contact dashpots 0.05",
        "axial strain (-)",
        "stress (kPa)",
    )
    .line("sigma1, reference engine", s1_ours);
    let mut sigma2 = vec![("sigma2, reference engine".to_string(), pts(&ours, "sigma2_kpa", on)?)];
    for m in 0..SOILBAG_RUNS_DRAWN {
        let Ok(theirs) = read_csv(&runs.join(lammps_run_dir(m)).join("history.csv")) else { break };
        let intact = col(&theirs, "bonds_intact")?;
        let n = intact.iter().position(|&b| b < intact[0]).unwrap_or(intact.len());
        let s1 = pts(&theirs, "sigma1_kpa", n)?;
        top = s1.iter().map(|p| p.1).fold(top, f64::max);
        plot = plot.line(format!("sigma1, LAMMPS 2021, run {}", m + 1), s1);
        sigma2.push((format!("sigma2, LAMMPS 2021, run {}", m + 1), pts(&theirs, "sigma2_kpa", n)?));
    }
    for (label, p) in sigma2 {
        plot = plot.dashed(label, p);
    }
    let png = dir.join("soilbag_quick_50kpa.png");
    // The legend's eight lines beside the plot, where they cover no curve.
    plot.y_range(0.0, 1.1 * top)
        .legend(crate::plot::LegendPosition::Right)
        .save_png(&png, 1200, 700)
        .map_err(|e| CliError::file(format!("{}: {e}", png.display())))?;
    crate::outln!("wrote {}", png.display());
    Ok(())
}

/// Runs the cross-checks into `dir` and writes `dir/summary.json`.
fn check(dir: &Path, soilbag: Option<(usize, usize)>, paper: bool) -> CliResult {
    let mut errors: Vec<String> = Vec::new();
    let mut soilbag_ensemble = None;
    let mut ok = |r: crate::Result<Vec<Check>>| match r {
        Ok(c) => c,
        Err(e) => {
            crate::errln!("error: {e}");
            errors.push(e.to_string());
            Vec::new()
        }
    };
    let runs = dir.join("runs");
    let mut checks = Vec::new();
    checks.extend(ok(box_check(400, 2000, 1, &runs.join("box_1"))));
    checks.extend(ok(box_check(400, 2000, 2, &runs.join("box_2"))));
    checks.extend(ok(tensile_check(&TensileConfig::quick(), "bag_tensile_quick", &runs.join("tensile_quick"))));
    let fr = FrictionConfig::quick();
    for bag in [BagSpacing::Overlapping, BagSpacing::NonOverlapping] {
        let name = format!("bag_friction_quick_{}_fn10", bag.name());
        checks.extend(ok(friction_check(&fr, bag, 10.0, &name, &runs.join(&name))));
    }
    if paper {
        checks.extend(ok(tensile_check(&TensileConfig::paper(), "bag_tensile_paper", &runs.join("tensile_paper"))));
    }
    if let Some((soilbag_runs, jobs)) = soilbag {
        match soilbag_check(&runs.join("soilbag_quick"), soilbag_runs, jobs) {
            Ok(c) => {
                plot_soilbag(dir)?;
                checks.extend(c.checks.iter().cloned());
                soilbag_ensemble = Some(c);
            }
            Err(e) => {
                crate::errln!("error: {e}");
                errors.push(e.to_string());
            }
        }
    }
    for c in &checks {
        let se = c.ensemble.map_or(String::new(), |e| {
            format!(
                ", standard errors {:.2}% / {:.2}% (bound {}%)",
                100.0 * e.se_ours,
                100.0 * e.se_lammps,
                100.0 * e.se_bound
            )
        });
        crate::outln!(
            "{:<36} {:<18} ours {:>14.6} lammps {:>14.6} rel diff {:.3e} (tolerance {}){se} {}",
            c.name,
            c.quantity,
            c.ours,
            c.lammps,
            c.rel_diff,
            c.tolerance,
            if c.passed() { "ok" } else { "OVER" }
        );
    }
    let mut json =
        serde_json::json!({ "lammps": "29 Sep 2021 - Update 2 (Debian lmp)", "checks": checks, "errors": errors });
    if let Some(c) = &soilbag_ensemble {
        // Every run of both ensembles, for their scatter.
        json["soilbag_runs"] = serde_json::json!({ "ours": c.ours, "lammps": c.lammps });
    }
    let path = dir.join("summary.json");
    write_json(&path, &json)?;
    crate::outln!("wrote {}", path.display());
    let over = checks.iter().filter(|c| !c.passed()).count();
    if over > 0 || !errors.is_empty() {
        return Err(CliError {
            code: exit::CHECKS,
            message: format!(
                "{over} check(s) over tolerance, {} could not be made; see {}",
                errors.len(),
                path.display()
            ),
        });
    }
    Ok(())
}
