//! A sweep's `summary.csv`: one row per run and per case (a confining pressure, say), every
//! column named with its unit: a swept key gets the unit docs/EXPERIMENTS.md gives it
//! (`soilbag.bond.tensile_strength_n_per_m`), and a summary's list (one value per
//! pressure) is spread over the rows, not over columns `key[0]`, `key[1]`.

use std::path::Path;

use serde_json::Value;

/// The reference page of the experiment keys, whose tables give each key's unit (a test
/// keeps it complete: `tests/experiment_docs.rs`).
const KEYS_PAGE: &str = include_str!("../../docs/EXPERIMENTS.md");

/// The unit of the dotted experiment key `key` (list elements under `key[]` are the list's),
/// as docs/EXPERIMENTS.md writes it (`N/m`, `kPa`, `1/s`); `None` for a key without one
/// (`—`) or unknown.
pub fn unit_of(key: &str) -> Option<&'static str> {
    let key = key.trim_end_matches("[]");
    let mut sections: Vec<String> = Vec::new();
    for line in KEYS_PAGE.lines() {
        if line.starts_with('#') {
            sections = if line.contains("Top level") { vec![String::new()] } else { Vec::new() };
            let mut rest = line;
            while let Some(k) = rest.find("`[") {
                let after = &rest[k + 1..];
                let Some(end) = after.find("]`") else { break };
                sections.push(after[..end + 1].trim_start_matches('[').trim_end_matches(']').to_string());
                rest = &after[end + 2..];
            }
            continue;
        }
        let Some(row) = line.strip_prefix("| `") else { continue };
        let Some(name) = row.split('`').next() else { continue };
        let cells: Vec<&str> = line.split(" | ").collect();
        let matches = sections.iter().any(|s| if s.is_empty() { key == name } else { key == format!("{s}.{name}") });
        if matches && cells.len() >= 4 {
            let unit = cells[2].trim();
            return (!unit.is_empty() && unit != "—" && unit != "-").then_some(unit);
        }
    }
    None
}

/// `unit` as the suffix of a column name, as the other columns carry theirs: `N/m` gives
/// `n_per_m`, `kPa` `kpa`, `1/s` `per_s`, `kg/m³` `kg_per_m3`.
pub fn unit_suffix(unit: &str) -> String {
    let u = unit.trim().strip_prefix("1/").map_or(unit.to_string(), |rest| format!("per_{rest}"));
    u.replace('/', "_per_").replace('²', "2").replace('³', "3").replace(['·', ' '], "_").to_lowercase()
}

/// The column of the swept key `key`: the key, with its unit as a suffix unless its name
/// ends with it already (`confining_kpa`).
pub fn key_column(key: &str) -> String {
    match unit_of(key).map(unit_suffix) {
        Some(s) if !key.ends_with(&format!("_{s}")) => format!("{key}_{s}"),
        _ => key.to_string(),
    }
}

/// A value as one CSV cell: a number at full precision (integers as integers), a string as
/// it is, anything else as JSON.
fn cell(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => String::new(),
        Some(Value::String(s)) => s.clone(),
        Some(other) => other.to_string(),
    }
}

/// The rows of one run of a sweep: its swept `values` (key and value) and its summary's
/// `headline` fields; a field that is a list (one value per case) gives its `i`-th value to
/// the `i`-th row, a single value is on every row.
pub fn run_rows(values: &[(String, Value)], headline: &[&str], summary: &Value) -> Vec<Vec<(String, String)>> {
    let lists = headline.iter().filter_map(|h| summary.get(*h).and_then(Value::as_array).map(Vec::len));
    let n = lists.max().unwrap_or(1).max(1);
    (0..n)
        .map(|i| {
            let mut row: Vec<(String, String)> = values.iter().map(|(k, v)| (key_column(k), cell(Some(v)))).collect();
            for h in headline {
                let v = summary.get(*h);
                let v = match v {
                    Some(Value::Array(a)) => a.get(i),
                    other => other,
                };
                row.push((h.to_string(), cell(v)));
            }
            row
        })
        .collect()
}

/// Writes the sweep's rows: the columns are every key of any row, in the order first seen;
/// a row without one leaves its cell empty.
pub fn write_sweep_csv(path: &Path, rows: &[Vec<(String, String)>]) -> Result<(), String> {
    let mut columns: Vec<&str> = Vec::new();
    for (k, _) in rows.iter().flatten() {
        if !columns.contains(&k.as_str()) {
            columns.push(k);
        }
    }
    let mut w = csv::Writer::from_path(path).map_err(|e| e.to_string())?;
    w.write_record(&columns).map_err(|e| e.to_string())?;
    for r in rows {
        let cells = columns.iter().map(|c| r.iter().find(|(k, _)| k == c).map(|(_, v)| v.as_str()).unwrap_or(""));
        w.write_record(cells).map_err(|e| e.to_string())?;
    }
    w.flush().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn swept_keys_get_the_unit_of_the_reference_page() {
        assert_eq!(unit_of("soilbag.bond.tensile_strength"), Some("N/m"));
        assert_eq!(key_column("soilbag.bond.tensile_strength"), "soilbag.bond.tensile_strength_n_per_m");
        assert_eq!(key_column("soil_biaxial.loading.strain_rate"), "soil_biaxial.loading.strain_rate_per_s");
        assert_eq!(key_column("soil_biaxial.confining_kpa"), "soil_biaxial.confining_kpa");
        assert_eq!(key_column("soilbag.soil.density"), "soilbag.soil.density_kg_per_m3");
        assert_eq!(key_column("seed"), "seed");
    }

    #[test]
    fn a_list_per_pressure_is_spread_over_rows_not_over_indexed_columns() {
        let s = json!({"confining_kpa": [25.0, 50.0], "sigma1_at_break_kpa": [60.0, 110.0], "phi_deg": 16.0});
        let rows = run_rows(
            &[("soilbag.bond.tensile_strength".into(), json!(400.0))],
            &["confining_kpa", "sigma1_at_break_kpa", "phi_deg"],
            &s,
        );
        assert_eq!(rows.len(), 2);
        let at = |r: &Vec<(String, String)>, k: &str| r.iter().find(|(c, _)| c == k).map(|(_, v)| v.clone());
        assert_eq!(at(&rows[1], "confining_kpa").as_deref(), Some("50.0"));
        assert_eq!(at(&rows[1], "sigma1_at_break_kpa").as_deref(), Some("110.0"));
        assert_eq!(at(&rows[0], "phi_deg").as_deref(), Some("16.0"));
        assert_eq!(at(&rows[0], "soilbag.bond.tensile_strength_n_per_m").as_deref(), Some("400.0"));
        assert!(rows.iter().flatten().all(|(c, _)| !c.contains('[')));
    }
}
