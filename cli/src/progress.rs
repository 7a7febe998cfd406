//! Spinners and block bars on stderr: drawn only on a terminal, never with `-q`. The block bars
//! are what the library's stages report to ([`locomap::progress::Progress`]).

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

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

/// The bars of a batch run (`run`, `demo`): one per platform, stacked on stderr (hidden with
/// `-q`); with `-v`, each platform's finished steps are printed above them.
pub struct RunBars {
    multi: MultiProgress,
    style: ProgressStyle,
    verbose: bool,
}

impl RunBars {
    /// Bars drawn unless `quiet`; step lines printed when `verbose`.
    pub fn new(quiet: bool, verbose: bool) -> Self {
        let multi = MultiProgress::with_draw_target(if quiet {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        });
        let style = ProgressStyle::with_template("{prefix:>10} [{bar:30}] {pos}/{len} {wide_msg}")
            .expect("a valid progress template")
            .progress_chars("=> ");
        RunBars {
            multi,
            style,
            verbose,
        }
    }
}

impl locomap::progress::RunProgress for RunBars {
    fn platform(&self, name: &str) -> Box<dyn locomap::progress::Progress> {
        // The length is set once the platform's config is read.
        let bar = self.multi.add(ProgressBar::new(0));
        bar.set_style(self.style.clone());
        bar.set_prefix(name.to_string());
        Box::new(PlatformBar {
            bar: Bar(bar),
            multi: self.multi.clone(),
            name: name.to_string(),
            verbose: self.verbose,
        })
    }

    fn done(&self) {
        self.multi.clear().ok();
    }
}

/// One platform's bar of a batch run, and its `-v` lines.
struct PlatformBar {
    bar: Bar,
    multi: MultiProgress,
    name: String,
    verbose: bool,
}

impl locomap::progress::Progress for PlatformBar {
    fn set_length(&self, steps: u64) {
        self.bar.set_length(steps);
    }
    fn inc(&self, steps: u64) {
        self.bar.inc(steps);
    }
    fn set_message(&self, message: &str) {
        self.bar.set_message(message);
    }
    fn finish(&self, message: &str) {
        self.bar.finish(message);
    }
    fn log(&self, line: &str) {
        if self.verbose {
            self.multi.suspend(|| println!("{}: {line}", self.name));
        }
    }
}
