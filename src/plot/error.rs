//! Why a plot could not be produced, and the drawing errors behind it.

use std::fmt;
use std::path::PathBuf;

use plotters::prelude::DrawingAreaErrorKind;

/// Why a plot could not be produced.
#[derive(Debug, Clone, PartialEq)]
pub enum PlotError {
    /// There is nothing to draw (no series, or a series without points).
    Empty(String),
    /// A coordinate or value is NaN or infinite.
    NonFinite(String),
    /// An argument is out of range (image size, axis range, column count, file name).
    InvalidInput(String),
    /// The embedded font could not be registered.
    Font(String),
    /// Drawing or writing the image failed.
    Draw {
        /// The file being written (`<memory>` for in-memory renders).
        path: PathBuf,
        /// The underlying plotters / image error.
        message: String,
    },
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::Empty(m) => write!(f, "nothing to plot: {m}"),
            PlotError::NonFinite(m) => write!(f, "non-finite data: {m}"),
            PlotError::InvalidInput(m) => write!(f, "invalid plot input: {m}"),
            PlotError::Font(m) => write!(f, "font error: {m}"),
            PlotError::Draw { path, message } => {
                write!(f, "failed to draw {}: {message}", path.display())
            }
        }
    }
}

impl std::error::Error for PlotError {}

/// Internal drawing result: plotters errors flattened to a message, given a
/// path later.
pub(super) type DrawResult = Result<(), String>;

pub(super) fn de<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}
