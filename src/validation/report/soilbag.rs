//! The soilbag test's section of the report: checks B1-B6, the run table, Figs. 8-10.

use std::fmt::Write as _;
use std::path::Path;

use super::{engine_markers, engine_series, fmt_list, Check, Pair, Run, Sections, FIGURE_SIZE};
use super::{BAG_TOLERANCE, SOILBAG_THEORY_TOLERANCE};
use crate::engine::EngineKind;
use crate::error::{Error, Result};
use crate::lab::soilbag::SoilbagSummary;
use crate::lab::theory;
use crate::output::CsvTable;
use crate::paper;
use crate::plot::{Colour, LinePlot, Series, SeriesStyle};

/// Fields of today's summary that the runs of the committed paper campaign (written before
/// the theory lines (b)-(d), the records at the break and the fingerprint) do not have. The
/// report reads them as empty (their checks show NaN); every other field must be there.
const FIELDS_OF_LATER_RUNS: [(&str, LaterDefault); 19] = [
    ("sigma1_peak_kpa", LaterDefault::List),
    ("theory_soil_phi_kpa", LaterDefault::List),
    ("theory_failure_geometry_kpa", LaterDefault::List),
    ("theory_measured_tension_kpa", LaterDefault::List),
    ("theory_peak_phi_kpa", LaterDefault::List),
    ("phi_deg_per_pressure", LaterDefault::List),
    ("peak_phi_deg_per_pressure", LaterDefault::List),
    ("phi_source", LaterDefault::Text),
    ("sigma2_max_deviation", LaterDefault::List),
    ("bag_b_at_break_m", LaterDefault::List),
    ("bag_h_at_break_m", LaterDefault::List),
    ("mean_tension_at_break_n_per_m", LaterDefault::List),
    ("mobilised_k_at_break", LaterDefault::List),
    ("unbalanced_force_ratio_at_break", LaterDefault::List),
    ("porosity_in_bag", LaterDefault::List),
    ("mean_tension_after_consolidation_n_per_m", LaterDefault::List),
    ("grains_left_out", LaterDefault::List),
    ("strength_window", LaterDefault::Zero),
    ("config_fingerprint", LaterDefault::Text),
];

/// What a field of [`FIELDS_OF_LATER_RUNS`] reads as when it is absent.
#[derive(Copy, Clone)]
enum LaterDefault {
    /// `[]`.
    List,
    /// `""`.
    Text,
    /// `0`.
    Zero,
}

/// Reads `dir/summary.json` as a [`SoilbagSummary`], the fields of later runs empty if absent.
pub(super) fn read_summary(dir: &Path) -> Result<SoilbagSummary> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let mut v: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::io(&path, e))?;
    if let Some(fields) = v.as_object_mut() {
        for (key, default) in FIELDS_OF_LATER_RUNS {
            fields.entry(key).or_insert_with(|| match default {
                LaterDefault::List => serde_json::Value::Array(Vec::new()),
                LaterDefault::Text => serde_json::Value::String(String::new()),
                LaterDefault::Zero => serde_json::json!(0.0),
            });
        }
    }
    serde_json::from_value(v).map_err(|e| Error::io(&path, e))
}

/// The value of the list `field` of `r` at pressure `p`.
fn at(r: &Run<SoilbagSummary>, field: impl Fn(&SoilbagSummary) -> &[f64], p: f64) -> Option<f64> {
    let k = r.summary.confining_kpa.iter().position(|&x| x == p)?;
    field(&r.summary).get(k).copied()
}

/// sigma1 at the first break of the first seed of `r` at pressure `p`, with that seed: the
/// run every other per-pressure field of a summary is from, so the one two engines compare
/// like for like (a campaign may hold more seeds on one engine than on the other, and its
/// `sigma1_at_break_kpa` is their mean).
fn first_seed_s1(s: &SoilbagSummary, p: f64) -> Option<(u64, f64)> {
    let k = s.confining_kpa.iter().position(|&x| x == p)?;
    match (s.seeds.get(k), s.sigma1_at_break_per_seed_kpa.get(k)) {
        (Some(seeds), Some(s1)) => Some((*seeds.first()?, *s1.first()?)),
        // A summary without seeds is of one run, its seed not recorded.
        _ => Some((0, *s.sigma1_at_break_kpa.get(k)?)),
    }
}

/// The pressure of `ps` nearest 50 kPa, the paper's pressure of Figs. 8 and 10.
fn nearest_50(ps: &[f64]) -> Option<f64> {
    ps.iter().copied().min_by(|a, b| (a - 50.0).abs().total_cmp(&(b - 50.0).abs()))
}

