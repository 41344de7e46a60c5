//! Progress of long runs on stderr: a bar per case on a terminal, sparse lines in a log,
//! both with the same text: the phase, the status, the time elapsed and the time left
//! ([`TimeLeft`]). The lines also go to the run's `log.txt` ([`super::log`]).

use std::collections::HashMap;
use std::fmt;
use std::sync::Mutex;
use std::time::Instant;

/// Seconds between progress lines when stderr is not a terminal (a log file), and in
/// `log.txt`: sparse, so that a run of hours writes a page, not thousands of lines.
pub const PLAIN_PROGRESS_SECONDS: f64 = 60.0;

/// Steps of the progress bar's scale (its 100%).
const BAR_STEPS: u64 = 1000;

/// The longest time over which the time left may change by a factor e (s): hours left can
/// double in about 80 s, not jump to weeks in seconds. A shorter time left settles faster,
/// over a quarter of itself (at least 5 s): see [`max_factor`].
pub const TIME_LEFT_SETTLING_SECONDS: f64 = 120.0;

/// The most the time left may change by (a factor, either way) over `dt` seconds from a
/// value that says `left` seconds.
pub fn max_factor(left: f64, dt: f64) -> f64 {
    let settling = (0.25 * left).clamp(5.0, TIME_LEFT_SETTLING_SECONDS);
    (dt.max(0.0) / settling).exp()
}

/// The bars of the cases running at once, one line each, redrawn in place.
fn bars() -> &'static indicatif::MultiProgress {
    static BARS: std::sync::OnceLock<indicatif::MultiProgress> = std::sync::OnceLock::new();
    BARS.get_or_init(indicatif::MultiProgress::new)
}

/// The pre-run estimates of the cases (s of the part whose pace counts), by progress label.
fn expected() -> &'static Mutex<HashMap<String, f64>> {
    static EXPECTED: std::sync::OnceLock<Mutex<HashMap<String, f64>>> = std::sync::OnceLock::new();
    EXPECTED.get_or_init(Default::default)
}

/// Tells that the case whose progress lines are labelled `label` is expected to take
/// `seconds` from the start of the part whose pace counts ([`Progress::starting_at`]) to its
/// end: its time left starts there and is refined from the run's own pace.
pub fn expect(label: &str, seconds: f64) {
    if seconds.is_finite() && seconds > 0.0 {
        if let Ok(mut m) = expected().lock() {
            m.insert(label.to_string(), seconds);
        }
    }
}

/// What a run is doing, shown in its progress lines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Building the scene (a packing, bags).
    Building,
    /// Consolidating to the confining pressure, or settling under the first load.
    Consolidating,
    /// Compressing (a biaxial test).
    Compressing,
    /// Compressing on after the first bond break, to show the drop.
    AfterTheBreak,
    /// Pulling (the tensile test).
    Pulling,
    /// Shearing (friction, stacked shear).
    Shearing,
    /// Loading (the wall).
    Loading,
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Phase::Building => "building",
            Phase::Consolidating => "consolidating",
            Phase::Compressing => "compressing",
            Phase::AfterTheBreak => "after the break",
            Phase::Pulling => "pulling",
            Phase::Shearing => "shearing",
            Phase::Loading => "loading",
        })
    }
}

/// The time left of a run, anchored to its pre-run estimate and refined from its own pace:
/// the estimate's time left and the measured pace's (the mean since the start) are blended,
/// the measured weighted by the fraction done or by the time run against the estimate's,
/// whichever is more; and the value shown moves by at most [`max_factor`] from what the
/// last one said, less the time since.
#[derive(Clone, Debug, Default)]
pub struct TimeLeft {
    /// The pre-run estimate of the whole counted part (s).
    estimate: Option<f64>,
    /// The last value given (s left), and when (s since the start of the counted part).
    last: Option<(f64, f64)>,
}

impl TimeLeft {
    /// A time left anchored to `estimate` (s for the whole counted part), if known.
    pub fn new(estimate: Option<f64>) -> Self {
        TimeLeft { estimate: estimate.filter(|s| s.is_finite() && *s > 0.0), last: None }
    }

