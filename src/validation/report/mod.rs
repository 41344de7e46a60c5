//! `REPORT.md` and its figures, built from the runs in a campaign folder: for each test a
//! table of checks (paper value or theory, reference engine, Rapier engine, difference
//! between engines, pass or fail against a tolerance stated up front) and figures with both
//! engines. A run that is not there is reported as not run; nothing is filled in.

mod bag_friction;
mod bag_tensile;
mod soil_biaxial;
mod soilbag;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{run_dir, utc_now, RunInfo};
use crate::engine::EngineKind;
use crate::error::{Error, Result};
use crate::lab::{LabTest, Preset, TestKind};
use crate::output::ensure_dir;
use crate::paper;
use crate::plot::{Colour, LinePlot, Series, SeriesStyle};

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

/// Size of the report's figures but Fig. 10 (pixels).
const FIGURE_SIZE: (u32, u32) = (900, 600);

/// A CSV file read back as named columns of numbers (text cells become NaN).
pub struct Table {
    headers: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads `path`.
    pub fn read(path: &Path) -> Result<Table> {
        let mut r = csv::Reader::from_path(path).map_err(|e| Error::io(path, e))?;
        let headers = r.headers().map_err(|e| Error::io(path, e))?.iter().map(String::from).collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            rows.push(rec.map_err(|e| Error::io(path, e))?.iter().map(String::from).collect());
        }
        Ok(Table { headers, rows })
    }

    /// The column names.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }

    /// The column at `index` as numbers.
    pub fn column_at(&self, index: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r.get(index).and_then(|c| c.parse().ok()).unwrap_or(f64::NAN)).collect()
    }

    /// The column called `name` as numbers (empty if there is none).
    pub fn column(&self, name: &str) -> Vec<f64> {
        match self.headers.iter().position(|h| h == name) {
            Some(i) => self.column_at(i),
            None => Vec::new(),
        }
    }

    /// The text column called `name`.
    pub fn text(&self, name: &str) -> Vec<String> {
        match self.headers.iter().position(|h| h == name) {
            Some(i) => self.rows.iter().map(|r| r.get(i).cloned().unwrap_or_default()).collect(),
            None => Vec::new(),
        }
    }

    /// Pairs of two columns.
    pub fn xy(&self, x: &str, y: &str) -> Vec<(f64, f64)> {
        self.column(x).into_iter().zip(self.column(y)).collect()
    }
}

/// One run found in the campaign folder, with its typed summary.
struct Run<S> {
    dir: PathBuf,
    info: RunInfo,
    summary: S,
}

impl<S> Run<S> {
    /// The run of `test` on `engine`, if it has a `run.json`; its summary read by `read`,
    /// which fails (naming the file and the field) on a summary that lacks a field.
    fn load(
        root: &Path,
        preset: Preset,
        test: TestKind,
        engine: EngineKind,
        read: impl Fn(&Path) -> Result<S>,
    ) -> Result<Option<Run<S>>> {
        let dir = run_dir(root, preset, test, engine);
        let Some(info) = RunInfo::read(&dir) else { return Ok(None) };
        let summary = read(&dir)?;
        Ok(Some(Run { dir, info, summary }))
    }

    fn table(&self, name: &str) -> Option<Table> {
        Table::read(&self.dir.join(name)).ok()
    }
}

/// The runs of one test on both engines.
struct Pair<S>([Option<Run<S>>; 2]);

impl<S> Pair<S> {
    /// The runs of test `T`, read by its own [`LabTest::read_summary`].
    fn load<T: LabTest<Summary = S>>(root: &Path, preset: Preset) -> Result<Pair<S>> {
        Self::load_with(root, preset, T::KIND, T::read_summary)
    }

    /// The runs of `test`, their summaries read by `read`.
    fn load_with(root: &Path, preset: Preset, test: TestKind, read: impl Fn(&Path) -> Result<S>) -> Result<Pair<S>> {
        let [a, b] = ENGINES;
        Ok(Pair([Run::load(root, preset, test, a, &read)?, Run::load(root, preset, test, b, &read)?]))
    }