/// Writes the section of `bag` into `out`; `soil_phi` is the reference engine's measured
/// friction angle for Fig. 9's second theory line.
pub(super) fn section(out: &mut Sections, bag: &Pair<SoilbagSummary>, soil_phi: Option<f64>) -> Result<()> {
    out.body.push_str("## Soilbag biaxial compression (paper §4, Figs. 8–10)\n\n");
    if !bag.any() {
        out.body.push_str("Not run.\n\n");
        return Ok(());
    }
    // The pressures of either run (a campaign may have run them apart, and one engine
    // may not have run them all yet); every value is looked up by its pressure.
    let mut confining: Vec<f64> = bag.runs().flat_map(|(_, r)| r.summary.confining_kpa.clone()).collect();
    confining.sort_by(f64::total_cmp);
    confining.dedup();
    let start = out.checks.len();
    let mut quantities = Vec::new();
    for (k, &p) in confining.iter().enumerate() {
        let s1 = bag.value(|r| at(r, |s| &s.sigma1_at_break_kpa, p));
        let theory = bag.runs().find_map(|(_, r)| at(r, |s| &s.theory_failure_geometry_kpa, p)).unwrap_or(f64::NAN);
        out.checks.push(Check::new(
            &format!("B1.{}", k + 1),
            format!("sigma1 just before the first bond break, sigma2 = {p} kPa (kPa)"),
            format!("theory (c) {theory:.1}: soil phi there, B x H at the break"),
            s1,
            1,
            format!("within {:.0}% of theory (c)", 100.0 * SOILBAG_THEORY_TOLERANCE),
            |v| (v / theory - 1.0).abs() <= SOILBAG_THEORY_TOLERANCE,
        ));
        // The engines compare the same seed's run: the first one of each (whose run every
        // other per-pressure field is from, the strain too), if it is the same.
        let firsts = bag.value(|r| first_seed_s1(&r.summary, p).map(|f| f.0 as f64));
        let same_seed = firsts[0].is_none() || firsts[1].is_none() || firsts[0] == firsts[1];
        quantities.push(bag.value(|r| first_seed_s1(&r.summary, p).map(|f| f.1).filter(|_| same_seed)));
        quantities.push(bag.value(|r| at(r, |s| &s.axial_strain_at_break, p).filter(|_| same_seed)));
    }
    for (k, &p) in confining.iter().enumerate() {
        let gain = bag.value(|r| {
            let with = at(r, |s| &s.sigma1_at_break_kpa, p)?;
            let t = CsvTable::read(&r.dir.join(format!("nobag_{p}kpa.csv"))).ok()?;
            let without = t.column("sigma1_kpa").into_iter().fold(f64::NAN, f64::max);
            Some(with - without)
        });
        out.checks.push(Check::new(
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
    let shared: Vec<f64> =
        confining.iter().copied().filter(|p| bag.runs().all(|(_, r)| r.summary.confining_kpa.contains(p))).collect();
    let tmax = bag.value(|r| shared.iter().filter_map(|&p| at(r, |s| &s.max_tension_n_per_m, p)).reduce(f64::max));
    let t0 = bag.first().map_or(f64::NAN, |s| s.tensile_strength_n_per_m);
    out.checks.push(Check::new(
        "B3",
        format!("largest bond tension at breakage, sigma2 = {} kPa (N/m)", fmt_list(&shared, 0)),
        format!("{t0}"),
        tmax,
        2,
        format!("within {:.0}%", 100.0 * BAG_TOLERANCE),
        |v| (v / t0 - 1.0).abs() <= BAG_TOLERANCE,
    ));
    let unbroken = bag.value(|r| Some(r.summary.broke.iter().filter(|&&b| !b).count() as f64));
    out.checks.push(Check::new(
        "B4",
        "pressures of the run at which the bag did not break",
        "0",
        unbroken,
        0,
        "= 0",
        |v| v == 0.0,
    ));
    let uniformity = bag.value(|r| {
        let p = nearest_50(&confining)?;
        let t = r.table(&format!("tension_{p}kpa.csv"))?;
        let last = t.column_at(t.headers().len() - 1);
        let max = last.iter().copied().fold(f64::MIN, f64::max);
        let min = last.iter().copied().fold(f64::MAX, f64::min);
        Some(min / max)
    });
    out.checks.push(Check::new(
        "B5",
        "tension at breakage near 50 kPa: smallest / largest",
        "non-uniform (Fig. 10)",
        uniformity,
        3,
        "< 0.9",
        |v| v < 0.9,
    ));
    out.finish_checks(start, ("B6", "soilbag"), bag, &quantities);
    out.body.push_str("\n| engine | bag disks | soil disks | dt (s) | density scaling | measured sigma2 at the peak (kPa) | theory there (kPa) | strain at break | wall time (s) |\n|---|---|---|---|---|---|---|---|---|\n");
    for (e, r) in bag.runs() {
        let s = &r.summary;
        let _ = writeln!(
            out.body,
            "| {} | {} | {} | {:.3e} | {} | {} | {} | {} | {:.0} |",
            e.name(),
            s.n_bag_particles,
            s.n_soil_particles,
            s.dt_s,
            s.density_scaling,
            fmt_list(&s.sigma2_at_break_kpa, 1),
            fmt_list(&s.theory_sigma1_at_measured_sigma2_kpa, 1),
            fmt_list(&s.axial_strain_at_break, 3),
            r.info.wall_seconds
        );
    }
    out.body.push('\n');
    if let Some(p) = nearest_50(&confining) {
        let mut fig8 = LinePlot::new(format!("Fig. 8: soilbag at {p} kPa"), "axial strain", "stress (kPa)");
        let mut fig10 = LinePlot::new(
            format!("Fig. 10: tension around the bag at breakage, {p} kPa"),
            "position along the perimeter (m)",
            "T (N/m)",
        );
        for (e, r) in bag.runs() {
            if let Some(t) = r.table(&format!("soilbag_{p}kpa.csv")) {
                fig8 = fig8.series(engine_series(e, "sigma1", 0, t.xy("axial_strain", "sigma1_kpa")));
                fig8 = fig8.series(engine_series(e, "(sigma1 - sigma2)/2", 1, t.xy("axial_strain", "deviator_kpa")));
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
        out.figure(&fig8, "fig8_soilbag.png", FIGURE_SIZE)?;
        out.figure(&fig10, "fig10_tension.png", FIG10_SIZE)?;
    }
    let mut fig9 =
        LinePlot::new("Fig. 9: soilbag strength against confining pressure", "sigma2 (kPa)", "sigma1 at failure (kPa)");
    let smax = confining.iter().copied().fold(0.0, f64::max) * 1.1;
    for (e, r) in bag.runs() {
        let s = &r.summary;
        let pts: Vec<(f64, f64)> = s.confining_kpa.iter().copied().zip(s.sigma1_at_break_kpa.iter().copied()).collect();
        let ci = if e == EngineKind::Reference { 0 } else { 1 };
        fig9 = fig9.series(engine_markers(e, "DEM at bag breakage", ci, pts));
    }
    let (b, h) = bag.first().map_or((0.2, 0.1), |s| (s.bag_b_m, s.bag_h_m));
    let theory_line = |phi: f64| -> Vec<(f64, f64)> {
        (0..=FIG9_THEORY_POINTS)
            .map(|k| smax * k as f64 / FIG9_THEORY_POINTS as f64)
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
    if let Some(phi) = soil_phi {
        fig9 = fig9.series(
            Series::new(
                format!("theory, phi = {phi:.2} deg (measured, reference)"),
                theory_line(phi),
                SeriesStyle::Line,
            )
            .colour(Colour::Rgb(120, 120, 120)),
        );
    }
    out.figure(&fig9, "fig9_strength.png", FIGURE_SIZE)?;
    out.body.push_str("Data: `soilbag_<p>kpa.csv`, `nobag_<p>kpa.csv`, `tension_<p>kpa.csv` and `summary.json` in each run folder (the unbagged runs' own outputs in `no_bag/`).\n\n");
    Ok(())
}

/// Fig. 10 is wider than the others: the perimeter is long.
const FIG10_SIZE: (u32, u32) = (1333, 500);
/// Segments of each theory line of Fig. 9.
const FIG9_THEORY_POINTS: usize = 20;

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed paper campaign: the reference engine's summary holds seeds 1-3 and
    /// gives their mean, the Rapier engine's seed 1 alone; B6 must compare seed 1 with seed 1.
    #[test]
    fn the_engines_are_compared_on_their_first_seed_not_on_a_mean() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/paper/soilbag");
        let (reference, rapier) =
            (read_summary(&root.join("reference")).unwrap(), read_summary(&root.join("rapier")).unwrap());
        for &p in &reference.confining_kpa {
            let (a, b) = (first_seed_s1(&reference, p).unwrap(), first_seed_s1(&rapier, p).unwrap());
            assert_eq!((a.0, b.0), (1, 1), "{p} kPa");
            assert_eq!(a.1, b.1, "{p} kPa: seed 1 on both engines");
            let k = reference.confining_kpa.iter().position(|&x| x == p).unwrap();
            assert_ne!(a.1, reference.sigma1_at_break_kpa[k], "{p} kPa: the mean is not seed 1's");
        }
    }
}
