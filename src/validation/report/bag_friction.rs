//! The interface friction test's section of the report: checks F1-F5, the run table, Fig. 6.

use std::fmt::Write as _;

use super::{engine_markers, engine_series, fmt_list, Check, Pair, Sections, FIGURE_SIZE};
use crate::error::Result;
use crate::lab::bag::BagSpacing;
use crate::lab::bag_friction::{FrictionBagSummary, FrictionSummary};
use crate::paper;
use crate::plot::LinePlot;

/// The bag types in the report's order, with their names in it.
const BAGS: [(BagSpacing, &str); 2] =
    [(BagSpacing::Overlapping, "overlapping"), (BagSpacing::NonOverlapping, "non_overlapping")];

/// How many peak forces per bag type the engine comparison takes, at most.
const COMPARED_FORCES: usize = 10;

/// Writes the section of `friction` into `out`.
pub(super) fn section(out: &mut Sections, friction: &Pair<FrictionSummary>) -> Result<()> {
    out.body.push_str("## Interface friction of bags (paper §3, Figs. 5–6)\n\n");
    if !friction.any() {
        out.body.push_str("Not run.\n\n");
        return Ok(());
    }
    let bag = |s: &FrictionSummary, b: BagSpacing| -> Option<FrictionBagSummary> { s.bag(b).cloned() };
    let over = |s: &FrictionSummary| bag(s, BagSpacing::Overlapping);
    let non = |s: &FrictionSummary| bag(s, BagSpacing::NonOverlapping);
    let mu_o = friction.value(|r| Some(over(&r.summary)?.mu_eff));
    let mu_n = friction.value(|r| Some(non(&r.summary)?.mu_eff));
    let r2 = friction.value(|r| Some(over(&r.summary)?.r2.min(non(&r.summary)?.r2)));
    let order = friction.value(|r| Some(non(&r.summary)?.mu_eff - over(&r.summary)?.mu_eff));
    let input = paper::BAG_INTERFACE_MU;
    let start = out.checks.len();
    out.checks.push(Check::new(
        "F1",
        "overlapping bag: mu_eff",
        format!("> {input}"),
        mu_o,
        4,
        format!("> {input}"),
        |v| v > input,
    ));
    out.checks.push(Check::new(
        "F2",
        "non-overlapping bag: mu_eff",
        format!("> {input}"),
        mu_n,
        4,
        format!("> {input}"),
        |v| v > input,
    ));
    out.checks.push(Check::new(
        "F3",
        "mu_eff(non-overlapping) - mu_eff(overlapping)",
        "> 0 (overlapping is smoother)",
        order,
        4,
        "> 0",
        |v| v > 0.0,
    ));
    out.checks.push(Check::new(
        "F4",
        "peak Fs linear in Fn: smaller R² of the two",
        "linear",
        r2,
        5,
        ">= 0.99",
        |v| v >= 0.99,
    ));
    let mut quantities = vec![mu_o, mu_n];
    for (b, _) in BAGS {
        for k in 0..COMPARED_FORCES {
            quantities.push(friction.value(|r| r.summary.bag(b)?.fs_peak_n.get(k).copied()));
        }
    }
    out.finish_checks(start, ("F5", "bag friction"), friction, &quantities);
    out.body.push_str("\n| engine | Fn (N/m) | peak Fs overlapping | peak Fs non-overlapping | dt (s) | wall time (s) |\n|---|---|---|---|---|---|\n");
    let fs = |s: &FrictionSummary, b: BagSpacing| s.bag(b).map(|x| x.fs_peak_n.clone()).unwrap_or_default();
    let fn_of = |s: &FrictionSummary| s.overlapping.as_ref().map(|x| x.fn_n.clone()).unwrap_or_default();
    for (e, r) in friction.runs() {
        let s = &r.summary;
        let _ = writeln!(
            out.body,
            "| {} | {} | {} | {} | {:.3e} | {:.0} |",
            e.name(),
            fmt_list(&fn_of(s), 0),
            fmt_list(&fs(s, BagSpacing::Overlapping), 3),
            fmt_list(&fs(s, BagSpacing::NonOverlapping), 3),
            s.overlapping.as_ref().and_then(|x| x.dt_s).unwrap_or(f64::NAN),
            r.info.wall_seconds
        );
    }
    out.body.push('\n');
    let mut fig6 = LinePlot::new("Fig. 6: peak side thrust against normal force", "Fn (N/m)", "peak Fs (N/m)");
    for (e, r) in friction.runs() {
        let f = fn_of(&r.summary);
        for (k, (b, name)) in BAGS.into_iter().enumerate() {
            let pts: Vec<(f64, f64)> = f.iter().copied().zip(fs(&r.summary, b)).collect();
            fig6 = fig6.series(engine_markers(e, name, k, pts));
            if let Some(mu) = r.summary.bag(b).map(|x| x.mu_eff) {
                let fmax = f.iter().copied().fold(0.0, f64::max);
                fig6 =
                    fig6.series(engine_series(e, &format!("mu_eff = {mu:.3}"), k, vec![(0.0, 0.0), (fmax, mu * fmax)]));
            }
        }
    }
    out.figure(&fig6, "fig6_friction.png", FIGURE_SIZE)?;
    out.body.push_str("Data: `friction.csv`, `friction_curves.csv` and `summary.json` in each run folder.\n\n");
    Ok(())
}
