//! Experiment files: the four lab tests described in TOML, with parameter sweeps, checked
//! with messages that name the file, the line and the key, and run with outputs written as
//! they go and checkpoints to resume from (see [`run`]).
//!
//! ```toml
//! test = "soilbag"          # soil_biaxial | bag_tensile | bag_friction | soilbag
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
mod configure;
mod error;
pub mod estimate;
pub mod keys;
pub mod run;
pub mod schema;
pub mod source;
mod sweep;

use std::path::Path;

use crate::lab::bag_friction::FrictionConfig;
use crate::lab::bag_tensile::TensileConfig;
use crate::lab::soil_biaxial::BiaxialConfig;
use crate::lab::soilbag::SoilbagConfig;
use crate::lab::soilbag_wall::SoilbagWallConfig;
use crate::lab::stacked_shear::StackedShearConfig;
use crate::lab::TestKind;
use configure::configure;
pub use configure::POROSITY_FLOOR;
pub use error::{locate, stability_advice, toml_key, ExperimentError, InputError, RunFailure};
pub use run::{point_dir, safe_name};
use schema::ExperimentFile;
pub use source::Source;
use sweep::{set_path, sweep_keys};
pub use sweep::{SweepKey, MAX_POINTS};

/// A lab test's configuration, ready to run.
#[derive(Clone, Debug)]
pub enum TestConfig {
    /// The soil biaxial test.
    SoilBiaxial(BiaxialConfig),
    /// The bag tensile test.
    BagTensile(TensileConfig),
    /// The bag friction test.
    BagFriction(FrictionConfig),
    /// The soilbag test, and whether to run the no-bag contrast too.
    Soilbag(SoilbagConfig, bool),
    /// The stacked-shear test.
    StackedShear(StackedShearConfig),
    /// The wall of soilbags.
    SoilbagWall(SoilbagWallConfig),
}

/// One run of an experiment: the whole file, or one combination of its sweep.
#[derive(Clone, Debug)]
pub struct Point {
    /// `key=value` of each swept key (empty without a sweep).
    pub label: String,
    /// The swept keys and their values here.
    pub values: Vec<(String, toml::Value)>,
    /// The configuration.
    pub config: TestConfig,
}

/// A parsed, checked experiment.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// Its name: the file stem, or the bundled name.
    pub name: String,
    /// The file.
    pub source: Source,
    /// What the file says (without the sweep applied).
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

    /// Seconds between checkpoints (default 60).
    pub fn checkpoint_seconds(&self) -> f64 {
        self.file.output.as_ref().and_then(|o| o.checkpoint_seconds).unwrap_or(60.0)
    }

    /// Whether to run cases and points in parallel (default true).
    pub fn parallel(&self) -> bool {
        self.file.parallel.unwrap_or(true)
    }

    /// Worker threads of the friction test's runs: `bag_friction.threads`, else one if not
    /// [`Experiment::parallel`], else 0 (the machine's parallelism).
    pub fn threads(&self) -> usize {
        let given = self.file.bag_friction.as_ref().and_then(|f| f.threads);
        given.unwrap_or(if self.parallel() { 0 } else { 1 })
    }
}

