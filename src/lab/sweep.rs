//! Figures that set the runs of a sweep side by side: each lab test names the curve files
//! its runs write and the columns to draw, and gets one figure in the sweep's folder, each
//! curve's first break marked on it; and the strength of every run against the swept
//! value ([`save_strength_figure`]).

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::CsvTable;
use crate::plot::{Colour, LegendPosition, LinePlot, Series, SeriesStyle};

/// Size of a sweep figure (pixels).
const FIGURE_SIZE: (u32, u32) = (1000, 700);

/// The size of a sweep figure drawing `plot`: a third wider with the legend beside the
/// plot, so that the plot keeps its room.
fn figure_size(plot: &LinePlot) -> (u32, u32) {
    match plot.legend {
        LegendPosition::Right => (FIGURE_SIZE.0 * 4 / 3, FIGURE_SIZE.1),
        _ => FIGURE_SIZE,
    }
}

/// One run of a sweep as its figures see it.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// What the point sets, e.g. `shear_speed=0.025`.
    pub label: String,
    /// The swept keys (dotted, as in the file) and their values here; empty when not known.
    pub values: Vec<(String, serde_json::Value)>,
    /// Its output folder.
    pub dir: PathBuf,
}

/// The curve files of one run: the CSV files in a folder named `prefix<case>suffix`, by
/// case, in name order.
pub fn curve_files(dir: &Path, prefix: &str, suffix: &str) -> Result<Vec<(String, PathBuf)>> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let path = entry.map_err(|e| Error::io(dir, e))?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        if let Some(case) = name.strip_prefix(prefix).and_then(|n| n.strip_suffix(suffix)) {
            out.push((case.to_string(), path.clone()));
        }
    }
    out.sort();
    Ok(out)
}

/// What a sweep figure draws: from each run's files `prefix<case>suffix`, column `y`
/// against column `x` (times `x_scale`, e.g. 1e3 for mm); `case_label` names a case in the
/// legend, where a run has several.
pub struct SweepCurves<'a> {
    /// The curve files' name before the case.
    pub prefix: &'a str,
    /// The curve files' name after the case.
    pub suffix: &'a str,
    /// The case's name in the legend.
    pub case_label: fn(&str) -> String,
    /// The column along x and its factor.
    pub x: (&'a str, f64),
    /// The column along y.
    pub y: &'a str,
    /// The summary fields (x, y) of the first break, marked on each curve: single values,
    /// or lists by confining pressure (`confining_kpa`) for files named by a pressure.
    pub first_break: Option<(&'a str, &'a str)>,
}

/// The point `(x, y)` of a summary's fields, or of their entries at the confining pressure
/// `case` (kPa) when they are lists; `None` where the summary says it did not break.
fn break_point(summary: &serde_json::Value, (x, y): (&str, &str), case: &str) -> Option<(f64, f64)> {
    use serde_json::Value;
    let index = match summary.get("confining_kpa") {
        Some(Value::Array(p)) => {
            let c: f64 = case.parse().ok()?;
            Some(p.iter().position(|v| v.as_f64() == Some(c))?)
        }
        _ => None,
    };
    let at = |field: &str| match (summary.get(field)?, index) {
        (Value::Array(a), Some(i)) => a.get(i).cloned(),
        (Value::Array(_), None) => None,
        (v, _) => Some(v.clone()),
    };
    if at("broke").is_some_and(|b| b == Value::Bool(false)) {
        return None;
    }
    Some((at(x)?.as_f64()?, at(y)?.as_f64()?)).filter(|p| p.0.is_finite() && p.1.is_finite())
}

/// Reads a run's `summary.json` (`Null` when it has none).
fn summary_of(dir: &Path) -> serde_json::Value {
    std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(serde_json::Value::Null)
}

