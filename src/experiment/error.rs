//! What goes wrong with an experiment: a mistake in the file (located by file, line and
//! key), a refused command, or a failed run, with the exit code and advice for each; and
//! how a lab test's error about a field is located in the file.

use std::fmt;

use super::{Source, SweepKey};
use crate::error::Error;
use crate::lab::{dispatch, LabTest, TestKind, TestVisitor};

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
    /// An experiment file that could not be read (missing, unreadable).
    File(InputError),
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
            ExperimentError::File(_) => 1,
            ExperimentError::Run(r) if matches!(r.error, Error::Io { .. }) => 1,
            ExperimentError::Run(_) => 3,
        }
    }
}

impl fmt::Display for ExperimentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExperimentError::Input(e) | ExperimentError::File(e) => write!(f, "{e}"),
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
    struct Advice;
    impl TestVisitor for Advice {
        type Output = String;
        fn visit<T: LabTest>(self) -> String {
            T::stability_advice()
        }
    }
    dispatch(test, Advice)
}

/// The experiment-file key of a field that test `test`'s checks and runs name
/// ([`LabTest::key_of`]), under its section and without any `[k]` index.
fn key_of(test: TestKind, field: &str) -> String {
    struct KeyOf<'a>(&'a str);
    impl TestVisitor for KeyOf<'_> {
        type Output = String;
        fn visit<T: LabTest>(self) -> String {
            format!("{}.{}", T::NAME, T::key_of(self.0))
        }
    }
    dispatch(test, KeyOf(field.split('[').next().unwrap_or(field)))
}

/// An [`InputError`] for a lab error about `field`, located in the file (at the sweep entry
/// if the key is swept).
pub fn locate(source: &Source, test: TestKind, sweep: &[SweepKey], error: &Error) -> Option<InputError> {
    let (field, message) = match error {
        Error::InvalidInput { field, value, allowed } => {
            let key = key_of(test, field);
            let index = field.find('[').map(|k| &field[k..]).unwrap_or("");
            (key.clone(), format!("{key}{index} = {value}: allowed {allowed}"))
        }
        Error::NotReached { what, detail, setting: Some(setting) } => {
            let key = key_of(test, setting);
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
