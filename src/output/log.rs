//! The run folder's `log.txt`: everything a command prints while it runs there, the
//! results table and the progress lines as a redirected stderr gets them (never a
//! terminal's redrawn bars). [`crate::outln`] and [`crate::errln`] print a line and log it.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::{Error, Result};

/// The log file's name in a run folder.
pub const LOG_FILE: &str = "log.txt";

static LOG: Mutex<Option<(PathBuf, File)>> = Mutex::new(None);

/// Logs every line printed from now on into `dir/log.txt`: a new file, or with `append`
/// (a resumed run) after what it holds. A log already open is closed.
pub fn open(dir: &Path, append: bool) -> Result<PathBuf> {
    let path = dir.join(LOG_FILE);
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let file = std::fs::OpenOptions::new()
        .create(true)
        .write(true)
        .append(append)
        .truncate(!append)
        .open(&path)
        .map_err(|e| Error::io(&path, e))?;
    if let Ok(mut log) = LOG.lock() {
        *log = Some((path.clone(), file));
    }
    Ok(path)
}

/// Stops logging; returns the file that was logged to, if one was.
pub fn close() -> Option<PathBuf> {
    LOG.lock().ok().and_then(|mut l| l.take()).map(|(p, _)| p)
}

/// Appends `line` to the log, if one is open (a failed write is not the run's failure).
pub fn log_line(line: &str) {
    if let Ok(mut log) = LOG.lock() {
        if let Some((_, f)) = log.as_mut() {
            let _ = writeln!(f, "{line}");
        }
    }
}

/// Prints `line` on stdout and logs it.
pub fn print_line(line: &str) {
    let _ = writeln!(std::io::stdout().lock(), "{line}");
    log_line(line);
}

/// Prints `line` on stderr and logs it.
pub fn eprint_line(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
    log_line(line);
}

/// `println!` that also writes the line into the run's `log.txt` ([`crate::output::log`]).
#[macro_export]
macro_rules! outln {
    () => {
        $crate::output::log::print_line("")
    };
    ($($arg:tt)*) => {
        $crate::output::log::print_line(&format!($($arg)*))
    };
}

/// `eprintln!` that also writes the line into the run's `log.txt` ([`crate::output::log`]).
#[macro_export]
macro_rules! errln {
    () => {
        $crate::output::log::eprint_line("")
    };
    ($($arg:tt)*) => {
        $crate::output::log::eprint_line(&format!($($arg)*))
    };
}