impl SweepCurves<'_> {
    /// Adds every curve of every point to `plot` (titled and labelled by the caller) and
    /// saves it as `dir/name`; a point without curve files is an error.
    pub fn save(&self, points: &[SweepPoint], mut plot: LinePlot, dir: &Path, name: &str) -> Result<()> {
        let mut curves: Vec<Option<(f64, f64)>> = Vec::new();
        for p in points {
            let files = curve_files(&p.dir, self.prefix, self.suffix)?;
            if files.is_empty() {
                return Err(Error::io(
                    &p.dir,
                    format!("no curve file {}*{} of sweep point {}", self.prefix, self.suffix, p.label),
                ));
            }
            let several = files.len() > 1;
            let summary = summary_of(&p.dir);
            for (case, path) in files {
                let t = CsvTable::read(&path)?;
                let label =
                    if several { format!("{}, {}", p.label, (self.case_label)(&case)) } else { p.label.clone() };
                let xy = t.xy(self.x.0, self.y);
                plot = plot.line(label, xy.into_iter().map(|(x, y)| (self.x.1 * x, y)));
                curves.push(self.first_break.and_then(|f| break_point(&summary, f, &case)));
            }
        }
        // Each curve's first break, in its colour (curves that agree until their break hide
        // one another: the markers tell them apart); one legend entry for all.
        let mut named = false;
        for (i, b) in curves.iter().enumerate() {
            if let Some((x, y)) = *b {
                let label = if named { String::new() } else { "first bond break".to_string() };
                named = true;
                let s = Series::new(label, [(self.x.1 * x, y)], SeriesStyle::Markers).colour(Colour::Palette(i));
                plot = plot.series(s);
            }
        }
        let png = dir.join(name);
        let (w, h) = figure_size(&plot);
        plot.save_png(&png, w, h).map_err(|e| Error::io(&png, e))
    }
}

/// The case label of files named by a pressure, `25` -> `25 kPa`.
pub fn kpa_label(case: &str) -> String {
    format!("{case} kPa")
}

/// Saves `dir/name`: the summary field `field` (`y_label` on its axis) of every run of a
/// sweep against the value of its first swept key, one line per value of the other swept
/// keys and, where `field` is a list by confining pressure, per pressure. Nothing is drawn
/// (and `Ok(false)` returned) when the first swept key is not a number.
pub fn save_strength_figure(points: &[SweepPoint], field: &str, y_label: &str, dir: &Path, name: &str) -> Result<bool> {
    use serde_json::Value;
    let Some((key, _)) = points.first().and_then(|p| p.values.first()) else { return Ok(false) };
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for p in points {
        let Some(x) = p.values.first().and_then(|(_, v)| v.as_f64()) else { return Ok(false) };
        let others: Vec<String> = p.values[1..].iter().map(|(k, v)| format!("{}={v}", short_key(k))).collect();
        let summary = summary_of(&p.dir);
        let cases: Vec<(String, f64)> = match (summary.get(field), summary.get("confining_kpa")) {
            (Some(Value::Array(a)), Some(Value::Array(kpa))) => {
                a.iter().zip(kpa).filter_map(|(v, c)| Some((format!("{} kPa", c.as_f64()?), v.as_f64()?))).collect()
            }
            (Some(v), _) => v.as_f64().map(|v| vec![(String::new(), v)]).unwrap_or_default(),
            _ => Vec::new(),
        };
        for (case, y) in cases.into_iter().filter(|c| c.1.is_finite()) {
            let label = [others.join(", "), case].into_iter().filter(|s| !s.is_empty()).collect::<Vec<_>>().join(", ");
            match lines.iter_mut().find(|(l, _)| *l == label) {
                Some((_, pts)) => pts.push((x, y)),
                None => lines.push((label, vec![(x, y)])),
            }
        }
    }
    if lines.is_empty() {
        return Ok(false);
    }
    let x_label = match crate::experiment::summary_csv::unit_of(key) {
        Some(u) => format!("{} ({u})", short_key(key)),
        None => short_key(key).to_string(),
    };
    let mut plot = LinePlot::new(format!("{y_label} against {}", short_key(key)), x_label, y_label);
    for (label, mut pts) in lines {
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let label = if label.is_empty() { y_label.to_string() } else { label };
        plot = plot.line_markers(label, pts);
    }
    let plot = plot.legend(LegendPosition::Right);
    let png = dir.join(name);
    let (w, h) = figure_size(&plot);
    plot.save_png(&png, w, h).map_err(|e| Error::io(&png, e))?;
    Ok(true)
}

/// A swept key without its test's section: `soilbag.bond.tensile_strength` ->
/// `bond.tensile_strength`.
fn short_key(key: &str) -> &str {
    key.split_once('.').map_or(key, |(_, rest)| rest)
}
