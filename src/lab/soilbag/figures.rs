//! The soilbag test's files: the curves and tensions as CSV, Fig. 8 (stresses against axial
//! strain), Fig. 9 (strength against the theory), Fig. 10 (tension around the bag), and
//! the merge of output folders run a few pressures at a time.

use std::path::Path;

use super::records::{SoilbagRecord, SoilbagResult, TensionSnapshot, BAG_ONLY_COLUMNS};
use super::summary::{read_soilbag_summary, SoilbagSummary};
use super::SoilPhi;
use crate::error::{Error, Result};
use crate::lab::theory;
use crate::output::{ensure_dir, write_csv, write_rows_without, write_summary};
use crate::paper;
use crate::plot::{Colour, LegendPosition, LinePlot, SegmentPlot, Series, SeriesStyle};

/// Size of the line figures (pixels).
const FIGURE_SIZE: (u32, u32) = (900, 650);
/// Size of the bag outline of Fig. 10 (pixels).
const OUTLINE_SIZE: (u32, u32) = (1000, 600);
/// Fig. 10 shows the tension at these fractions of the strain to the first break, and at it.
const FIG10_STAGES: [f64; 3] = [0.25, 0.5, 0.75];

/// Arc length of each bond midpoint along the bag, from the first bond (m).
fn arc_positions(s: &TensionSnapshot) -> Vec<f64> {
    let mut out = Vec::with_capacity(s.midpoints.len());
    let mut acc = 0.0;
    for (k, p) in s.midpoints.iter().enumerate() {
        if k > 0 {
            let q = s.midpoints[k - 1];
            acc += ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt();
        }
        out.push(acc);
    }
    out
}

/// Writes `summary.json`, the curves and tensions as CSV, and the plots (Fig. 8: sigma1 and
/// deviatoric stress against axial strain; Fig. 10: tension around the bag and the bag
/// outline coloured by tension; Fig. 9 with several pressures) into `dir`. `extra_phi` adds
/// a theory line with another friction angle (e.g. this project's measured one).
pub fn write_soilbag_outputs(
    r: &SoilbagResult,
    dir: &Path,
    extra_phi: Option<(f64, &str)>,
    contrast: Option<&SoilbagResult>,
) -> Result<()> {
    write_outputs(r, dir, extra_phi, contrast, true)
}

/// Writes the unbagged contrast `nobag` of a soilbag run into `dir` (the run's `no_bag/`):
/// `summary.json` and the figures. Its curves are not written again: they are the run's
/// `nobag_<p>kpa.csv`, beside the bagged specimen's, logged while it ran.
pub fn write_contrast_outputs(nobag: &SoilbagResult, dir: &Path) -> Result<()> {
    write_outputs(nobag, dir, None, None, false)
}

