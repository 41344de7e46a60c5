//! Experiment files: the lab tests described in TOML, with parameter sweeps, checked with
//! messages that name the file, the line and the key, and run with outputs written as they
//! go and checkpoints to resume from (see [`run`]). A test's section is its configuration
//! ([`crate::lab::LabTest::Config`]): the preset serialised, the section merged onto it and
//! read back ([`configure`]), so its keys are the configuration's field names.
//!
//! ```toml
//! test = "soilbag"          # soil_biaxial | bag_tensile | bag_friction | soilbag | ...
//! preset = "quick"          # paper | quick: the values the keys below change
//! engine = "reference"      # reference | rapier
//! seed = 1
//!
//! [output]
//! dir = "out/bag_strength"
//!
//! [soilbag]
//! confining_kpa = [50.0]
//!
//! [sweep]
//! "soilbag.bond.tensile_strength" = [200.0, 400.0, 800.0]
//! ```

pub mod bundled;
pub mod configure;
mod error;
pub mod estimate;
pub mod file;
pub mod keys;
pub mod run;
pub mod source;
pub mod summary_csv;
mod sweep;

use std::path::Path;

use crate::lab::{dispatch, LabTest, TestKind};
use configure::Configure;
pub use error::{locate, stability_advice, ExperimentError, InputError, RunFailure};
pub use file::ExperimentFile;
pub use run::{point_dir, safe_name};
pub use source::Source;
use sweep::{set_path, sweep_keys};
pub use sweep::{SweepKey, MAX_POINTS};

/// One run of an experiment: the whole file, or one combination of its sweep.
#[derive(Clone, Debug)]
pub struct Point {
    /// `key=value` of each swept key (empty without a sweep).
    pub label: String,
    /// The swept keys and their values here.
    pub values: Vec<(String, toml::Value)>,
    /// The test's configuration it resolves to (the preset with the file's keys), checked,
    /// as its TOML section: [`Point::config`] gives it typed.
    pub config: toml::Value,
}

impl Point {
    /// The configuration of test `T`, the experiment's test.
    pub fn config<T: LabTest>(&self) -> crate::Result<T::Config> {
        self.config.clone().try_into().map_err(|e: toml::de::Error| {
            crate::Error::invalid(T::NAME, e.message(), format!("a configuration of the {} test", T::NAME))
        })
    }
}

/// A parsed, checked experiment.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// Its name: the file stem, or the bundled name.
    pub name: String,
    /// The file.
    pub source: Source,
    /// What the file says beside the test's section (without the sweep applied).
    pub file: ExperimentFile,
    /// The swept keys.
    pub sweep: Vec<SweepKey>,
    /// The runs.
    pub points: Vec<Point>,
}

impl Experiment {
    /// The test it runs.
    pub fn test(&self) -> TestKind {
        self.file.test
    }

    /// The output folder the file asks for, or `out/NAME`.
    pub fn default_dir(&self) -> std::path::PathBuf {
        match self.file.output.as_ref().and_then(|o| o.dir.as_ref()) {
            Some(d) => d.into(),
            None => Path::new("out").join(&self.name),
        }
    }

    /// Seconds between checkpoints (default [`crate::lab::checkpoint::DEFAULT_SECONDS`]).
    pub fn checkpoint_seconds(&self) -> f64 {
        self.file.output.as_ref().and_then(|o| o.checkpoint_seconds).unwrap_or(crate::lab::checkpoint::DEFAULT_SECONDS)
    }

    /// Whether to run cases and points in parallel (default true).
    pub fn parallel(&self) -> bool {
        self.file.parallel.unwrap_or(true)
    }
}