    /// The time left (s) at `t` seconds since the counted part started, with `done` (0..1)
    /// of it done; `None` while nothing tells (no estimate and nothing done yet).
    pub fn at(&mut self, t: f64, done: f64) -> Option<f64> {
        let done = done.clamp(0.0, 1.0);
        // The pace of the first half percent or two seconds says little.
        let measured = (done > 0.005 && t > 2.0).then(|| t * (1.0 - done) / done);
        let prior = self.estimate.map(|e| e * (1.0 - done));
        let raw = match (prior, measured) {
            (Some(p), Some(m)) => {
                // The measured pace counts as much as the part done, or as the time run
                // against the estimate's, whichever is more: a wrong estimate fades too.
                let w = done.max(t / (t + self.estimate.unwrap_or(t)));
                (1.0 - w) * p + w * m
            }
            (Some(p), None) => p,
            (None, Some(m)) => m,
            (None, None) => return self.last.map(|(left, at)| (left - (t - at)).max(0.0)),
        };
        let shown = match self.last {
            Some((left, at)) if t > at => {
                // What the last value says now, and how far it may move from there.
                let expected = (left - (t - at)).max(1.0);
                let factor = max_factor(expected, t - at);
                raw.clamp(expected / factor, expected * factor)
            }
            Some((left, _)) => left,
            None => raw,
        };
        self.last = Some((shown, t));
        Some(shown)
    }
}

/// A duration for people: `42 s`, `12 min`, `3.4 h`, `2.5 d`.
pub fn human_duration(seconds: f64) -> String {
    if seconds < 90.0 {
        format!("{seconds:.0} s")
    } else if seconds < 5400.0 {
        format!("{:.0} min", seconds / 60.0)
    } else if seconds < 2.0 * 86400.0 {
        format!("{:.1} h", seconds / 3600.0)
    } else {
        format!("{:.1} d", seconds / 86400.0)
    }
}

