//! Writing results: CSV tables, JSON summaries, and progress lines on long runs.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::{Error, Result};

/// Creates `dir` (and parents) and returns it.
pub fn ensure_dir(dir: impl AsRef<Path>) -> Result<PathBuf> {
    let dir = dir.as_ref();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    Ok(dir.to_path_buf())
}

/// A 64-bit FNV-1a fingerprint of `text`, as 16 hex digits: tells an edited input or
/// another configuration (not a cryptographic hash).
pub fn fingerprint(text: &str) -> String {
    let h = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3));
    format!("{h:016x}")
}

/// Reading back floats that may be NaN. JSON has no NaN: `serde_json` writes it as `null`,
/// and a plain `f64` field refuses `null`; these read it as NaN again, so that a summary or
/// a checkpoint with a measure that had nothing to measure reads back.
pub mod nan {
    use serde::{Deserialize, Deserializer};

    /// An `f64` field, `null` read as NaN: `#[serde(deserialize_with = "nan::f64")]`.
    pub fn f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }

    /// A `Vec<f64>` field, each `null` read as NaN.
    pub fn list<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<Option<f64>>::deserialize(d)?.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    }

    /// NaN: the default of a field that older files lack (`#[serde(default = "nan::absent")]`).
    pub fn absent() -> f64 {
        f64::NAN
    }
}

/// Writes `value` as pretty JSON to `path`.
pub fn write_json<T: serde::Serialize>(path: impl AsRef<Path>, value: &T) -> Result<()> {
    let path = path.as_ref();
    let text = serde_json::to_string_pretty(value).map_err(|e| Error::io(path, e))?;
    std::fs::write(path, text + "\n").map_err(|e| Error::io(path, e))
}

/// A CSV file read back as named columns of numbers (text cells become NaN).
pub struct CsvTable {
    headers: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl CsvTable {
    /// Reads `path`.
    pub fn read(path: &Path) -> Result<CsvTable> {
        let mut r = csv::Reader::from_path(path).map_err(|e| Error::io(path, e))?;
        let headers = r.headers().map_err(|e| Error::io(path, e))?.iter().map(String::from).collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            rows.push(rec.map_err(|e| Error::io(path, e))?.iter().map(String::from).collect());
        }
        Ok(CsvTable { headers, rows })
    }

    /// The column names.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }

    /// The column at `index` as numbers.
    pub fn column_at(&self, index: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r.get(index).and_then(|c| c.parse().ok()).unwrap_or(f64::NAN)).collect()
    }

    /// The column called `name` as numbers (empty if there is none).
    pub fn column(&self, name: &str) -> Vec<f64> {
        match self.headers.iter().position(|h| h == name) {
            Some(i) => self.column_at(i),
            None => Vec::new(),
        }
    }

    /// The text column called `name`.
    pub fn text(&self, name: &str) -> Vec<String> {
        match self.headers.iter().position(|h| h == name) {
            Some(i) => self.rows.iter().map(|r| r.get(i).cloned().unwrap_or_default()).collect(),
            None => Vec::new(),
        }
    }

    /// Pairs of two columns.
    pub fn xy(&self, x: &str, y: &str) -> Vec<(f64, f64)> {
        self.column(x).into_iter().zip(self.column(y)).collect()
    }
}

/// A CSV file written row by row and flushed as it goes, so an interrupted run keeps
/// what it had. Column names carry units (`axial_strain`, `sigma1_kpa`, ...).
pub struct CsvLog {
    path: PathBuf,
    writer: csv::Writer<std::fs::File>,
    columns: usize,
}

impl CsvLog {
    /// Creates `path` with the header `columns`.
    pub fn create(path: impl AsRef<Path>, columns: &[&str]) -> Result<CsvLog> {
        let path = path.as_ref().to_path_buf();
        // The header is written here, so csv must not write one of its own on `serialize`.
        let mut writer =
            csv::WriterBuilder::new().has_headers(false).from_path(&path).map_err(|e| Error::io(&path, e))?;
        writer.write_record(columns).map_err(|e| Error::io(&path, e))?;
        writer.flush().map_err(|e| Error::io(&path, e))?;
        Ok(CsvLog { path, writer, columns: columns.len() })
    }

