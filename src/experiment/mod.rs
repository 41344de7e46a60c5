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
pub mod estimate;
pub mod guard;
pub mod keys;
pub mod run;
pub mod schema;
pub mod source;

use std::fmt;
use std::path::Path;

use crate::engine::EngineKind;
use crate::error::Error;
use crate::lab::bag_friction::{BagFriction, FrictionConfig};
use crate::lab::bag_tensile::{BagTensile, TensileConfig};
use crate::lab::soil_biaxial::{BiaxialConfig, SoilBiaxial};
use crate::lab::soilbag::{Soilbag, SoilbagConfig};
use crate::lab::LabTest;
use crate::lab::{Preset, TestKind};
use schema::ExperimentFile;
pub use source::Source;

/// The lowest porosity a packing of disks can have: the hexagonal packing of equal disks
/// (`1 - pi / (2 sqrt 3)`); graded disks at random get nowhere near it.
pub const POROSITY_FLOOR: f64 = 0.0931;

/// Most runs one sweep may ask for.
pub const MAX_POINTS: usize = 256;

/// Keys whose value is a list, where a swept single value stands for a list of one.
const LIST_KEYS: [&str; 3] = ["confining_kpa", "normal_forces", "bag_types"];

/// A mistake in an experiment file, located.
#[derive(Clone, Debug, PartialEq)]
pub struct InputError {
    /// The file.
    pub file: String,
    /// The 1-based line, where known.
    pub line: Option<usize>,
    /// The dotted key, where known.
    pub key: Option<String>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{l}: {}", self.file, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

/// What the tool reports when it cannot do what was asked.
#[derive(Clone, Debug)]
pub enum ExperimentError {
    /// A bad experiment file or value.
    Input(InputError),
    /// A command the tool refuses (an output folder that holds results, nothing to resume).
    Refused(String),
    /// A run that failed: unstable, a state not reached, or a file not written.
    Run(Box<RunFailure>),
}

/// A run that failed.
#[derive(Clone, Debug)]
pub struct RunFailure {
    /// The experiment file.
    pub file: String,
    /// The sweep point, if any.
    pub point: Option<String>,
    /// The error.
    pub error: Error,
    /// What to change in the file, for an unstable run.
    pub advice: Option<String>,
}

impl ExperimentError {
    /// The process exit code: 2 for bad input or a refused command, 3 for a failed run
    /// (unstable, not reached), 1 for a file that could not be read or written.
    pub fn exit_code(&self) -> i32 {
        match self {
            ExperimentError::Input(_) | ExperimentError::Refused(_) => 2,
            ExperimentError::Run(r) if matches!(r.error, Error::Io { .. }) => 1,
            ExperimentError::Run(_) => 3,
        }
    }
}

impl fmt::Display for ExperimentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExperimentError::Input(e) => write!(f, "{e}"),
            ExperimentError::Refused(m) => write!(f, "{m}"),
            ExperimentError::Run(r) => {
                let RunFailure { file, point, error, advice } = r.as_ref();
                let at = point.as_ref().map(|p| format!(" (sweep point {p})")).unwrap_or_default();
                match error {
                    Error::Unstable { particle, step, time, what, hint } => {
                        write!(
                            f,
                            "{file}{at}: the run became unstable at step {step} (t = {time:.6e} s): particle \
                             {particle}: {what}\n  suggested fix: {hint}"
                        )?;
                        match advice {
                            Some(a) => write!(f, "\n  in the experiment file: {a}"),
                            None => Ok(()),
                        }
                    }
                    e => write!(f, "{file}{at}: {e}"),
                }
            }
        }
    }
}

impl From<InputError> for ExperimentError {
    fn from(e: InputError) -> Self {
        ExperimentError::Input(e)
    }
}

