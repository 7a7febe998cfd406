//! `rasters/<site>/site.toml`: the site's DEM, land-cover raster, CRS and legend.

use super::{Checks, parent_of, read_toml, resolve};
use crate::error::Result;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One land-cover code of the legend.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LegendEntry {
    /// Integer code in the land-cover raster (1–254; 0 and 255 are reserved for nodata).
    pub code: u8,
    /// Short abbreviation used in tables (NF, SL, ...).
    pub abbr: String,
    /// Full name for the report.
    pub name: String,
    /// Blocked classes are never traversable and always cost 1.
    #[serde(default)]
    pub blocked: bool,
    /// Display colour, "#rrggbb".
    pub color: String,
}

impl LegendEntry {
    /// The display colour as RGB.
    pub fn rgb(&self) -> Option<(u8, u8, u8)> {
        parse_hex_colour(&self.color)
    }
}

/// Parses "#rrggbb".
pub(crate) fn parse_hex_colour(s: &str) -> Option<(u8, u8, u8)> {
    let h = s.strip_prefix('#')?;
    if h.len() != 6 {
        return None;
    }
    let v = u32::from_str_radix(h, 16).ok()?;
    Some(((v >> 16) as u8, (v >> 8) as u8, v as u8))
}

/// The `[site]` table.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteInfo {
    /// Site name for the report.
    pub name: String,
    /// One line a reader understands.
    #[serde(default)]
    pub description: String,
    /// DEM raster (metres), relative to site.toml.
    pub dem: PathBuf,
    /// Land-cover raster (integer codes of the legend), relative to site.toml.
    pub land_cover: PathBuf,
    /// Expected CRS of both rasters, e.g. "EPSG:32633".
    pub crs: String,
}

/// `rasters/<site>/site.toml`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteConfig {
    /// The `[site]` table.
    pub site: SiteInfo,
    /// The land-cover legend (`[[legend]]`).
    pub legend: Vec<LegendEntry>,
    /// Folder of site.toml; paths in the config are relative to it. Not part of the file.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

impl SiteConfig {
    /// Reads and validates a site config.
    pub fn load(path: &Path) -> Result<Self> {
        let mut cfg: Self = read_toml(path)?;
        cfg.base_dir = parent_of(path);
        cfg.validate(path)?;
        Ok(cfg)
    }

    /// Checks the legend and the CRS string.
    pub fn validate(&self, path: &Path) -> Result<()> {
        let mut c = Checks::new(path);
        if self.epsg().is_none() {
            c.fail(format!(
                "site.crs = {:?}: must be \"EPSG:<code>\"",
                self.site.crs
            ));
        }
        if self.legend.is_empty() {
            c.fail("legend: at least one [[legend]] entry is needed".into());
        }
        let mut codes = std::collections::BTreeSet::new();
        let mut abbrs = std::collections::BTreeSet::new();
        for (i, l) in self.legend.iter().enumerate() {
            if l.code == 0 || l.code == 255 {
                c.fail(format!(
                    "legend[{i}].code = {}: 0 and 255 are reserved for nodata",
                    l.code
                ));
            }
            if !codes.insert(l.code) {
                c.fail(format!("legend[{i}].code = {}: duplicate code", l.code));
            }
            if l.abbr.is_empty() || !abbrs.insert(l.abbr.clone()) {
                c.fail(format!(
                    "legend[{i}].abbr = {:?}: must be non-empty and unique",
                    l.abbr
                ));
            }
            if l.rgb().is_none() {
                c.fail(format!(
                    "legend[{i}].color = {:?}: must be \"#rrggbb\"",
                    l.color
                ));
            }
        }
        c.finish()
    }

    /// EPSG code of `site.crs`.
    pub fn epsg(&self) -> Option<u32> {
        crate::geo_crs::parse_epsg(&self.site.crs)
    }

    /// Absolute-or-relative path of the DEM.
    pub fn dem_path(&self) -> PathBuf {
        resolve(&self.base_dir, &self.site.dem)
    }

    /// Absolute-or-relative path of the land-cover raster.
    pub fn land_cover_path(&self) -> PathBuf {
        resolve(&self.base_dir, &self.site.land_cover)
    }

    /// The legend entry of an abbreviation.
    pub fn by_abbr(&self, abbr: &str) -> Option<&LegendEntry> {
        self.legend.iter().find(|l| l.abbr == abbr)
    }

    /// Codes of the blocked land covers.
    pub fn blocked_codes(&self) -> Vec<u8> {
        self.legend
            .iter()
            .filter(|l| l.blocked)
            .map(|l| l.code)
            .collect()
    }

    /// The legend entry of a code.
    pub fn by_code(&self, code: u8) -> Option<&LegendEntry> {
        self.legend.iter().find(|l| l.code == code)
    }
}
