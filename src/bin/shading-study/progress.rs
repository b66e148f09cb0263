//! What a user sees while a command works: a bar over a suite's cases on a terminal, lines
//! on standard error, nothing but notes when asked for quiet.

use std::io::IsTerminal;
use std::sync::OnceLock;

use indicatif::{ProgressBar, ProgressStyle};
use shading_study::jobs::Progress;

/// Progress on standard error.
pub struct Terminal {
    quiet: bool,
    /// The cases' bar, once they start; lines go above it from then on (nowhere while it
    /// is hidden: quiet, or standard error not a terminal).
    bar: OnceLock<ProgressBar>,
}

impl Terminal {
    /// Lines and a bar, or (`quiet`) only the notes on the input.
    pub fn new(quiet: bool) -> Terminal {
        Terminal { quiet, bar: OnceLock::new() }
    }
}

impl Progress for Terminal {
    fn note(&self, line: &str) {
        eprintln!("{line}");
    }

    fn say(&self, line: &str) {
        match (self.quiet, self.bar.get()) {
            (true, _) => {}
            (false, Some(bar)) => bar.println(line),
            (false, None) => eprintln!("{line}"),
        }
    }

    fn cases_started(&self, count: usize, adapter: &str) {
        let hidden = self.quiet || !std::io::stderr().is_terminal();
        let bar = if hidden { ProgressBar::hidden() } else { ProgressBar::new(count as u64) };
        bar.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} cases, {elapsed} {msg}").expect("a valid template"),
        );
        bar.set_message(format!("on {adapter}"));
        // A job starts its cases once; a second start keeps the first bar.
        let _ = self.bar.set(bar);
    }

    fn case_done(&self) {
        if let Some(bar) = self.bar.get() {
            bar.inc(1);
        }
    }

    fn status(&self, message: &str) {
        if let Some(bar) = self.bar.get() {
            bar.set_message(message.to_owned());
        }
    }

    fn cases_finished(&self) {
        if let Some(bar) = self.bar.get() {
            bar.finish_and_clear();
        }
    }
}