/// What to change in an experiment file of `test` when its run becomes unstable.
pub fn stability_advice(test: TestKind) -> String {
    let s = test.name();
    match test {
        TestKind::SoilBiaxial | TestKind::Soilbag => format!(
            "lower {s}.loading.strain_rate or {s}.loading.servo_max_speed (walls must move much less than a \
             grain radius per step), or raise {s}.loading.local_damping (< 1)"
        ),
        TestKind::BagTensile => format!("lower {s}.pull_speed, or raise {s}.local_damping (< 1)"),
        TestKind::BagFriction => format!("lower {s}.push_speed, or raise {s}.local_damping (< 1)"),
    }
}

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

/// A swept key, its values and where it is.
#[derive(Clone, Debug)]
pub struct SweepKey {
    /// Dotted key of the file it sets.
    pub key: String,
    /// Its values.
    pub values: Vec<toml::Value>,
    /// The line of the sweep entry.
    pub line: usize,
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
    for other in TestKind::ALL {
        let given = match other {
            TestKind::SoilBiaxial => file.soil_biaxial.is_some(),
            TestKind::BagTensile => file.bag_tensile.is_some(),
            TestKind::BagFriction => file.bag_friction.is_some(),
            TestKind::Soilbag => file.soilbag.is_some(),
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

/// The swept keys of `[sweep]`, checked: each a key of this file's test with a non-empty
/// list of values, and not too many combinations.
fn sweep_keys(source: &Source, file: &ExperimentFile) -> Result<Vec<SweepKey>, InputError> {
    let Some(table) = &file.sweep else { return Ok(Vec::new()) };
    let mut flat = Vec::new();
    flatten("", table, &mut flat);
    let section = file.test.name();
    let mut out: Vec<SweepKey> = Vec::new();
    let mut combinations = 1usize;
    for (key, value) in flat {
        // The line: quoted dotted keys are one key of [sweep]; bare dotted keys are tables.
        let line = source
            .key_line(&format!("sweep.{key}"))
            .filter(|l| l.1)
            .map(|l| l.0)
            .or_else(|| quoted_key_line(source, &key))
            .unwrap_or(1);
        let e =
            |m: String| InputError { file: source.file.clone(), line: Some(line), key: Some(key.clone()), message: m };
        let allowed_top = ["engine", "seed"];
        if !(key.starts_with(&format!("{section}.")) || allowed_top.contains(&key.as_str())) {
            return Err(e(format!(
                "sweep.\"{key}\": a swept key must be a key of [{section}] (like \"{section}.loading.strain_rate\"), \
                 or engine or seed"
            )));
        }
        let toml::Value::Array(values) = value else {
            return Err(e(format!("sweep.\"{key}\" = {value}: allowed a list of values, e.g. [1.0, 2.0]")));
        };
        if values.is_empty() {
            return Err(e(format!("sweep.\"{key}\" = []: allowed a list of at least one value")));
        }
        combinations = combinations.saturating_mul(values.len());
        if combinations > MAX_POINTS {
            return Err(e(format!("the sweep asks for more than {MAX_POINTS} runs; allowed at most {MAX_POINTS}")));
        }
        if out.iter().any(|s| s.key == key) {
            return Err(e(format!("sweep.\"{key}\" is given twice")));
        }
        out.push(SweepKey { key, values, line });
    }
    Ok(out)
}

/// The line of `"key" =` in the text, for quoted dotted keys of `[sweep]`.
fn quoted_key_line(source: &Source, key: &str) -> Option<usize> {
    let needle = format!("\"{key}\"");
    source.text.find(&needle).map(|at| source.line_of(at))
}

fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(t) => flatten(&key, t, out),
            _ => out.push((key, v.clone())),
        }
    }
}

