//! The one error type of the library: bad input and unstable runs.

use std::fmt;

/// Everything that can go wrong in building or running a model.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// An input value outside its allowed range.
    InvalidInput {
        /// Which field, e.g. `particles[3].radius`.
        field: String,
        /// The value given.
        value: String,
        /// What is allowed, e.g. `> 0`.
        allowed: String,
    },
    /// The run became unstable: the named particle misbehaved at the named step.
    Unstable {
        /// The particle index.
        particle: usize,
        /// The step number.
        step: u64,
        /// The simulated time (s).
        time: f64,
        /// What happened.
        what: String,
        /// The likely cause and what to change.
        hint: String,
    },
    /// A test could not reach what was asked of it (for example a porosity).
    NotReached {
        /// What was asked.
        what: String,
        /// What was obtained and why.
        detail: String,
        /// The input setting that decides whether it can be reached, by its field path in
        /// the test's configuration (`specimen.porosity`), if one does: where a tool
        /// points the user.
        setting: Option<&'static str>,
    },
    /// Reading or writing a file failed.
    Io {
        /// The path.
        path: String,
        /// The message of the operating system or encoder.
        message: String,
    },
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An [`Error::InvalidInput`] from displayable parts.
    pub fn invalid(field: impl Into<String>, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        Error::InvalidInput { field: field.into(), value: value.to_string(), allowed: allowed.into() }
    }

    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl AsRef<std::path::Path>, err: impl fmt::Display) -> Self {
        Error::Io { path: path.as_ref().display().to_string(), message: err.to_string() }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidInput { field, value, allowed } => {
                write!(f, "invalid input: {field} = {value}; allowed: {allowed}")
            }
            Error::Unstable { particle, step, time, what, hint } => {
                write!(f, "unstable run: particle {particle} at step {step} (t = {time:.6e} s): {what}; {hint}")
            }
            Error::NotReached { what, detail, .. } => write!(f, "could not reach {what}: {detail}"),
            Error::Io { path, message } => write!(f, "{path}: {message}"),
        }
    }
}

impl std::error::Error for Error {}

/// Checks that `value` is finite and `> 0`.
pub fn check_positive(field: impl Into<String>, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, value, "a finite number > 0"))
    }
}

/// Checks that `value` is finite and `>= 0`.
pub fn check_non_negative(field: impl Into<String>, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, value, "a finite number >= 0"))
    }
}

/// Checks that `value` is finite.
pub fn check_finite(field: impl Into<String>, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(field, value, "a finite number"))
    }
}