/// [`write_soilbag_outputs`], the curves too when `curves`.
fn write_outputs(
    r: &SoilbagResult,
    dir: &Path,
    extra_phi: Option<(f64, &str)>,
    contrast: Option<&SoilbagResult>,
    curves: bool,
) -> Result<()> {
    ensure_dir(dir)?;
    let summary = r.summary();
    write_summary(dir, &summary, r.config.engine.name())?;
    // Wider than the other figures: their legends stand beside the plot.
    let png = |p: &LinePlot, name: &str| -> Result<()> {
        let path = dir.join(name);
        p.save_png(&path, FIGURE_SIZE.0 * 4 / 3, FIGURE_SIZE.1).map_err(|e| Error::io(&path, e))
    };
    let eng = r.config.engine.name();
    let (what, tag) = if r.config.with_bag { ("soilbag", "bag") } else { ("the soil without a bag", "no bag") };
    for (k, c) in r.curves.iter().enumerate() {
        if curves {
            // The soil without its bag: its curve as its run logged it, without the bag's columns.
            let (name, omit): (_, &[&str]) =
                if r.config.with_bag { ("soilbag", &[]) } else { ("nobag", &BAG_ONLY_COLUMNS) };
            write_rows_without::<SoilbagRecord>(
                dir.join(format!("{name}_{}kpa.csv", c.confining_kpa)),
                &c.records,
                omit,
            )?;
        }
        let mut fig8 =
            LinePlot::new(format!("Fig. 8: {what} at {} kPa ({eng})", c.confining_kpa), "axial strain", "stress (kPa)")
                .line(format!("sigma1 ({tag})"), c.records.iter().map(|x| (x.axial_strain, x.sigma1_kpa)))
                .line(
                    format!("(sigma1 - sigma2)/2 ({tag})"),
                    c.records.iter().map(|x| (x.axial_strain, x.deviator_kpa)),
                );
        // The theory lines the run prints, (a) to (d), across the strains of the run.
        let last_strain = c.records.last().map_or(0.0, |x| x.axial_strain);
        if r.config.with_bag && c.broke {
            for (label, values) in [
                ("theory (a): paper phi", &summary.theory_sigma1_at_measured_sigma2_kpa),
                ("theory (b): soil test phi", &summary.theory_soil_phi_kpa),
                ("theory (c): (b), B x H at break", &summary.theory_failure_geometry_kpa),
                ("theory (d): (c), measured T", &summary.theory_measured_tension_kpa),
            ] {
                if let Some(&v) = values.get(k).filter(|v| v.is_finite()) {
                    fig8 = fig8.dashed(label, [(0.0, v), (last_strain, v)]);
                }
            }
        }
        if let Some(nb) = contrast.and_then(|n| n.curves.iter().find(|x| x.confining_kpa == c.confining_kpa)) {
            fig8 = fig8.dashed("sigma1 (no bag)", nb.records.iter().map(|x| (x.axial_strain, x.sigma1_kpa)));
        }
        if c.broke {
            fig8 = fig8.markers("strength at the first bond break", [(c.axial_strain_at_break, c.sigma1_at_break_kpa)]);
        }
        fig8 = fig8.legend(LegendPosition::Right);
        png(&fig8, &format!("fig8_soilbag_{}kpa.png", c.confining_kpa))?;
        if c.snapshots.is_empty() || c.snapshots[0].tension.is_empty() {
            continue;
        }
        let last = c.snapshots.last().unwrap();
        let stages: Vec<&TensionSnapshot> = FIG10_STAGES
            .iter()
            .filter_map(|f| {
                c.snapshots.iter().min_by(|a, b| {
                    (a.axial_strain - f * last.axial_strain)
                        .abs()
                        .total_cmp(&(b.axial_strain - f * last.axial_strain).abs())
                })
            })
            .chain(std::iter::once(last))
            .collect();
        let pos = arc_positions(&c.snapshots[0]);
        let mut cols: Vec<String> = vec!["position_m".into()];
        cols.extend(stages.iter().map(|s| format!("tension_n_per_m_at_strain_{:.3}", s.axial_strain)));
        let colrefs: Vec<&str> = cols.iter().map(|s| s.as_str()).collect();
        let rows: Vec<Vec<f64>> = (0..pos.len())
            .map(|k| std::iter::once(pos[k]).chain(stages.iter().map(|s| s.tension[k])).collect())
            .collect();
        write_csv(dir.join(format!("tension_{}kpa.csv", c.confining_kpa)), &colrefs, &rows)?;
        let mut fig10 = LinePlot::new(
            format!("Fig. 10: tension around the bag at {} kPa ({eng})", c.confining_kpa),
            "position along the bag from the bottom middle, anticlockwise (m)",
            "tension (N/m)",
        );
        for s in &stages {
            fig10 = fig10.line(
                format!("axial strain {:.3}", s.axial_strain),
                pos.iter().cloned().zip(s.tension.iter().cloned()),
            );
        }
        fig10 = fig10.dashed(
            "tensile strength",
            [(0.0, r.config.bond.tensile_strength), (*pos.last().unwrap(), r.config.bond.tensile_strength)],
        );
        fig10 = fig10.legend(LegendPosition::Right);
        png(&fig10, &format!("fig10_tension_{}kpa.png", c.confining_kpa))?;
        let n = last.midpoints.len();
        let outline = SegmentPlot::new(
            format!("Bag tension at the first break, {} kPa, strain {:.3} ({eng})", c.confining_kpa, last.axial_strain),
            "tension (N/m)",
        )
        .value_range(0.0, r.config.bond.tensile_strength)
        .segments((0..n).map(|k| (last.midpoints[k], last.midpoints[(k + 1) % n], last.tension[k])));
        let path = dir.join(format!("fig10_outline_{}kpa.png", c.confining_kpa));
        outline.save_png(&path, OUTLINE_SIZE.0, OUTLINE_SIZE.1).map_err(|e| Error::io(&path, e))?;
    }
    if r.curves.len() > 1 {
        draw_fig9(&r.summary(), dir, extra_phi)?;
    }
    Ok(())
}

