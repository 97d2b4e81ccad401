//! Progress of long commands on stderr, in one of two forms chosen once per command:
//!
//! - on a terminal, indicatif bars: one line per stage, several at once when stages run in
//!   parallel, redrawn in place;
//! - anywhere else (a CI log, a pipe, a file), where a bar cannot be redrawn, plain lines such
//!   as `[   42 s] fc 12/60 val 1.2e-3 best 1.1e-3`: one per stage when it starts, then at most
//!   one every [`LOG_EVERY`], and one when it finishes, so a long run is never silent for
//!   minutes and a log does not fill with redraws.

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::borrow::Cow;
use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Shortest interval between two plain progress lines of one stage.
pub const LOG_EVERY: Duration = Duration::from_secs(10);

/// A set of progress lines drawn together on stderr.
pub struct Bars {
    multi: MultiProgress,
    /// Plain lines instead of bars (stderr is not a terminal).
    plain: bool,
    start: Instant,
}

/// When a stage last printed a plain line, and whether it still may.
#[derive(Debug)]
struct Log {
    start: Instant,
    last: Option<Instant>,
    quiet: bool,
}

/// One stage's progress: a bar on a terminal, rate-limited plain lines elsewhere. Cloning
/// gives another handle to the same stage.
#[derive(Clone)]
pub struct Bar {
    bar: ProgressBar,
    log: Option<Arc<Mutex<Log>>>,
}

/// Whether a stage that last printed at `last` may print again at `now`.
fn due(last: Option<Instant>, now: Instant) -> bool {
    last.is_none_or(|t| now.duration_since(t) >= LOG_EVERY)
}

/// One plain progress line: elapsed time, stage, count (when the length is known) and message.
fn line(elapsed: Duration, prefix: &str, pos: u64, len: Option<u64>, msg: &str) -> String {
    // A message that repeats the stage name (`collect: 165 trajectories`) says it once.
    let msg = match msg.strip_prefix(prefix) {
        Some(rest) if !prefix.is_empty() => rest.trim_start_matches([':', ' ']),
        _ => msg,
    };
    let count = len.filter(|&l| l > 0).map(|l| format!("{pos}/{l}"));
    let mut parts = vec![format!("[{:>5.0} s]", elapsed.as_secs_f64())];
    parts.extend(
        [Some(prefix.to_string()), count, Some(msg.to_string())]
            .into_iter()
            .flatten()
            .filter(|p| !p.is_empty()),
    );
    parts.join(" ")
}

impl Bar {
    /// Print the stage's line now if `force`, or if it has been quiet for [`LOG_EVERY`].
    fn log(&self, force: bool) {
        let Some(log) = &self.log else { return };
        let mut log = log.lock().unwrap_or_else(|e| e.into_inner());
        let now = Instant::now();
        if log.quiet || !(force || due(log.last, now)) {
            return;
        }
        log.last = Some(now);
        let b = &self.bar;
        eprintln!(
            "{}",
            line(
                now.duration_since(log.start),
                &b.prefix(),
                b.position(),
                b.length(),
                &b.message()
            )
        );
    }

    pub fn set_length(&self, len: u64) {
        self.bar.set_length(len);
    }

    pub fn set_position(&self, pos: u64) {
        self.bar.set_position(pos);
        self.log(false);
    }

    /// `done` of `total` steps: the callbacks of collection and evaluation report both.
    pub fn set_progress(&self, done: usize, total: usize) {
        self.set_length(total as u64);
        self.set_position(done as u64);
    }

    pub fn set_message(&self, msg: impl Into<Cow<'static, str>>) {
        self.bar.set_message(msg);
    }

    pub fn set_prefix(&self, prefix: impl Into<Cow<'static, str>>) {
        self.bar.set_prefix(prefix);
    }

    /// Ends the stage where it is (an early-stopped training shows the epochs it ran, not a
    /// full bar).
    pub fn finish(&self) {
        self.bar.abandon();
        self.log(true);
    }

    pub fn finish_with_message(&self, msg: impl Into<Cow<'static, str>>) {
        self.bar.abandon_with_message(msg);
        self.log(true);
    }

