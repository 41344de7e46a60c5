//! The friction test's CSV files and figures (`friction.csv`, `friction_curves.csv`,
//! `friction.png`, `friction_curves.png`) and its `summary.json`.

use std::path::Path;

use super::run::FrictionResult;
use crate::error::{Error, Result};
use crate::output::{ensure_dir, write_summary};
use crate::plot::{Colour, LegendPosition, LinePlot, Series, SeriesStyle};

/// Size of `friction.png` (pixels), a third wider for the legend beside the plot.
const FIGURE_SIZE: (u32, u32) = (1067, 600);
/// Size of `friction_curves.png`, larger for its legend of every run beside the plot (pixels).
const CURVES_FIGURE_SIZE: (u32, u32) = (1333, 700);

fn write_rows(path: &Path, header: &[&str], rows: impl IntoIterator<Item = Vec<String>>) -> Result<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| Error::io(path, e))?;
    w.write_record(header).map_err(|e| Error::io(path, e))?;
    for row in rows {
        w.write_record(&row).map_err(|e| Error::io(path, e))?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

/// Writes `friction.csv` (one row per run), `friction_curves.csv` (Fs against pusher
/// travel), `friction.png` (peak Fs vs Fn with the fitted lines and mu = 0.2 dashed, like
/// the paper's Fig. 6), `friction_curves.png` and `summary.json` into `dir`.
pub fn write_friction_outputs(r: &FrictionResult, dir: impl AsRef<Path>) -> Result<()> {
    let dir = ensure_dir(dir)?;
    write_rows(
        &dir.join("friction.csv"),
        &["bag_type", "fn_n_per_m", "fs_peak_n_per_m", "fs_over_fn", "travel_at_peak_m", "bonds_broken"],
        r.runs.iter().map(|x| {
            vec![
                x.bag.name().to_string(),
                format!("{:e}", x.fn_n),
                format!("{:e}", x.fs_peak_n),
                format!("{:e}", x.fs_peak_n / x.fn_n),
                format!("{:e}", x.travel_at_peak),
                x.bonds_broken.to_string(),
            ]
        }),
    )?;
    write_rows(
        &dir.join("friction_curves.csv"),
        &["bag_type", "fn_n_per_m", "step", "time_s", "travel_m", "fs_n_per_m", "upper_dx_m", "upper_dy_m"],
        r.runs.iter().flat_map(|x| {
            x.curve.iter().map(move |q| {
                vec![
                    x.bag.name().to_string(),
                    format!("{:e}", x.fn_n),
                    q.step.to_string(),
                    format!("{:e}", q.time_s),
                    format!("{:e}", q.travel),
                    format!("{:e}", q.fs),
                    format!("{:e}", q.upper_dx),
                    format!("{:e}", q.upper_dy),
                ]
            })
        }),
    )?;

    let fmax = r.config.normal_forces.iter().cloned().fold(0.0, f64::max) * 1.05;
    let mut plot = LinePlot::new(
        format!("Bag interface friction ({} engine)", r.engine.name()),
        "normal force Fn (N/m)",
        "peak side thrust Fs (N/m)",
    )
    .legend(LegendPosition::Right)
    .x_range(0.0, fmax);
    for (k, s) in r.series.iter().enumerate() {
        let name = s.bag.name().replace('_', "-");
        plot = plot
            .series(
                Series::new(
                    name.clone(),
                    s.fn_n.iter().cloned().zip(s.fs_peak_n.iter().cloned()),
                    SeriesStyle::Markers,
                )
                .colour(Colour::Palette(k)),
            )
            .series(
                Series::new(
                    format!("{name} fit: mu = {:.3}", s.mu_eff),
                    [(0.0, 0.0), (fmax, s.mu_eff * fmax)],
                    SeriesStyle::Line,
                )
                .colour(Colour::Palette(k)),
            );
    }
    let mu = r.config.interface_mu;
    plot = plot.series(
        Series::new(format!("input mu = {mu}"), [(0.0, 0.0), (fmax, mu * fmax)], SeriesStyle::Dashed)
            .colour(Colour::Rgb(90, 90, 90)),
    );
    let png = dir.join("friction.png");
    plot.save_png(&png, FIGURE_SIZE.0, FIGURE_SIZE.1).map_err(|e| Error::io(&png, e))?;

    let mut curves = LinePlot::new(
        format!("Side thrust against pusher travel ({} engine)", r.engine.name()),
        "pusher travel / disk spacing (-)",
        "Fs / Fn (-)",
    )
    .legend(LegendPosition::Right);
    for x in &r.runs {
        let s = x.bag.distance(r.config.disk_radius);
        curves = curves.line(
            format!("{} Fn = {}", x.bag.name().replace('_', "-"), x.fn_n),
            x.curve.iter().map(|q| (q.travel / s, q.fs / x.fn_n)),
        );
    }
    let png = dir.join("friction_curves.png");
    curves.save_png(&png, CURVES_FIGURE_SIZE.0, CURVES_FIGURE_SIZE.1).map_err(|e| Error::io(&png, e))?;

    write_summary(&dir, &r.summary(), r.engine.name())
}