/// Fig. 9 from a summary: the DEM strength at each pressure (the seeds' mean, with bars of
/// one standard deviation where several seeds ran) against the theory: line (a) over the
/// whole range, (c) and (d) at the pressures run (see [`SoilbagSummary`]); the unbagged
/// specimens' peak where `dir/no_bag/summary.json` exists; `extra_phi` adds line (a) with
/// another friction angle. Saved as `dir/fig9_strength.png`.
pub fn draw_fig9(s: &SoilbagSummary, dir: &Path, extra_phi: Option<(f64, &str)>) -> Result<()> {
    let t = if s.with_bag { s.tensile_strength_n_per_m } else { 0.0 };
    let smax = s.confining_kpa.iter().copied().fold(0.0, f64::max) * 1.1;
    let line = |phi: f64| {
        (0..=20)
            .map(move |k| k as f64 * smax / 20.0)
            .map(move |p| (p, theory::sigma1_at_failure(phi, p * 1e3, t, s.bag_b_m, s.bag_h_m) / 1e3))
    };
    let at = |v: &[f64]| s.sigma2_at_break_kpa.iter().copied().zip(v.iter().copied()).collect::<Vec<_>>();
    let several = s.seeds.iter().map(|x| x.len()).max().unwrap_or(1) > 1;
    // Without a bag nothing breaks: the soil's strength is its peak.
    let (title, label, dem_points) = match (s.with_bag, several) {
        (false, _) => ("the soil without a bag", "DEM without the bag: peak sigma1", &s.sigma1_peak_kpa),
        (true, true) => (
            "soilbag strength",
            "DEM: sigma1 just before the first bond break, seeds' mean and sd",
            &s.sigma1_at_break_kpa,
        ),
        (true, false) => ("soilbag strength", "DEM: sigma1 just before the first bond break", &s.sigma1_at_break_kpa),
    };
    let dem = Colour::Rgb(0, 0, 0);
    let mut fig9 = LinePlot::new(
        format!("Fig. 9: {title} against theory ({})", s.engine),
        "sigma2 (kPa)",
        "sigma1 at failure (kPa)",
    )
    .series(Series::new(label, at(dem_points), SeriesStyle::Markers).colour(dem));
    for (k, &sd) in s.sigma1_at_break_std_kpa.iter().enumerate().filter(|(_, &sd)| sd > 0.0) {
        let (x, y) = (s.sigma2_at_break_kpa[k], s.sigma1_at_break_kpa[k]);
        fig9 = fig9.series(Series::new("", [(x, y - sd), (x, y + sd)], SeriesStyle::Line).colour(dem));
    }
    if let Ok(nb) = super::read_soilbag_summary(&dir.join("no_bag")) {
        let pts: Vec<(f64, f64)> =
            nb.sigma2_at_break_kpa.iter().copied().zip(nb.sigma1_peak_kpa.iter().copied()).collect();
        fig9 = fig9.markers("DEM without the bag: peak sigma1", pts);
    }
    fig9 = fig9
        .line(format!("(a) Matsuoka-Liu, paper phi = {} deg, B x H as built", paper::PHI_DEG), line(paper::PHI_DEG));
    if let Some((phi, label)) = extra_phi {
        fig9 = fig9.dashed(format!("(a) with {label} phi = {phi:.2} deg"), line(phi));
    }
    if s.with_bag {
        fig9 = fig9
            .line(
                format!("(c) soil test's phi ({}), B x H at the first break", s.phi_source),
                at(&s.theory_failure_geometry_kpa),
            )
            .line("(d) as (c), measured mean tension for T", at(&s.theory_measured_tension_kpa));
    }
    let path = dir.join("fig9_strength.png");
    // Beside the plot: the points and lines run corner to corner.
    fig9.legend(LegendPosition::Right)
        .save_png(&path, FIGURE_SIZE.0 * 3 / 2, FIGURE_SIZE.1)
        .map_err(|e| Error::io(&path, e))
}

