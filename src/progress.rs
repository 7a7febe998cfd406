//! Progress of a long stage, reported through a small trait the caller implements (the CLI
//! draws bars on a terminal; the library holds no terminal types). Every method does nothing by
//! default, so a caller implements what it shows.

/// Where a stage reports how far it is.
pub trait Progress: Sync {
    /// The number of steps (raster blocks, a platform's stages).
    fn set_length(&self, _steps: u64) {}
    /// `steps` more are done.
    fn inc(&self, _steps: u64) {}
    /// What is being done now.
    fn set_message(&self, _message: &str) {}
    /// The stage ended, with this word ("done", "failed").
    fn finish(&self, _message: &str) {}
    /// A step finished: what it did and how long it took (a verbose run prints it).
    fn log(&self, _line: &str) {}
}

/// Where a batch run (`locomap run`) reports: one [`Progress`] per platform, advanced as the
/// platforms run in parallel.
pub trait RunProgress: Sync {
    /// The progress of platform `name`, asked once per platform in the run's order before any
    /// runs.
    fn platform(&self, name: &str) -> Box<dyn Progress>;
    /// Every platform has finished (the display may go).
    fn done(&self) {}
}

/// Reports nothing.
pub struct Silent;

impl Progress for Silent {}

impl RunProgress for Silent {
    fn platform(&self, _name: &str) -> Box<dyn Progress> {
        Box::new(Silent)
    }
}
