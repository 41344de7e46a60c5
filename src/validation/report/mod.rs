//! `REPORT.md` and its figures, built from the runs in a campaign folder: for each test a
//! table of checks (paper value or theory, reference engine, Rapier engine, difference
//! between engines, pass or fail against a tolerance stated up front) and figures with both
//! engines. A run that is not there is reported as not run; nothing is filled in.

mod bag_friction;
mod bag_tensile;
mod checks;
mod runs;
mod soil_biaxial;
mod soilbag;
mod table;

pub use checks::{Check, Status};

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::engine::EngineKind;
use crate::error::{Error, Result};
use crate::lab::{Preset, TestKind};
use crate::output::ensure_dir;
use crate::paper;
use crate::plot::{Colour, LegendPosition, LinePlot, Series, SeriesStyle};
use crate::validation::utc_now;
use checks::{agreement, CHECK_HEADER};
use runs::{Pair, Run};
use table::fmt_list;

/// Relative difference between the engines allowed on stresses, strengths and coefficients.
pub const ENGINE_TOLERANCE: f64 = 0.02;
/// Allowed |phi - paper phi| (degrees).
pub const PHI_TOLERANCE_DEG: f64 = 2.0;
/// Allowed relative error of the strip's stiffness and strength.
pub const BAG_TOLERANCE: f64 = 0.01;
/// Allowed relative difference between the soilbag's DEM strength at the first break and
/// the theory's line (c): the soil test's phi at that pressure, B and H at the break.
pub const SOILBAG_THEORY_TOLERANCE: f64 = 0.05;

const ENGINES: [EngineKind; 2] = [EngineKind::Reference, EngineKind::Rapier];

/// Size of the report's figures but Fig. 10 (pixels), a third wider for the legend beside
/// the plot.
const FIGURE_SIZE: (u32, u32) = (1200, 600);

/// Reference solid, Rapier dashed, in the same colour.
fn engine_series(engine: EngineKind, label: &str, colour: usize, points: Vec<(f64, f64)>) -> Series {
    let style = match engine {
        EngineKind::Reference => SeriesStyle::Line,
        EngineKind::Rapier => SeriesStyle::Dashed,
    };
    Series::new(format!("{label} ({})", engine.name()), points, style).colour(Colour::Palette(colour))
}

/// Markers for both engines (the colour tells them apart; identical results overlap).
fn engine_markers(engine: EngineKind, label: &str, colour: usize, points: Vec<(f64, f64)>) -> Series {
    Series::new(format!("{label} ({})", engine.name()), points, SeriesStyle::Markers).colour(Colour::Palette(colour))
}

/// What the tests' sections build: the body of the report, its checks and its figures.
struct Sections {
    body: String,
    checks: Vec<Check>,
    /// The figures folder.
    dir: PathBuf,
    /// The figures written, by name.
    made: Vec<String>,
}

impl Sections {
    /// Saves `plot` as `figures/<name>`, its legend beside the plot, and embeds it in the
    /// body.
    fn figure(&mut self, plot: &LinePlot, name: &str, (width, height): (u32, u32)) -> Result<()> {
        let path = self.dir.join(name);
        // Inside the plot, the legends of both engines' curves covered some of them.
        let plot = plot.clone().legend(LegendPosition::Right);
        plot.save_png(&path, width, height).map_err(|e| Error::io(&path, e))?;
        self.made.push(name.to_string());
        self.body.push_str(&format!("![{name}](figures/{name})\n\n"));
        Ok(())
    }

    /// Appends a test's engine-agreement check, then its table of checks (those from
    /// `start`) and the note on whether its CSVs are identical.
    fn finish_checks<S>(
        &mut self,
        start: usize,
        (id, test): (&str, &str),
        pair: &Pair<S>,
        quantities: &[[Option<f64>; 2]],
    ) {
        let (agree, note) = agreement(id, test, pair, quantities);
        self.checks.push(agree);
        self.body.push_str(CHECK_HEADER);
        for c in &self.checks[start..] {
            self.body.push_str(&c.row());
        }
        if !note.is_empty() {
            let _ = writeln!(self.body, "\nEngines: {note}.");
        }
    }
}

/// What [`write_report`] wrote.
pub struct Report {
    /// `REPORT.md`.
    pub path: PathBuf,
    /// Every check, in the report's order.
    pub checks: Vec<Check>,
    /// The figures written into `figures/`.
    pub figures: Vec<String>,
}

impl Report {
    /// The check with this id.
    pub fn check(&self, id: &str) -> Option<&Check> {
        self.checks.iter().find(|c| c.id == id)
    }
}

