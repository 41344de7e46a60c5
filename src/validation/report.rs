//! `REPORT.md` and its figures, built from the runs in a campaign folder: for each test a
//! table of checks (paper value or theory, reference engine, Rapier engine, difference
//! between engines, pass or fail against a tolerance stated up front) and figures with both
//! engines. A run that is not there is reported as not run; nothing is filled in.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::{run_dir, utc_now, RunInfo};
use crate::engine::EngineKind;
use crate::error::{Error, Result};
use crate::lab::theory;
use crate::lab::{Preset, TestKind};
use crate::output::ensure_dir;
use crate::paper;
use crate::plot::{Colour, LegendPosition, LinePlot, Series, SeriesStyle};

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

/// One run found in the campaign folder.
struct Run {
    dir: PathBuf,
    info: RunInfo,
    summary: Value,
}

impl Run {
    fn load(root: &Path, preset: Preset, test: TestKind, engine: EngineKind) -> Option<Run> {
        let dir = run_dir(root, preset, test, engine);
        let info = RunInfo::read(&dir)?;
        let summary = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).ok()?).ok()?;
        Some(Run { dir, info, summary })
    }

    fn num(&self, path: &[&str]) -> Option<f64> {
        path.iter().try_fold(&self.summary, |v, k| v.get(k))?.as_f64()
    }

    fn nums(&self, key: &str) -> Vec<f64> {
        self.summary
            .get(key)
            .and_then(|v| v.as_array())
            .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
            .unwrap_or_default()
    }

    fn table(&self, name: &str) -> Option<Table> {
        Table::read(&self.dir.join(name)).ok()
    }
}

/// The runs of one test on both engines.
struct Pair([Option<Run>; 2]);

impl Pair {
    fn load(root: &Path, preset: Preset, test: TestKind) -> Pair {
        Pair(ENGINES.map(|e| Run::load(root, preset, test, e)))
    }

    fn any(&self) -> bool {
        self.0.iter().any(|r| r.is_some())
    }

    fn runs(&self) -> impl Iterator<Item = (EngineKind, &Run)> {
        ENGINES.into_iter().zip(&self.0).filter_map(|(e, r)| r.as_ref().map(|r| (e, r)))
    }

