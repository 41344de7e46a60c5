//! Axis ranges (checked, automatic, padded), tick labels, and clipping of lines to the
//! plotting area.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::error::{de, DrawResult};
use super::style::FONT;
use super::PlotError;

/// The grid, tick labels and axis captions of a plot.
pub(super) struct Mesh<'a> {
    /// x-axis caption.
    pub(super) x_label: &'a str,
    /// y-axis caption.
    pub(super) y_label: &'a str,
    /// Opacity of the major and the minor grid lines.
    pub(super) grid: (f64, f64),
    /// About how many tick labels on each axis.
    pub(super) ticks: usize,
}

impl Mesh<'_> {
    /// Draws the mesh on `chart`, whose axes span `ranges`, at size scale `s`.
    pub(super) fn draw<DB: DrawingBackend>(
        &self,
        chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
        ((x0, x1), (y0, y1)): (AxisRange, AxisRange),
        s: f64,
    ) -> DrawResult {
        let px = |v: f64| (v * s).round().max(1.0) as u32;
        let (fx, fy) = (tick_formatter(x0, x1), tick_formatter(y0, y1));
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style((FONT, px(14.0)))
            .axis_desc_style((FONT, px(16.0)))
            .bold_line_style(BLACK.mix(self.grid.0))
            .light_line_style(BLACK.mix(self.grid.1))
            .x_labels(self.ticks)
            .y_labels(self.ticks)
            .draw()
            .map_err(de)
    }
}

/// An axis (or value) range `(lo, hi)` with `lo < hi`.
pub type AxisRange = (f64, f64);

/// The range `(lo, hi)` of `axis` when it is finite with `lo < hi`.
pub(super) fn check_range((lo, hi): (f64, f64), axis: &str) -> Result<(f64, f64), PlotError> {
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(PlotError::NonFinite(format!("{axis} range ({lo}, {hi})")));
    }
    if lo >= hi {
        return Err(PlotError::InvalidInput(format!("{axis} range ({lo}, {hi}) must have lo < hi")));
    }
    Ok((lo, hi))
}

/// Automatic axis range: data span with 5 % margins; extended to 0 when the
/// data stay on one side of 0 and 0 is within 30 % of the far end, and no
/// margin is added beyond a bound that is exactly 0.
pub(super) fn auto_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = extent(values);
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if lo >= 0.0 && lo <= 0.3 * hi {
        lo = 0.0;
    } else if hi <= 0.0 && hi >= 0.3 * lo {
        hi = 0.0;
    }
    if let Some(r) = widen_flat(lo, hi) {
        return r;
    }
    let pad = 0.05 * (hi - lo);
    let lo = if lo == 0.0 { 0.0 } else { lo - pad };
    let hi = if hi == 0.0 { 0.0 } else { hi + pad };
    (lo, hi)
}

/// Pads a coordinate range by 5 % (or by a fixed amount when degenerate).
pub(super) fn pad_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = extent(values);
    let span = hi - lo;
    widen_flat(lo, hi).unwrap_or((lo - 0.05 * span, hi + 0.05 * span))
}

/// The smallest and largest of `values` (infinities the wrong way round when there are none).
pub(super) fn extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
}

/// A range around `lo..hi` when it is flat (no wider than rounding): 10 % of the value
/// either side, or 1 around 0; `None` when it has a width of its own.
pub(super) fn widen_flat(lo: f64, hi: f64) -> Option<AxisRange> {
    if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        Some((lo - d, hi + d))
    } else {
        None
    }
}

/// Tick label formatter for an axis spanning `span`: enough decimals for
/// the span, trailing zeros trimmed, no "-0", scientific for extreme magnitudes.
pub(super) fn tick_formatter(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let big = lo.abs().max(hi.abs());
    let sci = !(1e-3..1e6).contains(&big) || span / big < 1e-4;
    let decimals = (3 - span.log10().floor() as i32).clamp(0, 12) as usize;
    move |v: &f64| {
        let v = if v.abs() < 1e-9 * span { 0.0 } else { *v };
        if sci && v != 0.0 {
            let t = format!("{v:.3e}");
            let (m, e) = t.split_once('e').unwrap_or((&t, "0"));
            let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.') } else { m };
            return format!("{m}e{e}");
        }
        let t = format!("{v:.decimals$}");
        let t = if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.').to_string() } else { t };
        if t == "-0" {
            "0".to_string()
        } else {
            t
        }
    }
}

/// Clips a polyline to a rectangle, returning the visible runs.
pub(super) fn clip_polyline(pts: &[(f64, f64)], (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        match clip_segment(a, b, (x0, x1), (y0, y1)) {
            Some([ca, cb]) => {
                if !(open && ca == a) {
                    runs.push(vec![ca]);
                }
                if let Some(run) = runs.last_mut() {
                    run.push(cb);
                }
                open = cb == b;
            }
            None => open = false,
        }
    }
    runs
}

/// Liang–Barsky clipping of segment `a`–`b` to the box `x0..x1`, `y0..y1`; `None` when it
/// is fully outside. The plots and the pictures' layout clip with it.
pub(crate) fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<[(f64, f64); 2]> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [(-dx, a.0 - x0), (dx, x1 - a.0), (-dy, a.1 - y0), (dy, y1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (a.0 + t * dx, a.1 + t * dy)
        }
    };
    Some([at(t0), at(t1)])
}