    /// Creates `path` for rows of `T`, with `T`'s field names as the header; write them with
    /// [`CsvLog::serialize`], which keeps every float's shortest exact form and writes
    /// counts as integers.
    pub fn for_rows<T: serde::Serialize + Default>(path: impl AsRef<Path>) -> Result<CsvLog> {
        let header = csv_header::<T>(path.as_ref())?;
        let refs: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
        CsvLog::create(path, &refs)
    }

    /// Appends one row of a type with named fields and flushes it.
    pub fn serialize<T: serde::Serialize>(&mut self, row: &T) -> Result<()> {
        self.writer.serialize(row).map_err(|e| Error::io(&self.path, e))?;
        self.writer.flush().map_err(|e| Error::io(&self.path, e))
    }

    /// Appends one row of numbers and flushes it.
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        debug_assert_eq!(values.len(), self.columns);
        self.writer.write_record(values.iter().map(|v| format!("{v:e}"))).map_err(|e| Error::io(&self.path, e))?;
        self.writer.flush().map_err(|e| Error::io(&self.path, e))
    }
}

/// The field names of `T` as csv's serde support writes them (`path` names the file for a
/// message).
fn csv_header<T: serde::Serialize + Default>(path: &Path) -> Result<Vec<String>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(T::default()).map_err(|e| Error::io(path, e))?;
    let bytes = w.into_inner().map_err(|e| Error::io(path, e.into_error()))?;
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let header = r.headers().map_err(|e| Error::io(path, e))?;
    Ok(header.iter().map(|s| s.to_string()).collect())
}

/// Writes a whole table of rows of `T` at once, `T`'s field names as the header.
pub fn write_rows<T: serde::Serialize + Default>(path: impl AsRef<Path>, rows: &[T]) -> Result<()> {
    let mut log = CsvLog::for_rows::<T>(path)?;
    for r in rows {
        log.serialize(r)?;
    }
    Ok(())
}

/// Writes a whole table at once.
pub fn write_csv(path: impl AsRef<Path>, columns: &[&str], rows: &[Vec<f64>]) -> Result<()> {
    let mut log = CsvLog::create(path, columns)?;
    for r in rows {
        log.row(r)?;
    }
    Ok(())
}

/// Writes `v` as `format!("{v:e}")` does (the form of every number the CSV logs hold),
/// for a serde row's float fields.
pub fn exponent_form<S: serde::Serializer>(v: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.collect_str(&format_args!("{v:e}"))
}

/// Seconds between progress lines when stderr is not a terminal (a log file): sparse, so
/// that a run of hours writes a page, not thousands of lines.
pub const PLAIN_PROGRESS_SECONDS: f64 = 60.0;

/// Steps of the progress bar's scale (its 100%).
const BAR_STEPS: u64 = 1000;

/// The bars of the cases running at once, one line each, redrawn in place.
fn bars() -> &'static indicatif::MultiProgress {
    static BARS: std::sync::OnceLock<indicatif::MultiProgress> = std::sync::OnceLock::new();
    BARS.get_or_init(indicatif::MultiProgress::new)
}

