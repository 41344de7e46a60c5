//! The report's checks: a quantity on each engine against the paper or the theory, with a
//! tolerance, a status and the difference between the engines.

use super::runs::{csv_identical, Pair};
use super::ENGINE_TOLERANCE;

/// Pass, fail or not run.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Status {
    /// Every engine that ran meets the tolerance.
    Pass,
    /// Some engine misses it.
    Fail,
    /// No engine ran the test.
    NotRun,
}

impl Status {
    pub(super) fn text(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "**FAIL**",
            Status::NotRun => "not run",
        }
    }
}

/// One row of a check table.
pub struct Check {
    /// Short id (`S1`, `T2`, ...).
    pub id: String,
    /// What is checked.
    pub what: String,
    /// The paper's value or the theory.
    pub expected: String,
    /// The engines' values.
    pub values: [Option<f64>; 2],
    /// The tolerance, in words.
    pub tolerance: String,
    /// The outcome.
    pub status: Status,
    pub(super) digits: usize,
    /// Shown instead of the engine difference computed from `values`.
    pub(super) difference: Option<String>,
}

impl Check {
    pub(super) fn new(
        id: &str,
        what: impl Into<String>,
        expected: impl Into<String>,
        values: [Option<f64>; 2],
        digits: usize,
        tolerance: impl Into<String>,
        pass: impl Fn(f64) -> bool,
    ) -> Check {
        let known: Vec<f64> = values.iter().flatten().copied().collect();
        let status = if known.is_empty() {
            Status::NotRun
        } else if known.iter().all(|&v| pass(v)) {
            Status::Pass
        } else {
            Status::Fail
        };
        Check {
            id: id.into(),
            what: what.into(),
            expected: expected.into(),
            values,
            tolerance: tolerance.into(),
            status,
            digits,
            difference: None,
        }
    }

    pub(super) fn row(&self) -> String {
        let missing = if self.difference.is_some() { "—" } else { "not run" };
        let v = |x: Option<f64>| x.map(|x| format!("{x:.*}", self.digits)).unwrap_or_else(|| missing.into());
        format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
            self.id,
            self.what,
            self.expected,
            v(self.values[0]),
            v(self.values[1]),
            self.difference.clone().unwrap_or_else(|| engine_difference(self.values)),
            self.tolerance,
            self.status.text()
        )
    }
}

/// Relative difference between the engines' values, in words.
fn engine_difference(v: [Option<f64>; 2]) -> String {
    match v {
        [Some(a), Some(b)] if a == b => "0 (identical)".into(),
        [Some(a), Some(b)] => format!("{:.2e}", relative_difference(a, b)),
        _ => "—".into(),
    }
}

fn relative_difference(a: f64, b: f64) -> f64 {
    let scale = a.abs().max(b.abs());
    if scale == 0.0 {
        0.0
    } else {
        (a - b).abs() / scale
    }
}

pub(super) const CHECK_HEADER: &str =
    "| id | check | paper / theory | reference | Rapier | engine difference | tolerance | result |\n\
                            |---|---|---|---|---|---|---|---|\n";

/// The engine-agreement row of a test: the largest relative difference over `quantities`
/// (each the pair of engine values), and whether the two runs' CSVs are the same bytes.
pub(super) fn agreement<S>(id: &str, test: &str, pair: &Pair<S>, quantities: &[[Option<f64>; 2]]) -> (Check, String) {
    let diffs: Vec<f64> = quantities
        .iter()
        .filter_map(|q| match q {
            [Some(a), Some(b)] => Some(relative_difference(*a, *b)),
            _ => None,
        })
        .collect();
    let both = pair.0.iter().all(|r| r.is_some()) && !diffs.is_empty();
    let worst = diffs.iter().copied().fold(0.0, f64::max);
    let mut c = Check::new(
        id,
        format!("{test}: largest engine difference over {} quantities", diffs.len()),
        "—",
        [None, None],
        0,
        format!("<= {:.0}%", 100.0 * ENGINE_TOLERANCE),
        |_| true,
    );
    c.status = if !both {
        Status::NotRun
    } else if worst <= ENGINE_TOLERANCE {
        Status::Pass
    } else {
        Status::Fail
    };
    let identical = match (&pair.0[0], &pair.0[1]) {
        (Some(a), Some(b)) => csv_identical(&a.dir, &b.dir),
        _ => None,
    };
    c.difference = Some(if both { format!("max {worst:.2e}") } else { "—".into() });
    let note = match identical {
        Some((n, same, only_one)) => format!(
            "the CSV files the two runs share ({n}) are {}byte-identical{}",
            if same { "" } else { "not all " },
            if only_one > 0 {
                format!("; {only_one} more are in one run only (not run on the other engine)")
            } else {
                String::new()
            }
        ),
        None => String::new(),
    };
    (c, note)
}