    fn any(&self) -> bool {
        self.0.iter().any(|r| r.is_some())
    }

    fn runs(&self) -> impl Iterator<Item = (EngineKind, &Run<S>)> {
        ENGINES.into_iter().zip(&self.0).filter_map(|(e, r)| r.as_ref().map(|r| (e, r)))
    }

    /// The summary of the first engine that ran.
    fn first(&self) -> Option<&S> {
        self.runs().next().map(|(_, r)| &r.summary)
    }

    fn value(&self, f: impl Fn(&Run<S>) -> Option<f64>) -> [Option<f64>; 2] {
        [self.0[0].as_ref().and_then(&f), self.0[1].as_ref().and_then(&f)]
    }

    /// The run table's rows of this test.
    fn info_rows(&self) -> [Option<&RunInfo>; 2] {
        [self.0[0].as_ref().map(|r| &r.info), self.0[1].as_ref().map(|r| &r.info)]
    }
}

/// Pass, fail or not run.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Status {
    /// Every engine that ran meets the tolerance.
    Pass,
    /// Some engine misses it.
    Fail,
    /// No engine ran the test.
    NotRun,
}

impl Status {
    fn text(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "**FAIL**",
            Status::NotRun => "not run",
        }
    }
}

/// One row of a check table.
pub struct Check {
    /// Short id (`S1`, `T2`, ...).
    pub id: String,
    /// What is checked.
    pub what: String,
    /// The paper's value or the theory.
    pub expected: String,
    /// The engines' values.
    pub values: [Option<f64>; 2],
    /// The tolerance, in words.
    pub tolerance: String,
    /// The outcome.
    pub status: Status,
    digits: usize,
    /// Shown instead of the engine difference computed from `values`.
    difference: Option<String>,
}

impl Check {
    fn new(
        id: &str,
        what: impl Into<String>,
        expected: impl Into<String>,
        values: [Option<f64>; 2],
        digits: usize,
        tolerance: impl Into<String>,
        pass: impl Fn(f64) -> bool,
    ) -> Check {
        let known: Vec<f64> = values.iter().flatten().copied().collect();
        let status = if known.is_empty() {
            Status::NotRun
        } else if known.iter().all(|&v| pass(v)) {
            Status::Pass
        } else {
            Status::Fail
        };
        Check {
            id: id.into(),
            what: what.into(),
            expected: expected.into(),
            values,
            tolerance: tolerance.into(),
            status,
            digits,
            difference: None,
        }
    }

    fn row(&self) -> String {
        let missing = if self.difference.is_some() { "—" } else { "not run" };
        let v = |x: Option<f64>| x.map(|x| format!("{x:.*}", self.digits)).unwrap_or_else(|| missing.into());
        format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            self.id,
            self.what,
            self.expected,
            v(self.values[0]),
            v(self.values[1]),
            self.difference.clone().unwrap_or_else(|| engine_difference(self.values)),
            self.tolerance,
            self.status.text()
        )
    }
}

/// Relative difference between the engines' values, in words.
fn engine_difference(v: [Option<f64>; 2]) -> String {
    match v {
        [Some(a), Some(b)] if a == b => "0 (identical)".into(),
        [Some(a), Some(b)] => format!("{:.2e}", relative_difference(a, b)),
        _ => "—".into(),
    }
}

fn relative_difference(a: f64, b: f64) -> f64 {
    let scale = a.abs().max(b.abs());
    if scale == 0.0 {
        0.0
    } else {
        (a - b).abs() / scale
    }
}

const CHECK_HEADER: &str =
    "| id | check | paper / theory | reference | Rapier | engine difference | tolerance | result |\n\
                            |---|---|---|---|---|---|---|---|\n";

