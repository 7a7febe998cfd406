//! Platform, site and run configs: TOML files read with serde and validated on load, one file
//! each (`platform`, `site`, `run`), and the paper's constants (`paper`).
//!
//! Unknown keys and wrong types are rejected by serde (`deny_unknown_fields`) with the line and
//! column; out-of-range values are rejected by `validate` naming the key and what is allowed.
//! Paths inside a config are relative to the config file's folder.

use crate::error::{Error, Result};
use serde::Deserialize;
use std::path::{Path, PathBuf};

mod method;
pub mod paper;
mod platform;
mod run;
mod site;
mod table;
mod validation;

pub use method::{Method, PAPER_PROFILE, PaperDifference};
pub use platform::*;
pub use run::*;
pub use site::*;
pub use table::*;
pub use validation::*;

/// Reads and parses a TOML file into `T`, with errors naming the file, line and key.
fn read_toml<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    toml::from_str(&text).map_err(|e| {
        let place = e
            .span()
            .map(|s| {
                let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                format!("line {line}: ")
            })
            .unwrap_or_default();
        Error::config(path, format!("{place}{}", e.message()))
    })
}

/// Collects range violations as "key = value: must be ..." messages.
struct Checks<'a> {
    path: &'a Path,
    problems: Vec<String>,
}

impl<'a> Checks<'a> {
    fn new(path: &'a Path) -> Self {
        Self {
            path,
            problems: Vec::new(),
        }
    }
    fn range(&mut self, key: &str, value: f64, lo: f64, hi: f64) {
        if !(value.is_finite() && value >= lo && value <= hi) {
            self.problems
                .push(format!("{key} = {value}: must be in [{lo}, {hi}]"));
        }
    }
    fn positive(&mut self, key: &str, value: f64) {
        if !(value.is_finite() && value > 0.0) {
            self.problems
                .push(format!("{key} = {value}: must be a positive number"));
        }
    }
    fn fail(&mut self, msg: String) {
        self.problems.push(msg);
    }
    fn finish(self) -> Result<()> {
        if self.problems.is_empty() {
            Ok(())
        } else {
            Err(Error::config(self.path, self.problems.join("; ")))
        }
    }
}

fn resolve(base: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

fn parent_of(path: &Path) -> PathBuf {
    path.parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// What kind of config a file is: told by its tables when it parses as TOML (a `[platform]`
/// table: a platform config; `[[platform]]` entries or a `site = "…"` path: a run config; a
/// `[site]` table or `[[legend]]` entries: a site config), else by its name (`site.toml`, a file in a `platforms/` folder, or a run
/// config), so a config named anything, anywhere, is checked as what it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigKind {
    /// `site.toml`.
    Site,
    /// `platforms/<name>.toml`.
    Platform,
    /// A run config (and every config it names).
    Run,
}

impl ConfigKind {
    /// The kind of the config at `path`.
    pub fn of(path: &Path) -> Self {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let in_platforms = path
            .parent()
            .and_then(|p| p.file_name())
            .is_some_and(|n| n == "platforms");
        if let Some(kind) = std::fs::read_to_string(path)
            .ok()
            .and_then(|t| t.parse::<toml::Table>().ok())
            .and_then(|t| Self::of_tables(&t))
        {
            return kind;
        }
        if name == "site.toml" {
            ConfigKind::Site
        } else if in_platforms {
            ConfigKind::Platform
        } else {
            ConfigKind::Run
        }
    }
}

impl ConfigKind {
    /// The kind a parsed config's top-level keys say, if they say one.
    fn of_tables(t: &toml::Table) -> Option<Self> {
        match t.get("platform") {
            Some(toml::Value::Table(_)) => return Some(ConfigKind::Platform),
            Some(toml::Value::Array(_)) => return Some(ConfigKind::Run),
            _ => {}
        }
        match t.get("site") {
            Some(toml::Value::String(_)) => Some(ConfigKind::Run),
            Some(toml::Value::Table(_)) => Some(ConfigKind::Site),
            _ if t.contains_key("legend") => Some(ConfigKind::Site),
            _ => None,
        }
    }
}

/// Loads the config at `path` the way the commands that use it do (a run config together with
/// its site and platform configs), so `locomap check` accepts exactly what a run accepts.
pub fn check_file(path: &Path) -> Result<ConfigKind> {
    let kind = ConfigKind::of(path);
    match kind {
        ConfigKind::Site => SiteConfig::load(path).map(|_| ()),
        ConfigKind::Platform => PlatformConfig::load(path).map(|_| ()),
        ConfigKind::Run => RunConfig::load_with_configs(path).map(|_| ()),
    }?;
    Ok(kind)
}

#[cfg(test)]
mod tests;
