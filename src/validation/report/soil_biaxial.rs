//! The soil biaxial test's section of the report: checks S1-S6, the run table, Figs. 1-3.

use std::fmt::Write as _;

use super::{engine_markers, engine_series, fmt_list, Check, Pair, Sections, FIGURE_SIZE, PHI_TOLERANCE_DEG};
use crate::engine::EngineKind;
use crate::error::Result;
use crate::lab::soil_biaxial::BiaxialSummary;
use crate::paper;
use crate::plot::{Colour, LinePlot, Series, SeriesStyle};

/// Writes the section of `soil` into `out`.
pub(super) fn section(out: &mut Sections, soil: &Pair<BiaxialSummary>) -> Result<()> {
    out.body.push_str("## Soil biaxial test (paper §2.1, Figs. 1–3)\n\n");
    if !soil.any() {
        out.body.push_str("Not run.\n\n");
        return Ok(());
    }
    let phi = soil.value(|r| Some(r.summary.phi_deg));
    let sin_phi = soil.value(|r| Some(r.summary.sin_phi));
    let r2 = soil.value(|r| Some(r.summary.fit_r2));
    let side = soil.value(|r| r.summary.side_stress_error.iter().copied().reduce(f64::max));
    let dilation = soil.value(|r| {
        let t = r.table("biaxial_50kpa.csv")?;
        t.column("volumetric_strain").last().copied()
    });
    let start = out.checks.len();
    out.checks.push(Check::new(
        "S1",
        "friction angle phi (deg)",
        format!("{}", paper::PHI_DEG),
        phi,
        2,
        format!("within {PHI_TOLERANCE_DEG}° of the paper"),
        |v| (v - paper::PHI_DEG).abs() <= PHI_TOLERANCE_DEG,
    ));
    out.checks.push(Check::new("S2", "sin phi", format!("{}", paper::SIN_PHI), sin_phi, 4, "(follows S1)", |_| true));
    out.checks.push(Check::new("S3", "s–t line through the origin, R²", "—", r2, 4, ">= 0.95", |v| v >= 0.95));
    out.checks.push(Check::new(
        "S4",
        "servo: largest side-stress error during compression",
        "—",
        side,
        4,
        "<= 0.02",
        |v| v <= 0.02,
    ));
    out.checks.push(Check::new(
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
        quantities.push(soil.value(|r| r.summary.peak_deviator_kpa.get(k).copied()));
        quantities.push(soil.value(|r| r.summary.final_deviator_kpa.get(k).copied()));
    }
    out.finish_checks(start, ("S6", "soil biaxial"), soil, &quantities);
    out.body.push_str("\n| engine | disks | porosity | dt (s) | sigma2 (kPa) | peak t (kPa) | residual t (kPa) | wall time (s) |\n|---|---|---|---|---|---|---|---|\n");
    for (e, r) in soil.runs() {
        let s = &r.summary;
        let _ = writeln!(
            out.body,
            "| {} | {} | {:.4} | {:.3e} | {} | {} | {} | {:.0} |",
            e.name(),
            s.n_particles,
            s.porosity,
            s.dt_s,
            fmt_list(&s.confining_kpa, 0),
            fmt_list(&s.peak_deviator_kpa, 2),
            fmt_list(&s.final_deviator_kpa, 2),
            r.info.wall_seconds
        );
    }
    out.body.push('\n');
    let mut fig1 =
        LinePlot::new("Fig. 1: deviatoric stress, soil biaxial test", "axial strain", "(sigma1 - sigma2)/2 (kPa)");
    let mut fig2 = LinePlot::new(
        "Fig. 2: volumetric strain at 50 kPa (compression +, dilation -)",
        "axial strain",
        "volumetric strain",
    );
    let mut fig3 = LinePlot::new("Fig. 3: s-t plot, residual strengths", "s (kPa)", "t (kPa)");
    let mut smax: f64 = 0.0;
    for (e, r) in soil.runs() {
        for (k, p) in r.summary.confining_kpa.iter().enumerate() {
            if let Some(t) = r.table(&format!("biaxial_{p}kpa.csv")) {
                fig1 = fig1.series(engine_series(e, &format!("{p} kPa"), k, t.xy("axial_strain", "deviator_kpa")));
                if *p == 50.0 {
                    fig2 = fig2.series(engine_series(e, "50 kPa", 0, t.xy("axial_strain", "volumetric_strain")));
                }
            }
        }
        let s = r.summary.final_mean_kpa.clone();
        let t = r.summary.final_deviator_kpa.clone();
        smax = smax.max(s.iter().copied().fold(0.0, f64::max) * 1.1);
        let ci = if e == EngineKind::Reference { 0 } else { 1 };
        fig3 = fig3.series(engine_markers(e, "residual strength", ci, s.into_iter().zip(t).collect()));
        let sp = r.summary.sin_phi;
        fig3 =
            fig3.series(engine_series(e, &format!("fit sin phi = {sp:.4}"), ci, vec![(0.0, 0.0), (smax, sp * smax)]));
    }
    fig3 = fig3.series(
        Series::new(
            format!("paper: sin phi = {}", paper::SIN_PHI),
            [(0.0, 0.0), (smax, paper::SIN_PHI * smax)],
            SeriesStyle::Dashed,
        )
        .colour(Colour::Rgb(0, 0, 0)),
    );
    out.figure(&fig1, "fig1_deviator.png", FIGURE_SIZE)?;
    out.figure(&fig2, "fig2_volumetric.png", FIGURE_SIZE)?;
    out.figure(&fig3, "fig3_s_t.png", FIGURE_SIZE)?;
    out.body.push_str("Data: `biaxial_<p>kpa.csv`, `grading.csv` and `summary.json` in each run folder.\n\n");
    Ok(())
}