/// Builds `root/REPORT.md` and `root/figures/` from the runs under `root/<preset>/`. A run
/// whose `summary.json` lacks a field is an error naming the file and the field.
pub fn write_report(root: &Path, preset: Preset) -> Result<Report> {
    use crate::lab::{bag_friction::BagFriction, bag_tensile::BagTensile, soil_biaxial::SoilBiaxial};
    let soil = Pair::load::<SoilBiaxial>(root, preset)?;
    let tensile = Pair::load::<BagTensile>(root, preset)?;
    let friction = Pair::load::<BagFriction>(root, preset)?;
    let bag = Pair::load_with(root, preset, TestKind::Soilbag, soilbag::read_summary)?;
    let mut out =
        Sections { body: String::new(), checks: Vec::new(), dir: ensure_dir(root.join("figures"))?, made: Vec::new() };
    soil_biaxial::section(&mut out, &soil)?;
    bag_tensile::section(&mut out, &tensile)?;
    bag_friction::section(&mut out, &friction)?;
    let soil_phi = soil.0[0].as_ref().map(|r| r.summary.phi_deg);
    soilbag::section(&mut out, &bag, soil_phi)?;
    let Sections { body, checks, made, .. } = out;

    // Assemble: header, runs, tolerances, summary of checks, then the sections.
    let mut md = String::new();
    let _ = writeln!(md, "# Validation report ({} preset)\n", preset.name());
    let (commit, dirty) = super::git_state();
    let _ = writeln!(
        md,
        "Built {} at commit {commit}{} from the runs listed below; `cargo run --release --example \
         validate{}` builds it again from them. Each run folder keeps its outputs and a `run.json` \
         with the commit it was computed from. Reference engine lines are solid, Rapier engine \
         lines dashed in the same colour; where the engines agree exactly, the dashes lie on the \
         solid line. What the numbers mean, and why some rows fail or were not run, is in \
         `validation/README.md`.\n",
        utc_now(),
        if dirty { " (with uncommitted changes)" } else { "" },
        if preset == Preset::Quick { " -- --quick --report-only" } else { " -- --report-only" }
    );
    md.push_str(
        "## Runs\n\n| test | engine | commit | finished (UTC) | wall time (s) | folder |\n|---|---|---|---|---|---|\n",
    );
    for (test, infos) in [
        (TestKind::SoilBiaxial, soil.info_rows()),
        (TestKind::BagTensile, tensile.info_rows()),
        (TestKind::BagFriction, friction.info_rows()),
        (TestKind::Soilbag, bag.info_rows()),
    ] {
        for (e, slot) in ENGINES.iter().zip(infos) {
            match slot {
                Some(info) => {
                    let _ = writeln!(
                        md,
                        "| {} | {} | {}{} | {} | {:.0} | `{}/{}/{}` |",
                        test.name(),
                        e.name(),
                        info.commit,
                        if info.dirty { " (uncommitted changes)" } else { "" },
                        info.finished_utc,
                        info.wall_seconds,
                        preset.name(),
                        test.name(),
                        e.name()
                    );
                }
                None => {
                    let _ = writeln!(md, "| {} | {} | not run | — | — | — |", test.name(), e.name());
                }
            }
        }
    }
    md.push_str("\n## Tolerances (stated before the results)\n\n");
    let _ = writeln!(
        md,
        "- Engines agree within {:.0}% on every stress, strength, coefficient and strain compared (`S6`, `T5`, `F5`, `B6`).\n\
         - Soil friction angle within {PHI_TOLERANCE_DEG}° of the paper's {}°; the s–t line fits with R² ≥ 0.95; the side servo holds \
         sigma2 within 2%; the dense specimen dilates.\n\
         - Bag strip stiffness within {:.0}% of `kn x spacing`, strength within {:.0}% of {} N/m, linear (R² ≥ 0.999), no premature break.\n\
         - Interface friction: both coefficients above the input {}, the overlapping bag's lower, Fs linear in Fn (R² ≥ 0.99). The paper gives no numbers.\n\
         - Soilbag strength (sigma1 averaged just before the first bond break) within {:.0}% of the Matsuoka–Liu theory (c): the soil \
         test's friction angle at that pressure, B and H at the break, the bond strength as T; the bag adds strength (over the unbagged \
         soil's peak); the largest tension at breakage is the strength within {:.0}%; the bag breaks; the tension is not uniform.\n",
        100.0 * ENGINE_TOLERANCE,
        paper::PHI_DEG,
        100.0 * BAG_TOLERANCE,
        100.0 * BAG_TOLERANCE,
        paper::BAG_TENSILE_STRENGTH,
        paper::BAG_INTERFACE_MU,
        100.0 * SOILBAG_THEORY_TOLERANCE,
        100.0 * BAG_TOLERANCE,
    );
    let count = |s: Status| checks.iter().filter(|c| c.status == s).count();
    let _ = writeln!(
        md,
        "## Summary\n\n{} checks: {} pass, {} fail, {} not run.\n",
        checks.len(),
        count(Status::Pass),
        count(Status::Fail),
        count(Status::NotRun)
    );
    let failed: Vec<&Check> = checks.iter().filter(|c| c.status == Status::Fail).collect();
    if !failed.is_empty() {
        md.push_str("Failed: ");
        md.push_str(&failed.iter().map(|c| format!("`{}` ({})", c.id, c.what)).collect::<Vec<_>>().join("; "));
        md.push_str(". See `validation/README.md` for what is known about each.\n\n");
    }
    md.push_str(&body);
    let path = root.join("REPORT.md");
    std::fs::write(&path, md).map_err(|e| Error::io(&path, e))?;
    Ok(Report { path, checks, figures: made })
}

