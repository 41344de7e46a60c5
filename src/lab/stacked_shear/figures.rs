//! The stacked-shear test's CSV files and figures: `shear.csv` (one row per shear),
//! `shear_<bag>_<sigma>kpa.csv` (each shear's records), `shear_curves.png` (`tau / sigma_v`
//! against travel), `shear_envelope.png` (peak `tau` against `sigma_v` with the fitted
//! envelopes and the interface's own `mu`), and `summary.json`.

use std::path::Path;

use serde::Serialize;

use super::result::{case_name, mean_of, ShearCurve, ShearRecord, StackedShearResult};
use crate::error::{Error, Result};
use crate::lab::sweep::{SweepCurves, SweepPoint};
use crate::output::{ensure_dir, write_csv, write_rows};
use crate::plot::{Colour, LegendPosition, LinePlot, Series, SeriesStyle};

/// Size of the figures (pixels): a third wider than the plot, for the legend beside it.
const FIGURE_SIZE: (u32, u32) = (1300, 700);

/// One row of `shear.csv`.
#[derive(Clone, Debug, Default, Serialize)]
struct ShearRow {
    bag_type: String,
    sigma_v_kpa: f64,
    peak_tau_over_sigma: f64,
    peak_tau_kpa: f64,
    peak_sigma_v_kpa: f64,
    displacement_at_peak_m: f64,
    mean_tau_over_sigma: f64,
    residual_tau_over_sigma: f64,
    residual_energy_corrected: f64,
    settlement_m: f64,
    loaded_mean_tension_n_per_m: f64,
    final_upper_dx_m: f64,
    final_upper_dy_m: f64,
    final_rotation_deg: f64,
    bonds_broken: usize,
    burst_while_loaded: bool,
    /// The travel (m) at which a bag's skin tore, NaN where the skins held.
    torn_at_travel_m: f64,
    disks: usize,
    loading_steps: u64,
    shear_steps: u64,
    wall_seconds: f64,
}

/// The columns of each shear's records.
const RECORD_COLUMNS: [&str; 19] = [
    "step",
    "shear_displacement_m",
    "tau_kpa",
    "sigma_v_kpa",
    "tau_over_sigma",
    "upper_dx_m",
    "upper_dy_m",
    "upper_rotation_deg",
    "top_dy_m",
    "bonds_broken",
    "upper_top_dx_m",
    "upper_bottom_dx_m",
    "lower_top_dx_m",
    "interface_sliding_share",
    "interface_friction_part",
    "interface_normal_part",
    "upper_soil_phi_deg",
    "lower_soil_phi_deg",
    "interface_width_m",
];

/// Writes the records of one shear as `shear_<bag>_<sigma>kpa.csv` into `dir` (made if
/// missing); none for a stack that burst while loaded (it has no records: `shear.csv` says
/// so).
pub fn write_curve(c: &ShearCurve, dir: &Path) -> Result<()> {
    write_curve_named(c, &case_name(c.bag, c.sigma_v_target_kpa), dir)
}

/// [`write_curve`] as `shear_<case>.csv`.
pub fn write_curve_named(c: &ShearCurve, case: &str, dir: &Path) -> Result<()> {
    if c.burst.is_some() {
        return Ok(());
    }
    let table: Vec<Vec<f64>> = c
        .records
        .iter()
        .map(|q| {
            vec![
                q.step as f64,
                q.shear_displacement_m,
                q.tau_kpa,
                q.sigma_v_kpa,
                q.tau_over_sigma,
                q.upper_dx_m,
                q.upper_dy_m,
                q.upper_rotation_deg,
                q.top_dy_m,
                q.bonds_broken as f64,
                q.upper_top_dx_m,
                q.upper_bottom_dx_m,
                q.lower_top_dx_m,
                q.interface_sliding_share,
                q.interface_friction_part,
                q.interface_normal_part,
                q.upper_soil_phi_deg,
                q.lower_soil_phi_deg,
                q.interface_width_m,
            ]
        })
        .collect();
    let dir = ensure_dir(dir)?;
    write_csv(dir.join(format!("shear_{case}.csv")), &RECORD_COLUMNS, &table)
}