/// Progress of a long run on stderr: a bar per case redrawn in place on a terminal,
/// otherwise a plain line every [`PLAIN_PROGRESS_SECONDS`]; the text is the same (the
/// phase, the status, the time elapsed and left), and `log.txt` gets the plain lines.
pub struct Progress {
    label: String,
    start: Instant,
    last: Instant,
    last_plain: Instant,
    quiet: bool,
    phase: Phase,
    /// The fraction last reported.
    fraction: f64,
    /// The fraction done and the time from which the pace is measured: the start, or for
    /// a resumed run its first report (`None` until then).
    baseline: Option<(f64, Instant)>,
    left: TimeLeft,
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    /// A progress reporter, in [`Phase::Building`]; `quiet` silences it (tests). Its time
    /// left is anchored to the estimate given for `label` by [`expect`], if any.
    pub fn new(label: impl Into<String>, quiet: bool) -> Progress {
        use std::io::IsTerminal;
        let now = Instant::now();
        let label = label.into();
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let style = indicatif::ProgressStyle::with_template("[{prefix}] [{bar:20}] {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("#>.");
            let b = bars().add(indicatif::ProgressBar::new(BAR_STEPS).with_style(style).with_prefix(label.clone()));
            b.enable_steady_tick(std::time::Duration::from_secs(1));
            b
        });
        let estimate = expected().lock().ok().and_then(|m| m.get(&label).copied());
        let mut p = Progress {
            label,
            start: now,
            last: now,
            last_plain: now,
            quiet,
            phase: Phase::Building,
            fraction: 0.0,
            baseline: Some((0.0, now)),
            left: TimeLeft::new(estimate),
            bar,
        };
        p.show(0.0, String::new(), false);
        p
    }

    /// Tells that the part of the run whose pace counts starts here, at `fraction` (after a
    /// compression's building and consolidation, or where a resumed run left off): the time
    /// left is estimated from the pace after its first report (whose fraction may be
    /// computed otherwise than `fraction`).
    pub fn starting_at(&mut self, fraction: f64) {
        self.baseline = None;
        self.fraction = fraction;
        if let Some(b) = &self.bar {
            b.set_position((fraction.clamp(0.0, 1.0) * BAR_STEPS as f64) as u64);
        }
    }

    /// Tells what the run is doing from now on; a new phase is shown at once.
    pub fn phase(&mut self, phase: Phase) {
        if phase != self.phase {
            self.phase = phase;
            if !self.quiet {
                self.show(self.fraction, String::new(), true);
            }
        }
    }

    /// Reports that `fraction` (0..1) is done, with a short status text.
    pub fn update(&mut self, fraction: f64, status: impl FnOnce() -> String) {
        if self.quiet {
            return;
        }
        self.fraction = fraction;
        let bar_due = self.bar.is_some() && self.last.elapsed().as_secs_f64() >= 0.2;
        let plain_due = self.last_plain.elapsed().as_secs_f64() >= PLAIN_PROGRESS_SECONDS;
        if !bar_due && !plain_due {
            // The baseline is still taken at the first report.
            self.baseline.get_or_insert((fraction, Instant::now()));
            return;
        }
        self.show(fraction, status(), plain_due);
    }

    /// The text of a progress line after the label: percent, phase, status, elapsed, left.
    fn text(&mut self, fraction: f64, status: &str) -> String {
        let now = Instant::now();
        let (f0, t0) = *self.baseline.get_or_insert((fraction, now));
        let counting = !matches!(self.phase, Phase::Building | Phase::Consolidating);
        let left = if counting {
            let done = if f0 < 1.0 { (fraction - f0) / (1.0 - f0) } else { 1.0 };
            self.left.at(now.duration_since(t0).as_secs_f64(), done)
        } else {
            None
        };
        let left = match (counting, left) {
            (_, Some(s)) => format!("about {} left", human_duration(s)),
            (false, None) => match self.left.estimate {
                Some(e) => format!("then about {} of {}", human_duration(e), self.main_part()),
                None => format!("time left known once {} starts", self.main_part()),
            },
            (true, None) => "time left not known yet".to_string(),
        };
        let status = if status.is_empty() { String::new() } else { format!(" {status},") };
        format!(
            "{:5.1}%  {}:{status} elapsed {}, {left}",
            100.0 * fraction.clamp(0.0, 1.0),
            self.phase,
            human_duration(self.start.elapsed().as_secs_f64())
        )
    }

    /// The part whose pace counts, for a line before it starts.
    fn main_part(&self) -> &'static str {
        "loading"
    }

    /// Shows the line: on the bar (a terminal), and as a plain line when `plain` (on
    /// stderr when it is not a terminal, and in `log.txt`).
    fn show(&mut self, fraction: f64, status: String, plain: bool) {
        if self.quiet {
            return;
        }
        let text = self.text(fraction, &status);
        if let Some(b) = &self.bar {
            self.last = Instant::now();
            b.set_position((fraction.clamp(0.0, 1.0) * BAR_STEPS as f64) as u64);
            b.set_message(text.clone());
        }
        if plain {
            self.last_plain = Instant::now();
            let line = format!("[{}] {text}", self.label);
            if self.bar.is_none() {
                super::log::eprint_line(&line);
            } else {
                super::log::log_line(&line);
            }
        }
    }

    /// Prints a line that belongs with this run (above the bars on a terminal).
    pub fn note(&self, text: &str) {
        if self.quiet {
            return;
        }
        let line = format!("[{}] {text}", self.label);
        match &self.bar {
            Some(_) => {
                bars().println(&line).unwrap_or(());
                super::log::log_line(&line);
            }
            None => super::log::eprint_line(&line),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The time left given every `dt` seconds over a run whose pace follows `rate(t)`
    /// (fraction per second), until it is done.
    fn history(estimate: Option<f64>, dt: f64, rate: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
        let mut left = TimeLeft::new(estimate);
        let (mut t, mut done, mut out) = (0.0, 0.0, Vec::new());
        while done < 1.0 && t < 1e7 {
            t += dt;
            done = (done + rate(t) * dt).min(1.0);
            if let Some(s) = left.at(t, done) {
                out.push((t, s));
            }
        }
        out
    }

    /// The largest change between two values of `h`, over what [`max_factor`] allows.
    fn largest_jump(h: &[(f64, f64)]) -> f64 {
        h.windows(2)
            .map(|w| {
                let (dt, expected) = (w[1].0 - w[0].0, (w[0].1 - (w[1].0 - w[0].0)).max(1.0));
                (w[1].1 / expected).max(expected / w[1].1) / max_factor(expected, dt)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn hours_left_cannot_become_weeks_in_half_a_minute() {
        assert!(max_factor(11.0 * 3600.0, 30.0) < 1.3);
        assert!(max_factor(11.0 * 3600.0, 60.0) < 1.7);
    }

    #[test]
    fn a_pace_that_collapses_moves_the_time_left_smoothly_not_by_jumps() {
        // Estimated 6 h; the first minute runs fast, then the pace drops a hundredfold (the
        // jump the issue saw: 11 h to 5 weeks in 30 s).
        let rate = |t: f64| if t < 60.0 { 1.0 / 600.0 } else { 1.0 / (6.0 * 3600.0) / 100.0 };
        for dt in [1.0, 30.0, 60.0] {
            let h = history(Some(6.0 * 3600.0), dt, rate);
            assert!(largest_jump(&h) <= 1.000_001, "dt {dt}: jump {} of the allowed", largest_jump(&h));
            // It still gets there: after an hour it says more than the estimate alone, and
            // after ten days it is within 30% of the truth.
            let at = |when: f64| h.iter().find(|(t, _)| *t >= when).unwrap().1;
            let done_1h = 0.1 + (3600.0 - 60.0) / (6.0 * 3600.0 * 100.0);
            assert!(at(3600.0) > 1.05 * 6.0 * 3600.0 * (1.0 - done_1h), "dt {dt}: {}", at(3600.0));
            let ten_days = 864_000.0;
            let done = 0.1 + (ten_days - 60.0) / (6.0 * 3600.0 * 100.0);
            let truth = (1.0 - done) * 6.0 * 3600.0 * 100.0;
            assert!((at(ten_days) - truth).abs() < 0.3 * truth, "dt {dt}: {} against {truth}", at(ten_days));
        }
    }

    #[test]
    fn a_steady_pace_off_the_estimate_converges_to_the_truth() {
        // Estimated 1 h, the run takes 2 h at a steady pace.
        let h = history(Some(3600.0), 10.0, |_| 1.0 / 7200.0);
        assert!((h[0].1 - 3600.0).abs() < 60.0, "starts at the estimate: {}", h[0].1);
        let error = |when: f64| {
            let (t, s) = h.iter().find(|(t, _)| *t >= when).copied().unwrap();
            (s - (7200.0 - t)).abs() / (7200.0 - t)
        };
        assert!(error(3600.0) < 0.3, "half-way off by {}", error(3600.0));
        assert!(error(5400.0) < error(3600.0) && error(6300.0) < 0.1, "{} {}", error(5400.0), error(6300.0));
        assert!(largest_jump(&h) <= 1.000_001);
    }

    #[test]
    fn without_an_estimate_the_first_report_says_nothing_and_then_the_pace_tells() {
        let mut left = TimeLeft::new(None);
        assert_eq!(left.at(0.0, 0.0), None);
        assert_eq!(left.at(1.0, 0.001), None);
        let s = left.at(100.0, 0.1).unwrap();
        assert!((s - 900.0).abs() < 1e-9, "{s}");
    }

    #[test]
    fn durations_read_as_people_say_them() {
        assert_eq!(human_duration(42.0), "42 s");
        assert_eq!(human_duration(720.0), "12 min");
        assert_eq!(human_duration(3.4 * 3600.0), "3.4 h");
        assert_eq!(human_duration(5.0 * 86400.0), "5.0 d");
    }
}