/// The figures the report embeds when every test has run.
pub const FIGURES: [&str; 8] = [
    "fig1_deviator.png",
    "fig2_volumetric.png",
    "fig3_s_t.png",
    "fig4_tensile.png",
    "fig6_friction.png",
    "fig8_soilbag.png",
    "fig9_strength.png",
    "fig10_tension.png",
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validation::{run_dir, RunInfo};

    /// Writes a soilbag run of `engine` whose summary has the tensions B3 reads.
    fn fake_soilbag_run(root: &Path, engine: EngineKind, confining: &[f64], tension: &[f64]) {
        let dir = run_dir(root, Preset::Paper, TestKind::Soilbag, engine);
        std::fs::create_dir_all(&dir).unwrap();
        let info = RunInfo {
            test: "soilbag".into(),
            engine: engine.name().into(),
            preset: "paper".into(),
            commit: "test".into(),
            dirty: false,
            finished_utc: String::new(),
            wall_seconds: 0.0,
            command: String::new(),
        };
        std::fs::write(dir.join("run.json"), serde_json::to_string(&info).unwrap()).unwrap();
        // A whole summary of today's format, with the fields B3 reads changed.
        let study = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/validation/studies/soilbag_convergence/runs/bagged_paper_25kpa_rate0.1/summary.json"
        );
        let mut summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(study).unwrap()).unwrap();
        let n = confining.len();
        for (key, value) in [
            ("confining_kpa", serde_json::json!(confining)),
            ("max_tension_n_per_m", serde_json::json!(tension)),
            ("tensile_strength_n_per_m", serde_json::json!(400.0)),
            ("sigma1_at_break_kpa", serde_json::json!(confining.iter().map(|p| 2.0 * p + 30.0).collect::<Vec<_>>())),
            ("theory_sigma1_kpa", serde_json::json!(confining.iter().map(|p| 2.0 * p + 20.0).collect::<Vec<_>>())),
            ("axial_strain_at_break", serde_json::json!(vec![0.1; n])),
            ("broke", serde_json::json!(vec![true; n])),
        ] {
            summary[key] = value;
        }
        std::fs::write(dir.join("summary.json"), summary.to_string()).unwrap();
        // The curves the figures draw.
        for p in confining {
            let csv = "axial_strain,sigma1_kpa,sigma2_kpa,deviator_kpa,max_tension_n_per_m,bonds_broken\n\
                       0,50,50,0,0,0\n0.1,90,50,20,400,1\n";
            std::fs::write(dir.join(format!("soilbag_{p}kpa.csv")), csv).unwrap();
            let tension = "position_m,tension_n_per_m_at_strain_0.100\n0,300\n0.01,400\n";
            std::fs::write(dir.join(format!("tension_{p}kpa.csv")), tension).unwrap();
        }
    }

    #[test]
    fn bond_tension_is_compared_over_the_pressures_both_engines_ran() {
        let root = std::env::temp_dir().join(format!("soilbag_report_b3_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        // The reference engine's extra pressure carries a larger tension that must not enter.
        fake_soilbag_run(&root, EngineKind::Reference, &[25.0, 50.0], &[420.0, 400.0]);
        fake_soilbag_run(&root, EngineKind::Rapier, &[50.0], &[400.0]);
        let report = write_report(&root, Preset::Paper).unwrap();
        let b3 = report.checks.iter().find(|c| c.id == "B3").unwrap();
        assert_eq!(b3.values, [Some(400.0), Some(400.0)]);
        assert!(b3.what.contains("sigma2 = 50 kPa"), "{}", b3.what);
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn a_summary_without_a_field_stops_the_report_and_names_it() {
        let root = std::env::temp_dir().join(format!("soilbag_report_missing_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        fake_soilbag_run(&root, EngineKind::Reference, &[50.0], &[400.0]);
        let path = run_dir(&root, Preset::Paper, TestKind::Soilbag, EngineKind::Reference).join("summary.json");
        let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("max_tension_n_per_m");
        std::fs::write(&path, v.to_string()).unwrap();
        let err = write_report(&root, Preset::Paper).err().expect("refused").to_string();
        assert!(err.contains("summary.json") && err.contains("max_tension_n_per_m"), "{err}");
        let _ = std::fs::remove_dir_all(&root);
    }
}
