//! Spinners and block bars on stderr: drawn only on a terminal, never with `-q`. The block bars
//! are what the library's stages report to ([`locomap::progress::Progress`]).

use indicatif::{ProgressBar, ProgressStyle};

/// A spinner with a message for a step of unknown length.
pub fn spinner(quiet: bool, message: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let s = ProgressBar::new_spinner();
    s.set_message(message.to_string());
    s.enable_steady_tick(std::time::Duration::from_millis(120));
    s
}

/// A terminal bar the library's stages advance ([`locomap::progress::Progress`]).
pub struct Bar(ProgressBar);

impl Bar {
    /// Removes the bar from the terminal.
    pub fn finish_and_clear(&self) {
        self.0.finish_and_clear();
    }
}

impl locomap::progress::Progress for Bar {
    fn set_length(&self, steps: u64) {
        self.0.set_length(steps);
    }
    fn inc(&self, steps: u64) {
        self.0.inc(steps);
    }
    fn set_message(&self, message: &str) {
        self.0.set_message(message.to_string());
    }
    fn finish(&self, message: &str) {
        self.0.finish_with_message(message.to_string());
    }
}

/// A bar over raster blocks (its length is set by the stage).
pub fn block_bar(quiet: bool, what: &str) -> Bar {
    if quiet {
        return Bar(ProgressBar::hidden());
    }
    let bar = ProgressBar::new(0);
    if let Ok(style) =
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} blocks, {eta} left")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(what.to_string());
    Bar(bar)
}