/// Reads `arg`: a file, or the name of a bundled experiment.
pub fn load(arg: &str) -> Result<Experiment, ExperimentError> {
    let path = Path::new(arg);
    if path.is_file() {
        let text = std::fs::read_to_string(path).map_err(|e| {
            ExperimentError::File(InputError { file: arg.into(), line: None, key: None, message: e.to_string() })
        })?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "experiment".into());
        return Ok(parse(&name, Source { file: arg.into(), text })?);
    }
    let stem = arg.strip_suffix(".toml").unwrap_or(arg);
    let stem = stem.strip_prefix("experiments/").unwrap_or(stem);
    match bundled::get(stem) {
        Some(text) => Ok(parse(stem, Source { file: format!("experiments/{stem}.toml"), text: text.into() })?),
        None => {
            let e = InputError {
                file: arg.into(),
                line: None,
                key: None,
                message: format!(
                    "no such file, and no bundled experiment of that name (bundled: {}; `soilbag list` describes \
                     them)",
                    bundled::names().join(", ")
                ),
            };
            // A path is a file that could not be read, as a missing --packing file is; a
            // bare word is a name that is not bundled.
            let looks_like_a_path =
                arg.ends_with(".toml") || arg.contains(std::path::MAIN_SEPARATOR) || arg.contains('/');
            Err(if looks_like_a_path { ExperimentError::File(e) } else { ExperimentError::Input(e) })
        }
    }
}

/// Parses and checks an experiment: the file's syntax and keys, the sweep, and every value
/// of every run against what the lab test allows. Nothing is run.
pub fn parse(name: &str, source: Source) -> Result<Experiment, InputError> {
    let err = |line: Option<usize>, key: Option<String>, message: String| InputError {
        file: source.file.clone(),
        line,
        key,
        message,
    };
    let table: toml::Table = toml::from_str(&source.text).map_err(|e| {
        let span = e.span();
        let line = span.as_ref().map(|s| source.line_of(s.start));
        let key = span.as_ref().and_then(|s| source.path_at(s.start));
        let msg = plain_words(e.message().trim());
        let message = match &key {
            Some(k) => format!("{k}: {msg}"),
            None => msg,
        };
        err(line, key, message)
    })?;
    let file = configure::read_file(&source, &table, &[])?;
    let sweep = sweep_keys(&source, &file)?;
    let configure = |table: &toml::Table, sweep: &[SweepKey]| {
        let file = configure::read_file(&source, table, sweep)?;
        dispatch(file.test, Configure { source: &source, file: &file, table, sweep })
    };
    let mut points = Vec::new();
    if sweep.is_empty() {
        points.push(Point { label: String::new(), values: Vec::new(), config: configure(&table, &[])? });
    } else {
        let section = file.test.name();
        let mut base = table.clone();
        base.remove("sweep");
        let total: usize = sweep.iter().map(|s| s.values.len()).product();
        for n in 0..total {
            // Mixed radix, the last key fastest.
            let mut index = vec![0usize; sweep.len()];
            let mut rem = n;
            for d in (0..sweep.len()).rev() {
                index[d] = rem % sweep[d].values.len();
                rem /= sweep[d].values.len();
            }
            let values: Vec<(String, toml::Value)> =
                sweep.iter().zip(&index).map(|(s, &k)| (s.key.clone(), s.values[k].clone())).collect();
            let mut point = base.clone();
            for (s, (key, value)) in sweep.iter().zip(&values) {
                set_path(&mut point, key, value.clone()).map_err(|m| err(Some(s.line), Some(key.clone()), m))?;
            }
            let label = values
                .iter()
                .map(|(k, v)| format!("{}={}", k.strip_prefix(&format!("{section}.")).unwrap_or(k), v))
                .collect::<Vec<_>>()
                .join(",");
            let config = configure(&point, &sweep).map_err(|mut e| {
                e.message = format!("{} (sweep point {label})", e.message);
                e
            })?;
            points.push(Point { label, values, config });
        }
    }
    Ok(Experiment { name: name.into(), source, file, sweep, points })
}

/// The TOML parser's message in the words of this file format.
pub(crate) fn plain_words(msg: &str) -> String {
    msg.replace("missing field", "missing key")
        .replace("unknown field", "unknown key")
        .replace("unknown variant", "unknown value")
        .replace(", expected one of", "; allowed:")
        .replace(", expected", "; allowed")
        .replace("allowed f64", "allowed a number")
        .replace("allowed u64", "allowed a whole number >= 0")
        .replace("allowed usize", "allowed a whole number >= 0")
}