/// Reads `arg`: a file, or the name of a bundled experiment.
pub fn load(arg: &str) -> Result<Experiment, ExperimentError> {
    let path = Path::new(arg);
    if path.is_file() {
        let text = std::fs::read_to_string(path).map_err(|e| {
            ExperimentError::Input(InputError { file: arg.into(), line: None, key: None, message: e.to_string() })
        })?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "experiment".into());
        return Ok(parse(&name, Source { file: arg.into(), text })?);
    }
    let stem = arg.strip_suffix(".toml").unwrap_or(arg);
    let stem = stem.strip_prefix("experiments/").unwrap_or(stem);
    match bundled::get(stem) {
        Some(text) => Ok(parse(stem, Source { file: format!("experiments/{stem}.toml"), text: text.into() })?),
        None => Err(ExperimentError::Input(InputError {
            file: arg.into(),
            line: None,
            key: None,
            message: format!(
                "no such file, and no bundled experiment of that name (bundled: {}; `soilbag list` describes them)",
                bundled::names().join(", ")
            ),
        })),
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
    let file: ExperimentFile = toml::from_str(&source.text).map_err(|e| {
        let span = e.span();
        let line = span.as_ref().map(|s| source.line_of(s.start));
        let key = span.as_ref().and_then(|s| source.path_at(s.start));
        let msg = plain_words(e.message().trim());
        let key = key.filter(|_| !msg.starts_with("missing key"));
        let message = match &key {
            Some(k) => format!("{k}: {msg}"),
            None => msg,
        };
        err(line, key, message)
    })?;
    let section = file.test.name();
    for &other in TestKind::ALL {
        let given = match other {
            TestKind::SoilBiaxial => file.soil_biaxial.is_some(),
            TestKind::BagTensile => file.bag_tensile.is_some(),
            TestKind::BagFriction => file.bag_friction.is_some(),
            TestKind::Soilbag => file.soilbag.is_some(),
            TestKind::StackedShear => file.stacked_shear.is_some(),
            TestKind::SoilbagWall => file.soilbag_wall.is_some(),
        };
        if given && other != file.test {
            let line = source.key_line(other.name()).map(|l| l.0);
            return Err(err(
                line,
                Some(other.name().into()),
                format!(
                    "[{}] is the section of test \"{}\", but this file has test = \"{section}\": its keys go in [{section}]",
                    other.name(),
                    other.name()
                ),
            ));
        }
    }
    let sweep = sweep_keys(&source, &file)?;
    let mut points = Vec::new();
    if sweep.is_empty() {
        let config = configure(&source, &file, &[])?;
        points.push(Point { label: String::new(), values: Vec::new(), config });
    } else {
        let base: toml::Table = toml::from_str(&source.text).map_err(|e| err(None, None, e.message().to_string()))?;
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
            let mut table = base.clone();
            table.remove("sweep");
            for (s, (key, value)) in sweep.iter().zip(&values) {
                set_path(&mut table, key, value.clone()).map_err(|m| err(Some(s.line), Some(key.clone()), m))?;
            }
            let label = values
                .iter()
                .map(|(k, v)| format!("{}={}", k.strip_prefix(&format!("{section}.")).unwrap_or(k), v))
                .collect::<Vec<_>>()
                .join(",");
            let point_file: ExperimentFile = toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| {
                // The culprit: the first swept key that fails alone.
                let culprit = sweep.iter().zip(&values).find(|(_, (key, value))| {
                    let mut alone = base.clone();
                    alone.remove("sweep");
                    set_path(&mut alone, key, value.clone()).is_err()
                        || toml::Value::Table(alone).try_into::<ExperimentFile>().is_err()
                });
                let (line, key) = match culprit {
                    Some((s, (key, value))) => (Some(s.line), Some(format!("{key} = {value}"))),
                    None => (sweep.first().map(|s| s.line), None),
                };
                let what = key.clone().unwrap_or_else(|| format!("sweep point {label}"));
                err(line, key, format!("sweep \"{what}\": {}", plain_words(e.message().trim())))
            })?;
            let config = configure(&source, &point_file, &sweep)?;
            points.push(Point { label, values, config });
        }
    }
    Ok(Experiment { name: name.into(), source, file, sweep, points })
}

/// The TOML parser's message in the words of this file format.
fn plain_words(msg: &str) -> String {
    msg.replace("missing field", "missing key")
        .replace("unknown field", "unknown key")
        .replace("unknown variant", "unknown value")
        .replace(", expected one of", "; allowed:")
        .replace(", expected", "; allowed")
        .replace("allowed f64", "allowed a number")
        .replace("allowed u64", "allowed a whole number >= 0")
        .replace("allowed usize", "allowed a whole number >= 0")
}
