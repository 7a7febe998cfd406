//! The files `site init` writes beside the site config (land cover, mappings, the UTM DEM,
//! the config itself): staged in a folder beside them, then moved in, all or none.

use super::mapping::{mapping_text, ways_mapping_text};
use super::presets::WayRow;
use super::{Mapping, SiteInit};
use crate::config::{LegendEntry, SiteConfig, SiteInfo};
use crate::error::{Error, Result};
use crate::io::geotiff::{Band, GridSpec, WriteOptions, write_bands};
use std::path::{Path, PathBuf};

/// What the site's files are made from.
pub(super) struct SiteFiles<'a> {
    pub job: &'a SiteInit,
    pub out_dir: &'a Path,
    /// The DEM as used (the UTM copy with `reproject`).
    pub dem_src: &'a Path,
    pub grid: &'a GridSpec,
    pub legend: &'a [LegendEntry],
    /// The recoded land cover, ways burnt in.
    pub codes: &'a [u8],
    pub resampling: &'a str,
    pub mapping: &'a Mapping,
    pub way_rows: &'a [WayRow],
}

/// Stages every file, then moves them in; returns their final places.
pub(super) fn write_site(site: &SiteFiles) -> Result<Vec<PathBuf>> {
    let (job, out_dir) = (site.job, site.out_dir);
    // The site's folder made first, as a new user's `--out mysite/site.toml` names one that
    // does not exist yet.
    std::fs::create_dir_all(out_dir).map_err(|e| Error::io(out_dir, e))?;
    let staging = tempfile::Builder::new()
        .prefix(".locomap-site-")
        .tempdir_in(out_dir)
        .map_err(|e| Error::io(out_dir, e))?;
    let mut files: Vec<(PathBuf, String)> = Vec::new();
    let land_cover = staging.path().join("land_cover.tif");
    write_land_cover(site, &land_cover)?;
    files.push((land_cover, "land_cover.tif".into()));
    if !site.mapping.own_legend {
        let mapping_csv = staging.path().join("land_cover_mapping.csv");
        write_text(&mapping_csv, &mapping_text(&site.mapping.rows))?;
        files.push((mapping_csv, "land_cover_mapping.csv".into()));
    }
    if job.ways.is_some() {
        let p = staging.path().join("ways_mapping.csv");
        write_text(&p, &ways_mapping_text(site.way_rows))?;
        files.push((p, "ways_mapping.csv".into()));
    }
    let dem_entry = if job.reproject {
        let p = staging.path().join("dem_utm.tif");
        std::fs::copy(site.dem_src, &p).map_err(|e| Error::io(&p, e))?;
        files.push((p, "dem_utm.tif".into()));
        PathBuf::from("dem_utm.tif")
    } else {
        relative_to(&job.dem, out_dir)
    };
    let site_tmp = staging.path().join("site.toml");
    write_text(&site_tmp, &site_config_text(site, dem_entry)?)?;
    let site_name = job
        .out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "site.toml".into());
    files.push((site_tmp, site_name));
    let mut written = Vec::new();
    for (from, name) in files {
        let to = out_dir.join(&name);
        std::fs::rename(&from, &to).map_err(|e| Error::io(&to, e))?;
        written.push(to);
    }
    Ok(written)
}

/// The recoded land cover with the legend's colours and where it came from.
fn write_land_cover(site: &SiteFiles, path: &Path) -> Result<()> {
    let palette: Vec<(u8, u8, u8, u8)> = site
        .legend
        .iter()
        .filter_map(|e| e.rgb().map(|(r, g, b)| (e.code, r, g, b)))
        .collect();
    write_bands(
        path,
        site.grid,
        &[Band {
            description: "land_cover",
            values: site.codes,
        }],
        &WriteOptions {
            nodata: Some(0.0),
            palette: Some(&palette),
            metadata: &[(
                "LOCOMAP_SOURCE",
                format!(
                    "{} ({}, mapping: {})",
                    site.job.land_cover.display(),
                    site.resampling,
                    site.mapping.source
                ),
            )],
            ..Default::default()
        },
    )
}

/// The site config's text: a header comment and the TOML.
fn site_config_text(site: &SiteFiles, dem_entry: PathBuf) -> Result<String> {
    let job = site.job;
    let name = job.name.clone().unwrap_or_else(|| {
        std::fs::canonicalize(site.out_dir)
            .ok()
            .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
            .unwrap_or_else(|| "site".into())
    });
    let cfg = SiteConfig {
        site: SiteInfo {
            name,
            description: format!(
                "DEM {}, land cover {} ({})",
                job.dem.display(),
                job.land_cover.display(),
                site.mapping.source
            ),
            dem: dem_entry,
            land_cover: PathBuf::from("land_cover.tif"),
            crs: format!("EPSG:{}", site.grid.epsg),
        },
        legend: site.legend.to_vec(),
        base_dir: PathBuf::new(),
    };
    Ok(format!(
        "# Written by `locomap site init`; the legend is the paper's classes (edit the mapping\n\
         # CSVs beside this file and re-run with --mapping / --ways-mapping to change them).\n{}",
        toml::to_string(&cfg).map_err(|e| Error::Invalid(format!("site config: {e}")))?
    ))
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}

/// `path` relative to `dir` (both made absolute first), for a config that moves with its folder.
fn relative_to(path: &Path, dir: &Path) -> PathBuf {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    pathdiff::diff_paths(abs(path), abs(dir)).unwrap_or_else(|| abs(path))
}
