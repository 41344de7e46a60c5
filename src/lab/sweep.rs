//! Figures that set the runs of a sweep side by side: each lab test names the curve files
//! its runs write and the columns to draw, and gets one figure in the sweep's folder.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::CsvTable;
use crate::plot::LinePlot;

/// Size of a sweep figure (pixels).
const FIGURE_SIZE: (u32, u32) = (1000, 700);

/// One run of a sweep as its figures see it.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// What the point sets, e.g. `shear_speed=0.025`.
    pub label: String,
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
}

impl SweepCurves<'_> {
    /// Adds every curve of every point to `plot` (titled and labelled by the caller) and
    /// saves it as `dir/name`; a point without curve files is an error.
    pub fn save(&self, points: &[SweepPoint], mut plot: LinePlot, dir: &Path, name: &str) -> Result<()> {
        for p in points {
            let files = curve_files(&p.dir, self.prefix, self.suffix)?;
            if files.is_empty() {
                return Err(Error::io(
                    &p.dir,
                    format!("no curve file {}*{} of sweep point {}", self.prefix, self.suffix, p.label),
                ));
            }
            let several = files.len() > 1;
            for (case, path) in files {
                let t = CsvTable::read(&path)?;
                let label =
                    if several { format!("{}, {}", p.label, (self.case_label)(&case)) } else { p.label.clone() };
                let xy = t.xy(self.x.0, self.y);
                plot = plot.line(label, xy.into_iter().map(|(x, y)| (self.x.1 * x, y)));
            }
        }
        let png = dir.join(name);
        plot.save_png(&png, FIGURE_SIZE.0, FIGURE_SIZE.1).map_err(|e| Error::io(&png, e))
    }
}

/// The case label of files named by a pressure, `25` -> `25 kPa`.
pub fn kpa_label(case: &str) -> String {
    format!("{case} kPa")
}