    /// No output at all from this stage (`--quiet`).
    pub fn hide(&self) {
        self.bar.set_draw_target(ProgressDrawTarget::hidden());
        if let Some(log) = &self.log {
            log.lock().unwrap_or_else(|e| e.into_inner()).quiet = true;
        }
    }
}

impl Bars {
    pub fn new() -> Self {
        Self {
            multi: MultiProgress::new(),
            plain: !std::io::stderr().is_terminal(),
            start: Instant::now(),
        }
    }

    /// A stage around an indicatif bar: drawn on a terminal, logged in plain lines elsewhere.
    fn stage(&self, bar: ProgressBar) -> Bar {
        if self.plain {
            bar.set_draw_target(ProgressDrawTarget::hidden());
            Bar {
                bar,
                log: Some(Arc::new(Mutex::new(Log {
                    start: self.start,
                    last: None,
                    quiet: false,
                }))),
            }
        } else {
            Bar {
                bar: self.multi.add(bar),
                log: None,
            }
        }
    }

    /// A line that counts `len` steps (the length may be set later).
    pub fn counter(&self, name: &str, len: u64) -> Bar {
        let style = ProgressStyle::with_template(
            "{prefix:>16} [{elapsed_precise}] {bar:30.cyan/blue} {pos}/{len} {msg}",
        )
        .expect("a valid template")
        .progress_chars("=> ");
        self.stage(
            ProgressBar::new(len)
                .with_style(style)
                .with_prefix(name.to_string()),
        )
    }

    /// A line for one model's training, fed by `learn`'s per-epoch reports.
    pub fn epochs(&self, name: &str, epochs: u64) -> Bar {
        self.counter(name, epochs)
    }

    /// A line for a stage whose length is not known (plain output: a line when it starts and
    /// one when it finishes).
    pub fn spinner(&self, msg: &str) -> Bar {
        let bar = self.stage(ProgressBar::new_spinner().with_message(msg.to_string()));
        if self.plain {
            bar.log(true);
        } else {
            bar.bar
                .enable_steady_tick(std::time::Duration::from_millis(200));
        }
        bar
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_lines_are_rate_limited_to_one_per_interval() {
        let t0 = Instant::now();
        assert!(due(None, t0));
        assert!(!due(Some(t0), t0 + Duration::from_secs(9)));
        assert!(due(Some(t0), t0 + LOG_EVERY));
        assert!(due(Some(t0), t0 + Duration::from_secs(25)));
    }

    #[test]
    fn a_plain_line_names_the_stage_its_count_and_message() {
        let s = line(Duration::from_secs(42), "fc", 12, Some(60), "val 1.2e-3");
        assert_eq!(s, "[   42 s] fc 12/60 val 1.2e-3");
        assert_eq!(
            line(
                Duration::from_secs(3),
                "",
                0,
                None,
                "calibrate: baseline protocol"
            ),
            "[    3 s] calibrate: baseline protocol"
        );
        assert_eq!(
            line(Duration::from_secs(7), "collect", 5, Some(744), ""),
            "[    7 s] collect 5/744"
        );
        assert_eq!(
            line(
                Duration::from_secs(9),
                "collect",
                165,
                Some(165),
                "collect: 165 trajectories"
            ),
            "[    9 s] collect 165/165 165 trajectories"
        );
    }

    #[test]
    fn a_stage_logs_at_start_then_waits_then_logs_when_finished() {
        let bars = Bars {
            multi: MultiProgress::new(),
            plain: true,
            start: Instant::now(),
        };
        let bar = bars.counter("collect", 10);
        let last = |b: &Bar| b.log.as_ref().unwrap().lock().unwrap().last;
        bar.set_position(1);
        let first = last(&bar).expect("the first update prints");
        bar.set_position(2);
        assert_eq!(last(&bar), Some(first), "a second line within 10 s");
        bar.finish();
        assert!(last(&bar).unwrap() > first, "finishing always prints");
        bar.hide();
        bar.finish();
        assert!(bar.log.as_ref().unwrap().lock().unwrap().quiet);
    }
}