/// Sets the dotted `key` of `table` to `value`, creating tables on the way; a single value
/// for a list key becomes a list of one.
fn set_path(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let mut t = table;
    for part in &parts[..parts.len() - 1] {
        let entry = t.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = match entry {
            toml::Value::Table(inner) => inner,
            other => return Err(format!("sweep.\"{key}\": {part} is a {}, not a table", other.type_str())),
        };
    }
    let last = parts[parts.len() - 1];
    let value = match value {
        toml::Value::Array(_) => value,
        v if LIST_KEYS.contains(&last) => toml::Value::Array(vec![v]),
        v => v,
    };
    t.insert(last.to_string(), value);
    Ok(())
}

/// The TOML key of a field named by a lab test's `validate` (e.g. `specimen.porosity` of
/// the soilbag test is `soilbag.soil.porosity`), without any `[k]` index.
pub fn toml_key(test: TestKind, field: &str) -> String {
    let field = field.split('[').next().unwrap_or(field);
    let s = test.name();
    let mapped = match test {
        TestKind::SoilBiaxial => match field.strip_prefix("grading.") {
            Some(rest) => format!("specimen.grading.{rest}"),
            None => field.to_string(),
        },
        TestKind::Soilbag => {
            if let Some(rest) = field.strip_prefix("specimen.") {
                format!("soil.{rest}")
            } else if let Some(rest) = field.strip_prefix("grading.") {
                format!("soil.grading.{rest}")
            } else {
                field.to_string()
            }
        }
        TestKind::BagTensile => field.strip_prefix("tensile.").unwrap_or(field).to_string(),
        TestKind::BagFriction => field.strip_prefix("friction.").unwrap_or(field).to_string(),
    };
    format!("{s}.{mapped}")
}

/// An [`InputError`] for a lab error about `field`, located in the file (at the sweep entry
/// if the key is swept).
pub fn locate(source: &Source, test: TestKind, sweep: &[SweepKey], error: &Error) -> Option<InputError> {
    let (field, message) = match error {
        Error::InvalidInput { field, value, allowed } => {
            let key = toml_key(test, field);
            let index = field.find('[').map(|k| &field[k..]).unwrap_or("");
            (key.clone(), format!("{key}{index} = {value}: allowed {allowed}"))
        }
        Error::NotReached { what, detail, setting: Some(setting) } => {
            let key = toml_key(test, setting);
            // A porosity is the key's own value; a consolidation's step budget is a way out.
            let message = if *setting == "specimen.porosity" {
                format!("{key}: could not reach {what}: {detail}")
            } else {
                format!("could not reach {what}: {detail}")
            };
            (key, message)
        }
        _ => return None,
    };
    let mut message = message;
    let line = match sweep.iter().find(|s| s.key == field) {
        Some(s) => Some(s.line),
        None => match source.key_line(&field) {
            Some((l, true)) => Some(l),
            Some((l, false)) => {
                message.push_str(" (the value of the preset; set it in the file)");
                Some(l)
            }
            None => {
                message.push_str(" (the value of the preset; set it in the file)");
                None
            }
        },
    };
    Some(InputError { file: source.file.clone(), line, key: Some(field), message })
}