/// Progress of a long run on stderr: a bar per case with elapsed time, rate and time left,
/// redrawn in place on a terminal; otherwise a plain line every
/// [`PLAIN_PROGRESS_SECONDS`].
pub struct Progress {
    label: String,
    start: Instant,
    last: Instant,
    quiet: bool,
    /// The fraction done and the time from which the pace is measured: the start, or for
    /// a resumed run its first report (`None` until then).
    baseline: Option<(f64, Instant)>,
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    /// A progress reporter; `quiet` silences it (tests).
    pub fn new(label: impl Into<String>, quiet: bool) -> Progress {
        use std::io::IsTerminal;
        let now = Instant::now();
        let label = label.into();
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let style = indicatif::ProgressStyle::with_template(
                "[{prefix}] [{bar:20}] {percent:>3}%  {msg}  {elapsed_precise}, about {eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("#>.");
            let b = bars().add(indicatif::ProgressBar::new(BAR_STEPS).with_style(style).with_prefix(label.clone()));
            b.enable_steady_tick(std::time::Duration::from_secs(1));
            b
        });
        Progress { label, start: now, last: now, quiet, baseline: Some((0.0, now)), bar }
    }

    /// Tells that the part of the run whose pace counts starts here, at `fraction` (after a
    /// compression's building and consolidation, or where a resumed run left off): the time
    /// left is estimated from the pace after its first report (whose fraction may be
    /// computed otherwise than `fraction`).
    pub fn starting_at(&mut self, fraction: f64) {
        self.baseline = None;
        if let Some(b) = &self.bar {
            b.set_position((fraction.clamp(0.0, 1.0) * BAR_STEPS as f64) as u64);
            b.reset_eta();
        }
    }

    /// Reports that `fraction` (0..1) is done, with a short status text.
    pub fn update(&mut self, fraction: f64, status: impl FnOnce() -> String) {
        if self.quiet {
            return;
        }
        let (f0, t0) = *self.baseline.get_or_insert((fraction, Instant::now()));
        if let Some(b) = &self.bar {
            if self.last.elapsed().as_secs_f64() >= 0.2 {
                self.last = Instant::now();
                b.set_position((fraction.clamp(0.0, 1.0) * BAR_STEPS as f64) as u64);
                b.set_message(status());
            }
            return;
        }
        if self.last.elapsed().as_secs_f64() < PLAIN_PROGRESS_SECONDS {
            return;
        }
        self.last = Instant::now();
        let elapsed = self.start.elapsed().as_secs_f64();
        let done = fraction - f0;
        let left = if done > 1e-6 {
            format!("about {:.0} s left", t0.elapsed().as_secs_f64() * (1.0 - fraction) / done)
        } else {
            "time left not known yet".to_string()
        };
        let _ = writeln!(
            std::io::stderr().lock(),
            "[{}] {:5.1}%  {}  elapsed {:.0} s, {left}",
            self.label,
            100.0 * fraction,
            status(),
            elapsed,
        );
    }

    /// Prints a line that belongs with this run (above the bars on a terminal).
    pub fn note(&self, text: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(_) => bars().println(format!("[{}] {text}", self.label)).unwrap_or(()),
            None => {
                let _ = writeln!(std::io::stderr().lock(), "[{}] {text}", self.label);
            }
        }
    }

    /// Seconds since the start.
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

impl Drop for Progress {
    /// A finished (or failed) case leaves its last line on the terminal.
    fn drop(&mut self) {
        if let Some(b) = self.bar.take() {
            b.abandon();
        }
    }
}

/// Least-squares slope of `y = k x` through the origin and its (centred) R².
pub fn fit_through_origin(points: &[(f64, f64)]) -> (f64, f64) {
    let sxy: f64 = points.iter().map(|(x, y)| x * y).sum();
    let sxx: f64 = points.iter().map(|(x, _)| x * x).sum();
    let k = sxy / sxx;
    (k, r_squared(points, |x| k * x))
}

/// Least-squares line `y = a + b x`: returns `(a, b, R²)`.
pub fn fit_line(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    (a, b, r_squared(points, |x| a + b * x))
}

/// `1 - SS_res / SS_tot` of a model against points, with the total about the mean of y.
pub fn r_squared(points: &[(f64, f64)], model: impl Fn(f64) -> f64) -> f64 {
    let n = points.len() as f64;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let ss_tot: f64 = points.iter().map(|(_, y)| (y - my) * (y - my)).sum();
    let ss_res: f64 = points.iter().map(|(x, y)| (y - model(*x)).powi(2)).sum();
    if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else if ss_res == 0.0 {
        1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_recover_exact_lines() {
        let pts: Vec<(f64, f64)> = (1..6).map(|i| (i as f64, 0.3 * i as f64)).collect();
        let (k, r2) = fit_through_origin(&pts);
        assert!((k - 0.3).abs() < 1e-12 && (r2 - 1.0).abs() < 1e-12);
        let pts: Vec<(f64, f64)> = (1..6).map(|i| (i as f64, 2.0 + 0.5 * i as f64)).collect();
        let (a, b, r2) = fit_line(&pts);
        assert!((a - 2.0).abs() < 1e-12 && (b - 0.5).abs() < 1e-12 && (r2 - 1.0).abs() < 1e-12);
    }
}