    fn value(&self, f: impl Fn(&Run) -> Option<f64>) -> [Option<f64>; 2] {
        [self.0[0].as_ref().and_then(&f), self.0[1].as_ref().and_then(&f)]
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
fn agreement(id: &str, test: &str, pair: &Pair, quantities: &[[Option<f64>; 2]]) -> (Check, String) {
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

/// Appends a test's engine-agreement check, then its table of checks (those from `start`)
/// and the note on whether its CSVs are identical.
fn finish_checks(
    body: &mut String,
    checks: &mut Vec<Check>,
    start: usize,
    (id, test): (&str, &str),
    pair: &Pair,
    quantities: &[[Option<f64>; 2]],
) {
    let (agree, note) = agreement(id, test, pair, quantities);
    checks.push(agree);
    body.push_str(CHECK_HEADER);
    for c in &checks[start..] {
        body.push_str(&c.row());
    }
    if !note.is_empty() {
        let _ = writeln!(body, "\nEngines: {note}.");
    }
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

struct Figures {
    dir: PathBuf,
    made: Vec<String>,
}

impl Figures {
    fn save(&mut self, plot: &LinePlot, name: &str, width: u32, height: u32) -> Result<String> {
        let path = self.dir.join(name);
        plot.save_png(&path, width, height).map_err(|e| Error::io(&path, e))?;
        self.made.push(name.to_string());
        Ok(format!("![{name}](figures/{name})\n\n"))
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

/// Builds `root/REPORT.md` and `root/figures/` from the runs under `root/<preset>/`.
pub fn write_report(root: &Path, preset: Preset) -> Result<Report> {
    let mut figs = Figures { dir: ensure_dir(root.join("figures"))?, made: Vec::new() };
    let soil = Pair::load(root, preset, TestKind::SoilBiaxial);
    let tensile = Pair::load(root, preset, TestKind::BagTensile);
    let friction = Pair::load(root, preset, TestKind::BagFriction);
    let bag = Pair::load(root, preset, TestKind::Soilbag);
    let mut checks: Vec<Check> = Vec::new();
    let mut body = String::new();

    // Soil biaxial test.
    body.push_str("## Soil biaxial test (paper §2.1, Figs. 1–3)\n\n");
    if soil.any() {
        let phi = soil.value(|r| r.num(&["phi_deg"]));
        let sin_phi = soil.value(|r| r.num(&["sin_phi"]));
        let r2 = soil.value(|r| r.num(&["fit_r2"]));
        let side = soil.value(|r| r.nums("side_stress_error").into_iter().reduce(f64::max));
        let dilation = soil.value(|r| {
            let t = r.table("biaxial_50kpa.csv")?;
            t.column("volumetric_strain").last().copied()
        });
        let start = checks.len();
        checks.push(Check::new(
            "S1",
            "friction angle phi (deg)",
            format!("{}", paper::PHI_DEG),
            phi,
            2,
            format!("within {PHI_TOLERANCE_DEG}° of the paper"),
            |v| (v - paper::PHI_DEG).abs() <= PHI_TOLERANCE_DEG,
        ));
        checks.push(Check::new("S2", "sin phi", format!("{}", paper::SIN_PHI), sin_phi, 4, "(follows S1)", |_| true));
        checks.push(Check::new("S3", "s–t line through the origin, R²", "—", r2, 4, ">= 0.95", |v| v >= 0.95));
        checks.push(Check::new(
            "S4",
            "servo: largest side-stress error during compression",
            "—",
            side,
            4,
            "<= 0.02",
            |v| v <= 0.02,
        ));
        checks.push(Check::new(
            "S5",
            "volumetric strain at the end, 50 kPa (dense: dilates, < 0)",
            "dilation (Fig. 2)",
            dilation,
            4,
            "< 0",
            |v| v < 0.0,
        ));
        let mut quantities = vec![phi, sin_phi];
        for k in 0..4 {
            quantities.push(soil.value(|r| r.nums("peak_deviator_kpa").get(k).copied()));
            quantities.push(soil.value(|r| r.nums("final_deviator_kpa").get(k).copied()));
        }
        finish_checks(&mut body, &mut checks, start, ("S6", "soil biaxial"), &soil, &quantities);
        body.push_str("\n| engine | disks | porosity | dt (s) | sigma2 (kPa) | peak t (kPa) | residual t (kPa) | wall time (s) |\n|---|---|---|---|---|---|---|---|\n");
        for (e, r) in soil.runs() {
            let _ = writeln!(
                body,
                "| {} | {} | {:.4} | {:.3e} | {} | {} | {} | {:.0} |",
                e.name(),
                r.num(&["n_particles"]).unwrap_or(f64::NAN),
                r.num(&["porosity"]).unwrap_or(f64::NAN),
                r.num(&["dt"]).unwrap_or(f64::NAN),
                fmt_list(&r.nums("confining_kpa"), 0),
                fmt_list(&r.nums("peak_deviator_kpa"), 2),
                fmt_list(&r.nums("final_deviator_kpa"), 2),
                r.info.wall_seconds
            );
        }
        body.push('\n');
        let mut fig1 =
            LinePlot::new("Fig. 1: deviatoric stress, soil biaxial test", "axial strain", "(sigma1 - sigma2)/2 (kPa)");
        let mut fig2 = LinePlot::new(
            "Fig. 2: volumetric strain at 50 kPa (compression +, dilation -)",
            "axial strain",
            "volumetric strain",
        );
        let mut fig3 = LinePlot::new("Fig. 3: s-t plot, residual strengths", "s (kPa)", "t (kPa)")
            .legend(LegendPosition::LowerRight);
        let mut smax: f64 = 0.0;
        for (e, r) in soil.runs() {
            for (k, p) in r.nums("confining_kpa").iter().enumerate() {
                if let Some(t) = r.table(&format!("biaxial_{p}kpa.csv")) {
                    fig1 = fig1.series(engine_series(e, &format!("{p} kPa"), k, t.xy("axial_strain", "deviator_kpa")));
                    if *p == 50.0 {
                        fig2 = fig2.series(engine_series(e, "50 kPa", 0, t.xy("axial_strain", "volumetric_strain")));
                    }
                }
            }
            let s = r.nums("final_mean_kpa");
            let t = r.nums("final_deviator_kpa");
            smax = smax.max(s.iter().copied().fold(0.0, f64::max) * 1.1);
            let ci = if e == EngineKind::Reference { 0 } else { 1 };
            fig3 = fig3.series(engine_markers(e, "residual strength", ci, s.into_iter().zip(t).collect()));
            if let Some(sp) = r.num(&["sin_phi"]) {
                fig3 = fig3.series(engine_series(
                    e,
                    &format!("fit sin phi = {sp:.4}"),
                    ci,
                    vec![(0.0, 0.0), (smax, sp * smax)],
                ));
            }
        }
        fig3 = fig3.series(
            Series::new(
                format!("paper: sin phi = {}", paper::SIN_PHI),
                [(0.0, 0.0), (smax, paper::SIN_PHI * smax)],
                SeriesStyle::Dashed,
            )
            .colour(Colour::Rgb(0, 0, 0)),
        );
        body.push_str(&figs.save(&fig1, "fig1_deviator.png", 900, 600)?);
        body.push_str(&figs.save(&fig2, "fig2_volumetric.png", 900, 600)?);
        body.push_str(&figs.save(&fig3, "fig3_s_t.png", 900, 600)?);
        body.push_str("Data: `biaxial_<p>kpa.csv`, `grading.csv` and `summary.json` in each run folder.\n\n");
    } else {
        body.push_str("Not run.\n\n");
    }

    // Bag tensile test.
    body.push_str("## Bag tensile test (paper §2.2, Fig. 4)\n\n");
    if tensile.any() {
        let stiffness = tensile.value(|r| r.num(&["stiffness_n_per_m"]));
        let analytic = tensile.value(|r| r.num(&["analytic_stiffness_n_per_m"])).into_iter().flatten().next();
        let strength = tensile.value(|r| r.num(&["strength_n_per_m"]));
        let target = tensile.value(|r| r.num(&["bond_tensile_strength_n_per_m"])).into_iter().flatten().next();
        let r2 = tensile.value(|r| r.num(&["linearity_r2"]));
        let premature = tensile
            .value(|r| r.summary.get("premature_break").and_then(|v| v.as_bool()).map(|b| f64::from(u8::from(b))));
        let k0 = analytic.unwrap_or(f64::NAN);
        let t0 = target.unwrap_or(paper::BAG_TENSILE_STRENGTH);
        let start = checks.len();
        checks.push(Check::new(
            "T1",
            "strip stiffness (N/m)",
            format!("kn x spacing = {k0:.1}"),
            stiffness,
            3,
            format!("within {:.0}%", 100.0 * BAG_TOLERANCE),
            |v| (v / k0 - 1.0).abs() <= BAG_TOLERANCE,
        ));
        checks.push(Check::new(
            "T2",
            "tensile strength (N/m)",
            format!("{t0}"),
            strength,
            3,
            format!("within {:.0}%", 100.0 * BAG_TOLERANCE),
            |v| (v / t0 - 1.0).abs() <= BAG_TOLERANCE,
        ));
        checks.push(Check::new("T3", "linearity up to 90% of the strength, R²", "linear", r2, 6, ">= 0.999", |v| {
            v >= 0.999
        }));
        checks.push(Check::new(
            "T4",
            "premature break (1 = a bond broke below 99% of the strength)",
            "0",
            premature,
            0,
            "= 0",
            |v| v == 0.0,
        ));
        let strain = tensile.value(|r| r.num(&["strain_at_break"]));
        finish_checks(&mut body, &mut checks, start, ("T5", "bag tensile"), &tensile, &[stiffness, strength, strain]);
        body.push_str(
            "\n| engine | disks | dt (s) | steps | strain at break | wall time (s) |\n|---|---|---|---|---|---|\n",
        );
        for (e, r) in tensile.runs() {
            let _ = writeln!(
                body,
                "| {} | {} | {:.3e} | {} | {:.5} | {:.0} |",
                e.name(),
                r.num(&["disks"]).unwrap_or(f64::NAN),
                r.num(&["dt_s"]).unwrap_or(f64::NAN),
                r.num(&["steps"]).unwrap_or(f64::NAN),
                r.num(&["strain_at_break"]).unwrap_or(f64::NAN),
                r.info.wall_seconds
            );
        }
        body.push('\n');
        let mut fig4 =
            LinePlot::new("Fig. 4: bag tensile test", "strain", "tension T (N/m)").legend(LegendPosition::UpperLeft);
        for (e, r) in tensile.runs() {
            if let Some(t) = r.table("tensile.csv") {
                fig4 = fig4.series(engine_series(e, "T", 0, t.xy("strain", "tension_n_per_m")));
            }
        }
        body.push_str(&figs.save(&fig4, "fig4_tensile.png", 900, 600)?);
        body.push_str("Data: `tensile.csv` and `summary.json` in each run folder.\n\n");
    } else {
        body.push_str("Not run.\n\n");
    }

    // Interface friction.
    body.push_str("## Interface friction of bags (paper §3, Figs. 5–6)\n\n");
    if friction.any() {
        let mu_o = friction.value(|r| r.num(&["overlapping", "mu_eff"]));
        let mu_n = friction.value(|r| r.num(&["non_overlapping", "mu_eff"]));
        let r2 = friction.value(|r| Some(r.num(&["overlapping", "r2"])?.min(r.num(&["non_overlapping", "r2"])?)));
        let order =
            friction.value(|r| Some(r.num(&["non_overlapping", "mu_eff"])? - r.num(&["overlapping", "mu_eff"])?));
        let input = paper::BAG_INTERFACE_MU;
        let start = checks.len();
        checks.push(Check::new(
            "F1",
            "overlapping bag: mu_eff",
            format!("> {input}"),
            mu_o,
            4,
            format!("> {input}"),
            |v| v > input,
        ));
        checks.push(Check::new(
            "F2",
            "non-overlapping bag: mu_eff",
            format!("> {input}"),
            mu_n,
            4,
            format!("> {input}"),
            |v| v > input,
        ));
        checks.push(Check::new(
            "F3",
            "mu_eff(non-overlapping) - mu_eff(overlapping)",
            "> 0 (overlapping is smoother)",
            order,
            4,
            "> 0",
            |v| v > 0.0,
        ));
        checks.push(Check::new(
            "F4",
            "peak Fs linear in Fn: smaller R² of the two",
            "linear",
            r2,
            5,
            ">= 0.99",
            |v| v >= 0.99,
        ));
        let mut quantities = vec![mu_o, mu_n];
        for bag in ["overlapping", "non_overlapping"] {
            for k in 0..10 {
                quantities.push(friction.value(|r| r.summary.get(bag)?.get("fs_peak_n")?.as_array()?.get(k)?.as_f64()));
            }
        }
        finish_checks(&mut body, &mut checks, start, ("F5", "bag friction"), &friction, &quantities);
        body.push_str("\n| engine | Fn (N/m) | peak Fs overlapping | peak Fs non-overlapping | dt (s) | wall time (s) |\n|---|---|---|---|---|---|\n");
        let fs = |r: &Run, bag: &str| -> Vec<f64> {
            r.summary
                .get(bag)
                .and_then(|b| b.get("fs_peak_n"))
                .and_then(|a| a.as_array())
                .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default()
        };
        let fn_of = |r: &Run| -> Vec<f64> {
            r.summary
                .get("overlapping")
                .and_then(|b| b.get("fn_n"))
                .and_then(|a| a.as_array())
                .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default()
        };
        for (e, r) in friction.runs() {
            let _ = writeln!(
                body,
                "| {} | {} | {} | {} | {:.3e} | {:.0} |",
                e.name(),
                fmt_list(&fn_of(r), 0),
                fmt_list(&fs(r, "overlapping"), 3),
                fmt_list(&fs(r, "non_overlapping"), 3),
                r.num(&["overlapping", "dt_s"]).unwrap_or(f64::NAN),
                r.info.wall_seconds
            );
        }
        body.push('\n');
        let mut fig6 = LinePlot::new("Fig. 6: peak side thrust against normal force", "Fn (N/m)", "peak Fs (N/m)")
            .legend(LegendPosition::UpperLeft);
        for (e, r) in friction.runs() {
            let f = fn_of(r);
            for (k, bag) in ["overlapping", "non_overlapping"].into_iter().enumerate() {
                let pts: Vec<(f64, f64)> = f.iter().copied().zip(fs(r, bag)).collect();
                fig6 = fig6.series(engine_markers(e, bag, k, pts));
                if let Some(mu) = r.num(&[bag, "mu_eff"]) {
                    let fmax = f.iter().copied().fold(0.0, f64::max);
                    fig6 = fig6.series(engine_series(
                        e,
                        &format!("mu_eff = {mu:.3}"),
                        k,
                        vec![(0.0, 0.0), (fmax, mu * fmax)],
                    ));
                }
            }
        }
        body.push_str(&figs.save(&fig6, "fig6_friction.png", 900, 600)?);
        body.push_str("Data: `friction.csv`, `friction_curves.csv` and `summary.json` in each run folder.\n\n");
    } else {
        body.push_str("Not run.\n\n");
    }

    // Soilbag.
    body.push_str("## Soilbag biaxial compression (paper §4, Figs. 8–10)\n\n");
    if bag.any() {
        // The pressures of either run (a campaign may have run them apart, and one engine
        // may not have run them all yet); every value is looked up by its pressure.
        let mut confining: Vec<f64> = bag.runs().flat_map(|(_, r)| r.nums("confining_kpa")).collect();
        confining.sort_by(f64::total_cmp);
        confining.dedup();
        let at = |r: &Run, key: &str, p: f64| {
            let k = r.nums("confining_kpa").iter().position(|&x| x == p)?;
            r.nums(key).get(k).copied()
        };
        let start = checks.len();
        let mut quantities = Vec::new();
        for (k, &p) in confining.iter().enumerate() {
            let s1 = bag.value(|r| at(r, "sigma1_at_break_kpa", p));
            let theory = bag.runs().find_map(|(_, r)| at(r, "theory_failure_geometry_kpa", p)).unwrap_or(f64::NAN);
            checks.push(Check::new(
                &format!("B1.{}", k + 1),
                format!("sigma1 just before the first bond break, sigma2 = {p} kPa (kPa)"),
                format!("theory (c) {theory:.1}: soil phi there, B x H at the break"),
                s1,
                1,
                format!("within {:.0}% of theory (c)", 100.0 * SOILBAG_THEORY_TOLERANCE),
                |v| (v / theory - 1.0).abs() <= SOILBAG_THEORY_TOLERANCE,
            ));
            quantities.push(s1);
            quantities.push(bag.value(|r| at(r, "axial_strain_at_break", p)));
        }
        for (k, &p) in confining.iter().enumerate() {
            let gain = bag.value(|r| {
                let with = at(r, "sigma1_at_break_kpa", p)?;
                let t = Table::read(&r.dir.join(format!("nobag_{p}kpa.csv"))).ok()?;
                let without = t.column("sigma1_kpa").into_iter().fold(f64::NAN, f64::max);
                Some(with - without)
            });
            checks.push(Check::new(
                &format!("B2.{}", k + 1),
                format!("strength gained from the bag at {p} kPa (kPa; no-bag peak to 15% strain)"),
                "> 0",
                gain,
                1,
                "> 0",
                |v| v > 0.0,
            ));
        }
        // Over the pressures every run has, so that the engines are compared on the same set.
        let shared: Vec<f64> = confining
            .iter()
            .copied()
            .filter(|p| bag.runs().all(|(_, r)| r.nums("confining_kpa").contains(p)))
            .collect();
        let tmax = bag.value(|r| shared.iter().filter_map(|&p| at(r, "max_tension_n_per_m", p)).reduce(f64::max));
        let t0 = bag.runs().next().and_then(|(_, r)| r.num(&["tensile_strength_n_per_m"])).unwrap_or(f64::NAN);
        checks.push(Check::new(
            "B3",
            format!("largest bond tension at breakage, sigma2 = {} kPa (N/m)", fmt_list(&shared, 0)),
            format!("{t0}"),
            tmax,
            2,
            format!("within {:.0}%", 100.0 * BAG_TOLERANCE),
            |v| (v / t0 - 1.0).abs() <= BAG_TOLERANCE,
        ));
        let unbroken = bag.value(|r| {
            let b = r.summary.get("broke")?.as_array()?;
            Some(b.iter().filter(|x| x.as_bool() != Some(true)).count() as f64)
        });
        checks.push(Check::new(
            "B4",
            "pressures of the run at which the bag did not break",
            "0",
            unbroken,
            0,
            "= 0",
            |v| v == 0.0,
        ));
        let uniformity = bag.value(|r| {
            let p = confining.iter().min_by(|a, b| (*a - 50.0).abs().total_cmp(&(*b - 50.0).abs()))?;
            let t = r.table(&format!("tension_{p}kpa.csv"))?;
            let last = t.column_at(t.headers().len() - 1);
            let max = last.iter().copied().fold(f64::MIN, f64::max);
            let min = last.iter().copied().fold(f64::MAX, f64::min);
            Some(min / max)
        });
        checks.push(Check::new(
            "B5",
            "tension at breakage near 50 kPa: smallest / largest",
            "non-uniform (Fig. 10)",
            uniformity,
            3,
            "< 0.9",
            |v| v < 0.9,
        ));
        finish_checks(&mut body, &mut checks, start, ("B6", "soilbag"), &bag, &quantities);
        body.push_str("\n| engine | bag disks | soil disks | dt (s) | density scaling | measured sigma2 at the peak (kPa) | theory there (kPa) | strain at break | wall time (s) |\n|---|---|---|---|---|---|---|---|---|\n");
        for (e, r) in bag.runs() {
            let _ = writeln!(
                body,
                "| {} | {} | {} | {:.3e} | {} | {} | {} | {} | {:.0} |",
                e.name(),
                r.num(&["n_bag_particles"]).unwrap_or(f64::NAN),
                r.num(&["n_soil_particles"]).unwrap_or(f64::NAN),
                r.num(&["dt"]).unwrap_or(f64::NAN),
                r.summary.get("density_scaling").and_then(|v| v.as_bool()).unwrap_or(false),
                fmt_list(&r.nums("sigma2_at_break_kpa"), 1),
                fmt_list(&r.nums("theory_sigma1_at_measured_sigma2_kpa"), 1),
                fmt_list(&r.nums("axial_strain_at_break"), 3),
                r.info.wall_seconds
            );
        }
        body.push('\n');
        let p50 = confining.iter().copied().min_by(|a, b| (a - 50.0).abs().total_cmp(&(b - 50.0).abs()));
        if let Some(p) = p50 {
            let mut fig8 = LinePlot::new(format!("Fig. 8: soilbag at {p} kPa"), "axial strain", "stress (kPa)")
                .legend(LegendPosition::UpperLeft);
            let mut fig10 = LinePlot::new(
                format!("Fig. 10: tension around the bag at breakage, {p} kPa"),
                "position along the perimeter (m)",
                "T (N/m)",
            );
            let mut ymax: f64 = 0.0;
            for (e, r) in bag.runs() {
                if let Some(t) = r.table(&format!("soilbag_{p}kpa.csv")) {
                    ymax = t.column("sigma1_kpa").into_iter().fold(ymax, f64::max);
                    fig8 = fig8.series(engine_series(e, "sigma1", 0, t.xy("axial_strain", "sigma1_kpa")));
                    fig8 =
                        fig8.series(engine_series(e, "(sigma1 - sigma2)/2", 1, t.xy("axial_strain", "deviator_kpa")));
                }
                if let Some(t) = r.table(&format!("nobag_{p}kpa.csv")) {
                    fig8 = fig8.series(engine_series(e, "sigma1 without a bag", 2, t.xy("axial_strain", "sigma1_kpa")));
                }
                if let Some(t) = r.table(&format!("tension_{p}kpa.csv")) {
                    let x = t.column_at(0);
                    let last = t.headers().len() - 1;
                    let label = t.headers()[last].replace("tension_n_per_m_at_strain_", "strain ");
                    fig10 = fig10.series(engine_series(e, &label, 0, x.into_iter().zip(t.column_at(last)).collect()));
                }
            }
            // Head room for the legend above the curves.
            let fig8 = fig8.y_range(0.0, 1.6 * ymax.max(1.0));
            body.push_str(&figs.save(&fig8, "fig8_soilbag.png", 900, 600)?);
            body.push_str(&figs.save(&fig10, "fig10_tension.png", 1000, 500)?);
        }
        let mut fig9 = LinePlot::new(
            "Fig. 9: soilbag strength against confining pressure",
            "sigma2 (kPa)",
            "sigma1 at failure (kPa)",
        )
        .legend(LegendPosition::UpperLeft);
        let smax = confining.iter().copied().fold(0.0, f64::max) * 1.1;
        for (e, r) in bag.runs() {
            let pts: Vec<(f64, f64)> = r.nums("confining_kpa").into_iter().zip(r.nums("sigma1_at_break_kpa")).collect();
            let ci = if e == EngineKind::Reference { 0 } else { 1 };
            fig9 = fig9.series(engine_markers(e, "DEM at bag breakage", ci, pts));
        }
        let (b, h) = bag
            .runs()
            .next()
            .map(|(_, r)| (r.num(&["bag_b_m"]).unwrap_or(0.2), r.num(&["bag_h_m"]).unwrap_or(0.1)))
            .unwrap_or((0.2, 0.1));
        let theory_line = |phi: f64| -> Vec<(f64, f64)> {
            (0..=20)
                .map(|k| smax * k as f64 / 20.0)
                .map(|s2| (s2, theory::sigma1_at_failure(phi, s2 * 1e3, t0, b, h) / 1e3))
                .collect()
        };
        fig9 = fig9.series(
            Series::new(
                format!("theory, phi = {} deg (paper)", paper::PHI_DEG),
                theory_line(paper::PHI_DEG),
                SeriesStyle::Dashed,
            )
            .colour(Colour::Rgb(0, 0, 0)),
        );
        if let Some(phi) = soil.0[0].as_ref().and_then(|r| r.num(&["phi_deg"])) {
            fig9 = fig9.series(
                Series::new(
                    format!("theory, phi = {phi:.2} deg (measured, reference)"),
                    theory_line(phi),
                    SeriesStyle::Line,
                )
                .colour(Colour::Rgb(120, 120, 120)),
            );
        }
        body.push_str(&figs.save(&fig9, "fig9_strength.png", 900, 600)?);
        body.push_str("Data: `soilbag_<p>kpa.csv`, `nobag_<p>kpa.csv`, `tension_<p>kpa.csv` and `summary.json` in each run folder (the unbagged runs' own outputs in `no_bag/`).\n\n");
    } else {
        body.push_str("Not run.\n\n");
    }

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
    for (test, pair) in [
        (TestKind::SoilBiaxial, &soil),
        (TestKind::BagTensile, &tensile),
        (TestKind::BagFriction, &friction),
        (TestKind::Soilbag, &bag),
    ] {
        for (e, slot) in ENGINES.iter().zip(&pair.0) {
            match slot {
                Some(r) => {
                    let _ = writeln!(
                        md,
                        "| {} | {} | {}{} | {} | {:.0} | `{}/{}/{}` |",
                        test.name(),
                        e.name(),
                        r.info.commit,
                        if r.info.dirty { " (uncommitted changes)" } else { "" },
                        r.info.finished_utc,
                        r.info.wall_seconds,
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
    Ok(Report { path, checks, figures: figs.made })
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

    /// Writes a soilbag run of `engine` with only the summary fields B3 reads.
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
        let summary = serde_json::json!({
            "confining_kpa": confining,
            "max_tension_n_per_m": tension,
            "tensile_strength_n_per_m": 400.0,
            "sigma1_at_break_kpa": confining.iter().map(|p| 2.0 * p + 30.0).collect::<Vec<_>>(),
            "theory_sigma1_kpa": confining.iter().map(|p| 2.0 * p + 20.0).collect::<Vec<_>>(),
            "axial_strain_at_break": vec![0.1; confining.len()],
            "broke": vec![true; confining.len()],
            "phi_deg_used": 15.84,
        });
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
}
