//! The bag tensile test's section of the report: checks T1-T5, the run table, Fig. 4.

use std::fmt::Write as _;

use super::{engine_series, Check, Pair, Sections, BAG_TOLERANCE, FIGURE_SIZE};
use crate::error::Result;
use crate::lab::bag_tensile::TensileSummary;
use crate::plot::LinePlot;

/// Writes the section of `tensile` into `out`.
pub(super) fn section(out: &mut Sections, tensile: &Pair<TensileSummary>) -> Result<()> {
    out.body.push_str("## Bag tensile test (paper §2.2, Fig. 4)\n\n");
    if !tensile.any() {
        out.body.push_str("Not run.\n\n");
        return Ok(());
    }
    let stiffness = tensile.value(|r| Some(r.summary.stiffness_n_per_m));
    let k0 = tensile.first().map_or(f64::NAN, |s| s.analytic_stiffness_n_per_m);
    let strength = tensile.value(|r| Some(r.summary.strength_n_per_m));
    let t0 = tensile.first().map_or(crate::paper::BAG_TENSILE_STRENGTH, |s| s.bond_tensile_strength_n_per_m);
    let r2 = tensile.value(|r| Some(r.summary.linearity_r2));
    let premature = tensile.value(|r| Some(f64::from(u8::from(r.summary.premature_break))));
    let start = out.checks.len();
    out.checks.push(Check::new(
        "T1",
        "strip stiffness (N/m)",
        format!("kn x spacing = {k0:.1}"),
        stiffness,
        3,
        format!("within {:.0}%", 100.0 * BAG_TOLERANCE),
        |v| (v / k0 - 1.0).abs() <= BAG_TOLERANCE,
    ));
    out.checks.push(Check::new(
        "T2",
        "tensile strength (N/m)",
        format!("{t0}"),
        strength,
        3,
        format!("within {:.0}%", 100.0 * BAG_TOLERANCE),
        |v| (v / t0 - 1.0).abs() <= BAG_TOLERANCE,
    ));
    out.checks.push(Check::new("T3", "linearity up to 90% of the strength, R²", "linear", r2, 6, ">= 0.999", |v| {
        v >= 0.999
    }));
    out.checks.push(Check::new(
        "T4",
        "premature break (1 = a bond broke below 99% of the strength)",
        "0",
        premature,
        0,
        "= 0",
        |v| v == 0.0,
    ));
    let strain = tensile.value(|r| Some(r.summary.strain_at_break));
    out.finish_checks(start, ("T5", "bag tensile"), tensile, &[stiffness, strength, strain]);
    out.body.push_str(
        "\n| engine | disks | dt (s) | steps | strain at break | wall time (s) |\n|---|---|---|---|---|---|\n",
    );
    for (e, r) in tensile.runs() {
        let s = &r.summary;
        let _ = writeln!(
            out.body,
            "| {} | {} | {:.3e} | {} | {:.5} | {:.0} |",
            e.name(),
            s.disks,
            s.dt_s,
            s.steps,
            s.strain_at_break,
            r.info.wall_seconds
        );
    }
    out.body.push('\n');
    let mut fig4 = LinePlot::new("Fig. 4: bag tensile test", "strain", "tension T (N/m)");
    for (e, r) in tensile.runs() {
        if let Some(t) = r.table("tensile.csv") {
            fig4 = fig4.series(engine_series(e, "T", 0, t.xy("strain", "tension_n_per_m")));
        }
    }
    out.figure(&fig4, "fig4_tensile.png", FIGURE_SIZE)?;
    out.body.push_str("Data: `tensile.csv` and `summary.json` in each run folder.\n\n");
    Ok(())
}
