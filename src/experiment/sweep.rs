//! The `[sweep]` table: its keys checked and located, and the dotted keys it sets in a copy
//! of the file for each run.

use super::{InputError, Source};
use crate::experiment::file::ExperimentFile;

/// Most runs one sweep may ask for.
pub const MAX_POINTS: usize = 256;

/// Keys whose value is a list, where a swept single value stands for a list of one.
const LIST_KEYS: [&str; 3] = ["confining_kpa", "normal_forces", "bag_types"];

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

/// The swept keys of `[sweep]`, checked: each a key of this file's test with a non-empty
/// list of values, and not too many combinations.
pub(super) fn sweep_keys(source: &Source, file: &ExperimentFile) -> Result<Vec<SweepKey>, InputError> {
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
pub(super) fn set_path(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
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