/// Writes `shear.csv`, the figures and `summary.json` of `r` into `dir` (each shear's
/// records are written by [`super::run_stacked`] as it ends, [`write_curve`]).
pub fn write_stacked_outputs(r: &StackedShearResult, dir: impl AsRef<Path>) -> Result<()> {
    let dir = ensure_dir(dir)?;
    let rows: Vec<ShearRow> = r
        .curves
        .iter()
        .map(|c| {
            let last = |f: fn(&ShearRecord) -> f64| c.records.last().map_or(f64::NAN, f);
            ShearRow {
                bag_type: c.bag.name().into(),
                sigma_v_kpa: c.sigma_v_target_kpa,
                peak_tau_over_sigma: c.peak_tau_over_sigma,
                peak_tau_kpa: c.peak_tau_kpa,
                peak_sigma_v_kpa: c.peak_sigma_v_kpa,
                displacement_at_peak_m: c.displacement_at_peak_m,
                mean_tau_over_sigma: mean_of(&c.records),
                residual_tau_over_sigma: c.residual_tau_over_sigma,
                residual_energy_corrected: c.residual_energy_corrected,
                settlement_m: c.settlement_m,
                loaded_mean_tension_n_per_m: c.loaded_mean_tension_n_per_m,
                final_upper_dx_m: last(|r| r.upper_dx_m),
                final_upper_dy_m: last(|r| r.upper_dy_m),
                final_rotation_deg: last(|r| r.upper_rotation_deg),
                bonds_broken: c.bonds_broken(),
                burst_while_loaded: c.burst.is_some(),
                torn_at_travel_m: c.torn.map_or(f64::NAN, |t| t.travel_m),
                disks: c.disks,
                loading_steps: c.loading_steps,
                shear_steps: c.shear_steps,
                wall_seconds: c.wall_seconds,
            }
        })
        .collect();
    write_rows(dir.join("shear.csv"), &rows)?;

    let engine = r.engine.name();
    let mut curves = LinePlot::new(
        format!("Stacked soilbags in shear ({engine} engine)"),
        if r.config.framed { "upper frame's travel (mm)" } else { "pusher travel (mm)" },
        "tau / sigma_v (-)",
    )
    .legend(LegendPosition::Right);
    for c in r.curves.iter().filter(|c| c.burst.is_none()) {
        curves = curves.line(
            format!("{} {} kPa", c.bag.name().replace('_', "-"), c.sigma_v_target_kpa),
            c.records.iter().skip(1).map(|q| (1e3 * q.shear_displacement_m, q.tau_over_sigma)),
        );
    }
    let png = dir.join("shear_curves.png");
    curves.save_png(&png, FIGURE_SIZE.0, FIGURE_SIZE.1).map_err(|e| Error::io(&png, e))?;

    let smax = r.config.sigma_v_kpa.iter().cloned().fold(0.0, f64::max) * 1.1;
    let mut envelope =
        LinePlot::new(format!("Peak shear stress of stacked soilbags ({engine} engine)"), "sigma_v (kPa)", "tau (kPa)")
            .legend(LegendPosition::Right)
            .x_range(0.0, smax);
    for (k, s) in r.series.iter().enumerate() {
        let name = s.bag.name().replace('_', "-");
        // Only the peaks that were reached, and the residuals of the shears that were steady.
        let ours = || r.curves.iter().filter(|c| c.bag == s.bag);
        let peaks: Vec<(f64, f64)> =
            ours().filter(|c| c.peak_reached).map(|c| (c.peak_sigma_v_kpa, c.peak_tau_kpa)).collect();
        let residuals: Vec<(f64, f64)> = ours()
            .filter(|c| c.steady)
            .map(|c| (c.sigma_v_target_kpa, c.residual_tau_over_sigma * c.sigma_v_target_kpa))
            .collect();
        if !peaks.is_empty() {
            envelope = envelope
                .series(Series::new(format!("{name} peaks"), peaks, SeriesStyle::Markers).colour(Colour::Palette(k)));
        }
        if !residuals.is_empty() {
            envelope = envelope.series(
                Series::new(format!("{name} steady sliding"), residuals, SeriesStyle::Markers)
                    .colour(Colour::Palette(k + 4)),
            );
        }
        let slope = s.friction_angle_deg.to_radians().tan();
        if slope.is_finite() {
            envelope = envelope.series(
                Series::new(
                    format!("{name} envelope: {:.1} deg (tau/sigma = {slope:.3})", s.friction_angle_deg),
                    [(0.0, 0.0), (smax, slope * smax)],
                    SeriesStyle::Line,
                )
                .colour(Colour::Palette(k)),
            );
        }
        if s.coulomb_friction_angle_deg.is_finite() {
            let (c, t) = (s.coulomb_cohesion_kpa, s.coulomb_friction_angle_deg.to_radians().tan());
            envelope = envelope.series(
                Series::new(
                    format!("{name} line: c = {c:.2} kPa, {:.1} deg", s.coulomb_friction_angle_deg),
                    [(0.0, c), (smax, c + t * smax)],
                    SeriesStyle::Dashed,
                )
                .colour(Colour::Palette(k)),
            );
        }
    }
    let mu = r.config.interface_mu;
    envelope = envelope.series(
        Series::new(format!("interface mu = {mu}"), [(0.0, 0.0), (smax, mu * smax)], SeriesStyle::Dashed)
            .colour(Colour::Rgb(90, 90, 90)),
    );
    let png = dir.join("shear_envelope.png");
    envelope.save_png(&png, FIGURE_SIZE.0, FIGURE_SIZE.1).map_err(|e| Error::io(&png, e))?;

    crate::output::write_summary(&dir, &r.summary(), engine)
}

