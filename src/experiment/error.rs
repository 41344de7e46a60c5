//! What goes wrong with an experiment: a mistake in the file (located by file, line and
//! key), a refused command, or a failed run, with the exit code and advice for each; and
//! how a lab test's error about a field is located in the file.

use std::fmt;

use super::{Source, SweepKey};
use crate::error::Error;
use crate::lab::TestKind;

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
        TestKind::StackedShear => format!(
            "lower {s}.shear_speed or {s}.bag.loading.servo_max_speed, or raise {s}.bag.loading.local_damping (< 1)"
        ),
        TestKind::SoilbagWall => {
            format!("lower {s}.bag.loading.servo_max_speed, or raise {s}.bag.loading.local_damping (< 1)")
        }
    }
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
        TestKind::StackedShear | TestKind::SoilbagWall => {
            // The bag's own build and loading name their fields as the soilbag test does,
            // without the `bag.` they sit under here.
            let field = match field.split('.').next() {
                Some("specimen" | "grading" | "loading") => format!("bag.{field}"),
                _ => field.to_string(),
            };
            if let Some(rest) = field.strip_prefix("bag.specimen.") {
                format!("bag.soil.{rest}")
            } else if let Some(rest) = field.strip_prefix("bag.grading.") {
                format!("bag.soil.grading.{rest}")
            } else {
                field
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bag_fields_of_the_stacked_tests_are_found_under_their_bag() {
        // A consolidation's step budget, as `lab::compression::consolidate` names it.
        let budget = "loading.max_consolidation_steps";
        assert_eq!(toml_key(TestKind::Soilbag, budget), "soilbag.loading.max_consolidation_steps");
        assert_eq!(toml_key(TestKind::StackedShear, budget), "stacked_shear.bag.loading.max_consolidation_steps");
        assert_eq!(toml_key(TestKind::SoilbagWall, budget), "soilbag_wall.bag.loading.max_consolidation_steps");
        assert_eq!(toml_key(TestKind::StackedShear, "specimen.porosity"), "stacked_shear.bag.soil.porosity");
        assert_eq!(toml_key(TestKind::StackedShear, "bag.grading.dmin"), "stacked_shear.bag.soil.grading.dmin");
        assert_eq!(toml_key(TestKind::StackedShear, "sigma_v_kpa[2]"), "stacked_shear.sigma_v_kpa");
    }
}
