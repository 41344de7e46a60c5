//! Progress of long runs on stderr: a bar per case on a terminal, sparse lines in a log.

use std::io::Write;
use std::time::Instant;

/// Seconds between progress lines when stderr is not a terminal (a log file): sparse, so
/// that a run of hours writes a page, not thousands of lines.
pub const PLAIN_PROGRESS_SECONDS: f64 = 60.0;

/// Steps of the progress bar's scale (its 100%).
const BAR_STEPS: u64 = 1000;

/// The bars of the cases running at once, one line each, redrawn in place.
fn bars() -> &'static indicatif::MultiProgress {
    static BARS: std::sync::OnceLock<indicatif::MultiProgress> = std::sync::OnceLock::new();
    BARS.get_or_init(indicatif::MultiProgress::new)
}

/// Progress of a long run on stderr: a bar per case with elapsed time, rate and time left,
/// redrawn in place on a terminal; otherwise a plain line every
/// [`PLAIN_PROGRESS_SECONDS`].
pub struct Progress {
    label: String,
    start: Instant,
    last: Instant,
    quiet: bool,
    /// The fraction done and the time from which the pace is measured: the start, or for
    /// a resumed run its first report (`None` until then).
    baseline: Option<(f64, Instant)>,
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    /// A progress reporter; `quiet` silences it (tests).
    pub fn new(label: impl Into<String>, quiet: bool) -> Progress {
        use std::io::IsTerminal;
        let now = Instant::now();
        let label = label.into();
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let style = indicatif::ProgressStyle::with_template(
                "[{prefix}] [{bar:20}] {percent:>3}%  {msg}  {elapsed_precise}, about {eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("#>.");
            let b = bars().add(indicatif::ProgressBar::new(BAR_STEPS).with_style(style).with_prefix(label.clone()));
            b.enable_steady_tick(std::time::Duration::from_secs(1));
            b
        });
        Progress { label, start: now, last: now, quiet, baseline: Some((0.0, now)), bar }
    }

    /// Tells that the part of the run whose pace counts starts here, at `fraction` (after a
    /// compression's building and consolidation, or where a resumed run left off): the time
    /// left is estimated from the pace after its first report (whose fraction may be
    /// computed otherwise than `fraction`).
    pub fn starting_at(&mut self, fraction: f64) {
        self.baseline = None;
        if let Some(b) = &self.bar {
            b.set_position((fraction.clamp(0.0, 1.0) * BAR_STEPS as f64) as u64);
            b.reset_eta();
        }
    }

    /// Reports that `fraction` (0..1) is done, with a short status text.
    pub fn update(&mut self, fraction: f64, status: impl FnOnce() -> String) {
        if self.quiet {
            return;
        }
        let (f0, t0) = *self.baseline.get_or_insert((fraction, Instant::now()));
        if let Some(b) = &self.bar {
            if self.last.elapsed().as_secs_f64() >= 0.2 {
                self.last = Instant::now();
                b.set_position((fraction.clamp(0.0, 1.0) * BAR_STEPS as f64) as u64);
                b.set_message(status());
            }
            return;
        }
        if self.last.elapsed().as_secs_f64() < PLAIN_PROGRESS_SECONDS {
            return;
        }
        self.last = Instant::now();
        let elapsed = self.start.elapsed().as_secs_f64();
        let done = fraction - f0;
        let left = if done > 1e-6 {
            format!("about {:.0} s left", t0.elapsed().as_secs_f64() * (1.0 - fraction) / done)
        } else {
            "time left not known yet".to_string()
        };
        let _ = writeln!(
            std::io::stderr().lock(),
            "[{}] {:5.1}%  {}  elapsed {:.0} s, {left}",
            self.label,
            100.0 * fraction,
            status(),
            elapsed,
        );
    }

    /// Prints a line that belongs with this run (above the bars on a terminal).
    pub fn note(&self, text: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(_) => bars().println(format!("[{}] {text}", self.label)).unwrap_or(()),
            None => {
                let _ = writeln!(std::io::stderr().lock(), "[{}] {text}", self.label);
            }
        }
    }

    /// Seconds since the start.
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

impl Drop for Progress {
    /// A finished (or failed) case leaves its last line on the terminal.
    fn drop(&mut self) {
        if let Some(b) = self.bar.take() {
            b.abandon();
        }
    }
}