/// The engine-agreement row of a test: the largest relative difference over `quantities`
/// (each the pair of engine values), and whether the two runs' CSVs are the same bytes.
fn agreement<S>(id: &str, test: &str, pair: &Pair<S>, quantities: &[[Option<f64>; 2]]) -> (Check, String) {
    let diffs: Vec<f64> = quantities
        .iter()
        .filter_map(|q| match q {
            [Some(a), Some(b)] => Some(relative_difference(*a, *b)),
            _ => None,
        })
        .collect();
    let both = pair.0.iter().all(|r| r.is_some()) && !diffs.is_empty();
    let worst = diffs.iter().copied().fold(0.0, f64::max);
    let mut c = Check::new(
        id,
        format!("{test}: largest engine difference over {} quantities", diffs.len()),
        "—",
        [None, None],
        0,
        format!("<= {:.0}%", 100.0 * ENGINE_TOLERANCE),
        |_| true,
    );
    c.status = if !both {
        Status::NotRun
    } else if worst <= ENGINE_TOLERANCE {
        Status::Pass
    } else {
        Status::Fail
    };
    let identical = match (&pair.0[0], &pair.0[1]) {
        (Some(a), Some(b)) => csv_identical(&a.dir, &b.dir),
        _ => None,
    };
    c.difference = Some(if both { format!("max {worst:.2e}") } else { "—".into() });
    let note = match identical {
        Some((n, same, only_one)) => format!(
            "the CSV files the two runs share ({n}) are {}byte-identical{}",
            if same { "" } else { "not all " },
            if only_one > 0 {
                format!("; {only_one} more are in one run only (not run on the other engine)")
            } else {
                String::new()
            }
        ),
        None => String::new(),
    };
    (c, note)
}

/// Compares the CSVs that `a` and `b` (and their subfolders) both have: how many, whether
/// all are the same bytes, and how many only one of them has.
fn csv_identical(a: &Path, b: &Path) -> Option<(usize, bool, usize)> {
    fn walk(dir: &Path, rel: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
        entries.sort();
        for p in entries {
            let name = rel.join(p.file_name().unwrap_or_default());
            if p.is_dir() {
                walk(&p, &name, out);
            } else if p.extension().is_some_and(|x| x == "csv") {
                out.push(name);
            }
        }
    }
    let (mut in_a, mut in_b) = (Vec::new(), Vec::new());
    walk(a, Path::new(""), &mut in_a);
    walk(b, Path::new(""), &mut in_b);
    let shared: Vec<&PathBuf> = in_a.iter().filter(|f| in_b.contains(f)).collect();
    if shared.is_empty() {
        return None;
    }
    let same = shared.iter().all(|f| match (std::fs::read(a.join(f)), std::fs::read(b.join(f))) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    });
    Some((shared.len(), same, in_a.len() + in_b.len() - 2 * shared.len()))
}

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
    /// Saves `plot` as `figures/<name>` and embeds it in the body.
    fn figure(&mut self, plot: &LinePlot, name: &str, (width, height): (u32, u32)) -> Result<()> {
        let path = self.dir.join(name);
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

fn fmt_list(v: &[f64], digits: usize) -> String {
    v.iter().map(|x| format!("{x:.digits$}")).collect::<Vec<_>>().join(" / ")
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
        "Built {} at commit {commit}{} by `cargo run --release --example validate{}` from the runs listed \
         below; each run folder keeps its outputs and a `run.json` with the commit it was computed from. \
         Reference engine lines are solid, Rapier engine lines dashed in the same colour; where the \
         engines agree exactly, the dashes lie on the solid line. What the numbers mean, and why some \
         rows fail or were not run, is in `validation/README.md`.\n",
        utc_now(),
        if dirty { " (with uncommitted changes)" } else { "" },
        if preset == Preset::Quick { " -- --quick" } else { " -- --report-only" }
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
         - Soilbag strength (sigma1 at bag breakage) within {:.0}% of the Matsuoka–Liu theory with the paper's phi at the target sigma2; \
         the bag adds strength; the largest tension at breakage is the strength within {:.0}%; the bag breaks; the tension is not uniform.\n",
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
            let csv = "axial_strain,sigma1_kpa,sigma2_kpa,deviator_kpa,max_tension_n_per_m,broken_bonds\n\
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