/// Whether `name` is a file of pressure `p` (kPa) in a soilbag output folder: every curve,
/// tension table and figure of one pressure is named `..._<p>kpa.csv`, `..._<p>kpa.png` or
/// `..._<p>kpa.svg`.
fn of_pressure(name: &str, p: f64) -> bool {
    let tag = format!("_{p}kpa");
    [".csv", ".png", ".svg"].iter().any(|ext| name.strip_suffix(ext).is_some_and(|stem| stem.ends_with(&tag)))
}

/// Merges soilbag output folders of one configuration at different pressures (e.g. a
/// campaign run one pressure at a time) into `dest`, which may be one of them: the files of
/// each pressure are copied, `summary.json` and Fig. 9 are made for all the pressures, and
/// the unbagged contrasts in `no_bag/` are merged the same way when every part has them.
/// With `soil_phi` (a soil test's angles per pressure), the theory lines (b)-(d) are
/// recomputed with them from the runs' measured fields; empty keeps the parts' own lines.
pub fn merge_soilbag_outputs(
    parts: &[&Path],
    dest: &Path,
    extra_phi: Option<(f64, &str)>,
    soil_phi: &[SoilPhi],
) -> Result<SoilbagSummary> {
    // The merge's provenance taken before it copies anything (into tracked files, maybe).
    crate::output::provenance::mark_start();
    let named =
        parts.iter().map(|d| Ok((d.display().to_string(), read_soilbag_summary(d)?))).collect::<Result<Vec<_>>>()?;
    let mut merged = SoilbagSummary::merge(&named)?;
    if !soil_phi.is_empty() {
        merged.apply_soil_phi(soil_phi);
    }
    ensure_dir(dest)?;
    let dest_canon = dest.canonicalize().map_err(|e| Error::io(dest, e))?;
    for (dir, (_, s)) in parts.iter().zip(&named) {
        if dir.canonicalize().map_err(|e| Error::io(dir, e))? == dest_canon {
            continue;
        }
        for entry in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
            let src = entry.map_err(|e| Error::io(dir, e))?.path();
            let name = src.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            if src.is_file() && s.confining_kpa.iter().any(|&p| of_pressure(name, p)) {
                std::fs::copy(&src, dest.join(name)).map_err(|e| Error::io(&src, e))?;
            }
        }
    }
    let contrasts: Vec<std::path::PathBuf> = parts.iter().map(|d| d.join("no_bag")).collect();
    if contrasts.iter().all(|d| d.join("summary.json").exists()) {
        let refs: Vec<&Path> = contrasts.iter().map(|d| d.as_path()).collect();
        merge_soilbag_outputs(&refs, &dest.join("no_bag"), None, soil_phi)?;
    }
    if merged.confining_kpa.len() > 1 {
        draw_fig9(&merged, dest, extra_phi)?;
    }
    write_summary(dest, &merged, &merged.engine)?;
    Ok(merged)
}