/// A shear's case `overlapping_10` as `overlapping 10 kPa`.
fn shear_label(case: &str) -> String {
    let (bag, sigma) = case.rsplit_once('_').unwrap_or((case, "?"));
    format!("{} {sigma} kPa", bag.replace('_', "-"))
}

/// `sweep_shear_curves.png` in `dir`: `tau / sigma_v` against travel for every shear of
/// every point of a sweep.
pub fn write_sweep_curves(points: &[SweepPoint], dir: &Path) -> Result<()> {
    let plot = LinePlot::new("Stacked soilbags in shear: the sweep's runs", "pusher travel (mm)", "tau / sigma_v (-)")
        .legend(LegendPosition::LowerRight);
    let curves = SweepCurves {
        prefix: "shear_",
        suffix: "kpa.csv",
        case_label: shear_label,
        x: ("shear_displacement_m", 1e3),
        y: "tau_over_sigma",
        first_break: None,
    };
    curves.save(points, plot, dir, "sweep_shear_curves.png")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::EngineKind;
    use crate::lab::bag::BagSpacing;
    use crate::lab::stacked_shear::{ShearRecord, ShearSeries, StackedShearConfig, StackedShearSummary};
    use crate::lab::test::read_json;

    /// A made-up shear of overlapping bags at 5 kPa, six records.
    fn a_curve() -> ShearCurve {
        let records: Vec<ShearRecord> = (0..6)
            .map(|k| ShearRecord {
                step: 100 * k,
                shear_displacement_m: 1e-3 * k as f64,
                tau_kpa: 0.2 * k as f64,
                sigma_v_kpa: 5.0,
                tau_over_sigma: 0.04 * k as f64,
                upper_dx_m: 0.9e-3 * k as f64,
                upper_dy_m: 0.0,
                upper_rotation_deg: -0.1 * k as f64,
                top_dy_m: -1e-5 * k as f64,
                bonds_broken: 0,
                upper_top_dx_m: 1e-3 * k as f64,
                upper_bottom_dx_m: 0.8e-3 * k as f64,
                lower_top_dx_m: 0.3e-3 * k as f64,
                interface_sliding_share: 0.5,
                interface_friction_part: 0.03 * k as f64,
                interface_normal_part: 0.01 * k as f64,
                upper_soil_phi_deg: 5.0,
                lower_soil_phi_deg: 6.0,
                interface_width_m: 0.1,
            })
            .collect();
        ShearCurve {
            bag: BagSpacing::Overlapping,
            sigma_v_target_kpa: 5.0,
            records,
            steady: true,
            peak_reached: true,
            largest_tau_over_sigma: 0.24,
            peak_tau_over_sigma: 0.2,
            peak_tau_kpa: 1.0,
            peak_sigma_v_kpa: 5.0,
            displacement_at_peak_m: 5e-3,
            residual_tau_over_sigma: 0.19,
            residual_energy_corrected: 0.2,
            settlement_m: 0.012,
            loaded_mean_tension_n_per_m: 60.0,
            loading_steps: 1000,
            shear_steps: 500,
            disks: 4000,
            bonds: 2000,
            dt_s: 1.7e-6,
            wall_seconds: 1.0,
            burst: None,
            torn: None,
        }
    }

    #[test]
    fn the_outputs_are_written_and_the_summary_reads_back() {
        let curve = a_curve();
        let series = ShearSeries {
            bag: BagSpacing::Overlapping,
            sigma_v_kpa: vec![5.0],
            peak_tau_over_sigma: vec![0.2],
            residual_tau_over_sigma: vec![0.19],
            friction_angle_deg: 11.3,
            friction_r2: 1.0,
            residual_friction_angle_deg: 10.8,
            coulomb_cohesion_kpa: 0.0,
            coulomb_friction_angle_deg: 11.3,
            coulomb_r2: 1.0,
        };
        let mut config = StackedShearConfig::quick(EngineKind::Reference);
        (config.bag_types, config.sigma_v_kpa) = (vec![BagSpacing::Overlapping], vec![5.0]);
        let r = StackedShearResult {
            limit_check: None,
            limit_curves: Vec::new(),
            engine: EngineKind::Reference,
            config,
            series: vec![series],
            curves: vec![curve],
            wall_seconds: 1.0,
        };
        let dir = std::env::temp_dir().join(format!("soilbag_stacked_outputs_{}", std::process::id()));
        // As the run writes them, each shear's records when it ends.
        for c in &r.curves {
            write_curve(c, &dir).unwrap();
        }
        write_stacked_outputs(&r, &dir).unwrap();
        let back: StackedShearSummary = read_json(&dir.join("summary.json")).unwrap();
        assert_eq!(back, r.summary());
        assert!(back.non_overlapping.is_none());
        let curve = std::fs::read_to_string(dir.join("shear_overlapping_5kpa.csv")).unwrap();
        assert_eq!(curve.lines().next().unwrap(), RECORD_COLUMNS.join(","));
        assert_eq!(curve.lines().count(), 7, "a header and six records");
        let table = std::fs::read_to_string(dir.join("shear.csv")).unwrap();
        assert!(table.starts_with("bag_type,sigma_v_kpa,peak_tau_over_sigma,"), "{table}");
        for png in ["shear_curves.png", "shear_envelope.png"] {
            assert!(std::fs::metadata(dir.join(png)).unwrap().len() > 10_000, "{png}");
        }

        // A sweep over two such runs, the second with a second shear: every shear found by
        // its file, `shear.csv` left out, and drawn.
        let mut second = r.curves[0].clone();
        (second.bag, second.sigma_v_target_kpa) = (BagSpacing::NonOverlapping, 12.5);
        let other = dir.join("points").join("01_b");
        write_stacked_outputs(&r, &other).unwrap();
        write_curve(&r.curves[0], &other).unwrap();
        write_curve(&second, &other).unwrap();
        let cases = |d: &Path| {
            let files = crate::lab::sweep::curve_files(d, "shear_", "kpa.csv").unwrap();
            files.into_iter().map(|(c, _)| shear_label(&c)).collect::<Vec<_>>()
        };
        assert_eq!(cases(&dir), ["overlapping 5 kPa"]);
        assert_eq!(cases(&other), ["non-overlapping 12.5 kPa", "overlapping 5 kPa"]);
        let points = [
            SweepPoint { label: "a".into(), values: Vec::new(), dir: dir.clone() },
            SweepPoint { label: "b".into(), values: Vec::new(), dir: other.clone() },
        ];
        write_sweep_curves(&points, &dir).unwrap();
        assert!(std::fs::metadata(dir.join("sweep_shear_curves.png")).unwrap().len() > 10_000);
        let missing = [SweepPoint { label: "c".into(), values: Vec::new(), dir: dir.join("nowhere") }];
        assert!(write_sweep_curves(&missing, &dir).is_err(), "a point without outputs is an error");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_stack_that_burst_while_loaded_is_told_and_left_out_of_the_envelopes() {
        let mut config = StackedShearConfig::quick(EngineKind::Reference);
        config.bag_types = vec![BagSpacing::Overlapping];
        let sheared = a_curve();
        let mut burst = a_curve();
        burst.sigma_v_target_kpa = 10.0;
        burst.records.clear();
        (burst.peak_tau_over_sigma, burst.peak_tau_kpa, burst.peak_sigma_v_kpa) = (f64::NAN, f64::NAN, f64::NAN);
        (burst.residual_tau_over_sigma, burst.residual_energy_corrected) = (f64::NAN, f64::NAN);
        (burst.steady, burst.peak_reached) = (false, false);
        burst.burst = Some(crate::lab::stacked_shear::StackBurst {
            loading_steps: 400,
            cause: crate::contact::BreakCause::Tension,
            tension_n_per_m: 400.0,
            shear_n_per_m: 3.0,
            top_plate_kpa: 9.0,
            sunk_m: 0.02,
            mean_tension_n_per_m: 250.0,
            bonds_broken: 1,
        });
        let curves = vec![sheared.clone(), burst];
        let series = ShearSeries::of(BagSpacing::Overlapping, &curves);
        let alone = ShearSeries::of(BagSpacing::Overlapping, &curves[..1]);
        assert_eq!(series.friction_angle_deg, alone.friction_angle_deg, "the burst stack is in the envelope");
        assert_eq!(series.residual_friction_angle_deg, alone.residual_friction_angle_deg);
        assert!((series.friction_angle_deg - 0.2f64.atan().to_degrees()).abs() < 1e-12);
        // The peaks' line, through the two stacks that held: tau = 0.5 kPa + 0.1 sigma_v.
        let mut third = a_curve();
        (third.sigma_v_target_kpa, third.peak_tau_kpa, third.peak_sigma_v_kpa) = (15.0, 2.0, 15.0);
        let line = ShearSeries::of(BagSpacing::Overlapping, &[sheared.clone(), curves[1].clone(), third]);
        assert!((line.coulomb_cohesion_kpa - 0.5).abs() < 1e-12, "{}", line.coulomb_cohesion_kpa);
        assert!((line.coulomb_friction_angle_deg - 0.1f64.atan().to_degrees()).abs() < 1e-12);
        assert!(series.coulomb_friction_angle_deg.is_nan(), "one stack held: no line");
        let r = StackedShearResult {
            limit_check: None,
            limit_curves: Vec::new(),
            engine: EngineKind::Reference,
            config,
            series: vec![series],
            curves,
            wall_seconds: 2.0,
        };
        let dir = std::env::temp_dir().join(format!("soilbag_stacked_burst_{}", std::process::id()));
        // As the run writes them, each shear's records when it ends.
        for c in &r.curves {
            write_curve(c, &dir).unwrap();
        }
        write_stacked_outputs(&r, &dir).unwrap();
        let s = r.summary();
        let o = s.overlapping.as_ref().unwrap();
        assert_eq!(o.burst_while_loaded, [false, true]);
        assert_eq!(o.bonds_broken, [0, 1]);
        assert!(
            o.peak_tau_over_sigma[1].is_nan() && o.final_rotation_deg[1].is_nan() && o.mean_tau_over_sigma[1].is_nan()
        );
        assert_eq!(o.peak_tau_over_sigma[0], 0.2);
        // NaN is `null` in the file and NaN again when read back.
        let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
        assert!(text.contains("null"), "{text}");
        let back: StackedShearSummary = read_json(&dir.join("summary.json")).unwrap();
        assert_eq!(serde_json::to_string(&back).unwrap(), serde_json::to_string(&s).unwrap());
        assert!(back.overlapping.unwrap().peak_tau_over_sigma[1].is_nan());
        // No records, no file; `shear.csv` says why.
        assert!(dir.join("shear_overlapping_5kpa.csv").exists());
        assert!(!dir.join("shear_overlapping_10kpa.csv").exists());
        let table = crate::output::CsvTable::read(&dir.join("shear.csv")).unwrap();
        let flags = std::fs::read_to_string(dir.join("shear.csv")).unwrap();
        assert!(flags.lines().nth(2).unwrap().contains(",true,"), "{flags}");
        assert!(table.column("peak_tau_over_sigma")[1].is_nan());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
