//! JSON files: pretty summaries, and floats that may be NaN read back.

use std::path::Path;

use crate::error::{Error, Result};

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
