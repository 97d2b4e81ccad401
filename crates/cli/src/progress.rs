//! Progress bars for long commands: one line per stage, several at once when stages run in
//! parallel. Hidden automatically when stderr is not a terminal (CI logs stay clean).

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

/// A set of progress lines drawn together on stderr.
pub struct Bars {
    multi: MultiProgress,
}

impl Bars {
    pub fn new() -> Self {
        Self {
            multi: MultiProgress::new(),
        }
    }

    /// A line that counts `len` steps (the length may be set later).
    pub fn counter(&self, name: &str, len: u64) -> ProgressBar {
        let style = ProgressStyle::with_template(
            "{prefix:>16} [{elapsed_precise}] {bar:30.cyan/blue} {pos}/{len} {msg}",
        )
        .expect("a valid template")
        .progress_chars("=> ");
        self.multi.add(
            ProgressBar::new(len)
                .with_style(style)
                .with_prefix(name.to_string()),
        )
    }

    /// A line for one model's training, fed by `learn`'s per-epoch reports.
    pub fn epochs(&self, name: &str, epochs: u64) -> ProgressBar {
        self.counter(name, epochs)
    }

    /// A line for a stage whose length is not known.
    pub fn spinner(&self, msg: &str) -> ProgressBar {
        let bar = self.multi.add(ProgressBar::new_spinner());
        bar.set_message(msg.to_string());
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        bar
    }
}
