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
}

/// Reports nothing.
pub struct Silent;

impl Progress for Silent {}