/// The configuration of one run, checked.
fn configure(source: &Source, f: &ExperimentFile, sweep: &[SweepKey]) -> Result<TestConfig, InputError> {
    let preset = f.preset.unwrap_or(Preset::Paper);
    let engine = f.engine.unwrap_or(EngineKind::Reference);
    let at = |key: &str, message: String| InputError {
        file: source.file.clone(),
        line: sweep.iter().find(|s| s.key == key).map(|s| s.line).or_else(|| source.key_line(key).map(|l| l.0)),
        key: Some(key.into()),
        message,
    };
    if let Some(o) = &f.output {
        if let Some(s) = o.checkpoint_seconds {
            if !(s.is_finite() && s >= 0.0) {
                return Err(at(
                    "output.checkpoint_seconds",
                    format!("output.checkpoint_seconds = {s}: allowed a finite number >= 0"),
                ));
            }
        }
        if let Some(d) = &o.dir {
            if d.trim().is_empty() {
                return Err(at("output.dir", "output.dir = \"\": allowed a folder name".into()));
            }
        }
    }
    let test = f.test;
    let lab = |e: Error| match locate(source, test, sweep, &e) {
        Some(ie) => ie,
        None => InputError { file: source.file.clone(), line: None, key: None, message: e.to_string() },
    };
    let porosity_floor = |p: f64, field: &str| -> Result<(), Error> {
        if p < POROSITY_FLOOR {
            return Err(Error::invalid(
                field,
                p,
                format!(
                    ">= {POROSITY_FLOOR} (the densest packing of disks); frictionless disks of this grading jam \
                     near 0.16, and small specimens need more"
                ),
            ));
        }
        Ok(())
    };
    let no_seed = |name: &str| -> Result<(), InputError> {
        if f.seed.is_some() {
            return Err(at(
                "seed",
                format!("seed: the {name} test draws no random numbers; allowed only for soil tests"),
            ));
        }
        Ok(())
    };
    Ok(match test {
        TestKind::SoilBiaxial => {
            let mut c = SoilBiaxial::preset(preset, engine);
            if let Some(s) = &f.soil_biaxial {
                s.apply(&mut c);
            }
            if let Some(seed) = f.seed {
                c.specimen.seed = seed;
            }
            c.validate().map_err(lab)?;
            porosity_floor(c.specimen.porosity, "specimen.porosity").map_err(lab)?;
            TestConfig::SoilBiaxial(c)
        }
        TestKind::BagTensile => {
            no_seed("bag tensile")?;
            let mut c = BagTensile::preset(preset, engine);
            if let Some(s) = &f.bag_tensile {
                s.apply(&mut c);
            }
            c.validate().map_err(lab)?;
            TestConfig::BagTensile(c)
        }
        TestKind::BagFriction => {
            no_seed("bag friction")?;
            let mut c = BagFriction::preset(preset, engine);
            if let Some(s) = &f.bag_friction {
                s.apply(&mut c);
            }
            c.validate().map_err(lab)?;
            TestConfig::BagFriction(c)
        }
        TestKind::Soilbag => {
            let mut c = Soilbag::preset(preset, engine).config;
            let sec = f.soilbag.clone().unwrap_or_default();
            if let Some(soil) = &sec.soil {
                for (given, key) in [(soil.width.is_some(), "width"), (soil.height.is_some(), "height")] {
                    if given {
                        let k = format!("soilbag.soil.{key}");
                        return Err(at(
                            &k,
                            format!("{k}: the soil fills the bag, so its size follows from soilbag.bag_b and bag_h"),
                        ));
                    }
                }
            }
            sec.apply(&mut c);
            if let Some(seed) = f.seed {
                c.soil.seed = seed;
            }
            c.validate().map_err(lab)?;
            // The soil as `build_soilbag` will pack it: the inside of the bag.
            let mut soil = c.soil.clone();
            let band = if c.with_bag { 4.0 * c.bag_disk_radius } else { 0.0 };
            soil.width = c.bag_b - band;
            soil.height = c.bag_h - band;
            soil.validate()
                .map_err(|e| match e {
                    Error::InvalidInput { field, value, allowed } if field.starts_with("specimen.width") => {
                        Error::invalid(
                            "bag_b",
                            c.bag_b,
                            format!("larger than the bag's band 4 x bag_disk_radius ({value} m inside: {allowed})"),
                        )
                    }
                    Error::InvalidInput { field, value, allowed } if field.starts_with("specimen.height") => {
                        Error::invalid(
                            "bag_h",
                            c.bag_h,
                            format!("larger than the bag's band 4 x bag_disk_radius ({value} m inside: {allowed})"),
                        )
                    }
                    e => e,
                })
                .map_err(lab)?;
            porosity_floor(c.soil.porosity, "specimen.porosity").map_err(lab)?;
            TestConfig::Soilbag(c, sec.contrast.unwrap_or(false))
        }
    })
}
