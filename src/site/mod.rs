//! `locomap site init`: a site config from off-the-shelf rasters. The land cover (ESA
//! WorldCover, CORINE, or any coded raster with a mapping) is put on the DEM's grid by GDAL
//! (`gdalwarp`: cropped to the DEM, reprojected; nearest neighbour when the land cover is as
//! coarse as the DEM or coarser, the mode of the covered cells when it is finer), recoded to the
//! paper's classes through an editable mapping, and road layers are burnt in (`ways`). Every file
//! is written beside the site config, all or none.

pub mod mapping;
pub mod presets;
pub mod ways;
mod write;

use crate::config::LegendEntry;
use crate::error::{Error, Result};
use crate::io::geotiff::{GridSpec, open_raster};
use mapping::{raster_legend, read_mapping, read_ways_mapping};
use presets::{MappingRow, Preset, WayRow};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What `site init` is given.
#[derive(Debug, Clone)]
pub struct SiteInit {
    /// The DEM (projected, metres; or geographic with `reproject`).
    pub dem: PathBuf,
    /// The land-cover raster (any CRS, any grid).
    pub land_cover: PathBuf,
    /// The product, for its mapping (unless `mapping` is given).
    pub preset: Option<Preset>,
    /// An edited mapping CSV (`code,name,abbr`).
    pub mapping: Option<PathBuf>,
    /// A line layer of ways (OpenStreetMap highways) to burn in.
    pub ways: Option<PathBuf>,
    /// An edited way mapping CSV (`value,abbr,width_m`).
    pub ways_mapping: Option<PathBuf>,
    /// The ways' attribute holding the way type (OpenStreetMap: `highway`).
    pub way_field: String,
    /// Warp a geographic DEM to its UTM zone (written as `dem_utm.tif`).
    pub reproject: bool,
    /// Site name (default: the output folder's name).
    pub name: Option<String>,
    /// The site config to write; the other files go beside it.
    pub out: PathBuf,
    /// Replace an existing site config and its files.
    pub force: bool,
}

/// What `site init` did.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteInitReport {
    /// The DEM grid.
    pub grid: GridSpec,
    /// How the DEM's EPSG code was found (declared in the file, or matched).
    pub dem_crs: crate::geo_crs::CrsMatch,
    /// The land cover's CRS (EPSG).
    pub land_cover_epsg: u32,
    /// Its cell size measured in the DEM's CRS [m].
    pub land_cover_cell_m: f64,
    /// `near` or `mode`.
    pub resampling: &'static str,
    /// Cells per source code (after warping), and the class each became.
    pub codes: Vec<(u16, usize, String)>,
    /// DEM cells without land cover (outside the land-cover raster, or its nodata).
    pub no_land_cover: usize,
    /// Ways burnt per class.
    pub ways: Vec<WaysBurnt>,
    /// Way features skipped, by their value (no mapping row, or no value).
    pub ways_skipped: Vec<(String, usize)>,
    /// Files written (final places).
    pub written: Vec<PathBuf>,
}

/// Ways of one class burnt in: (abbr, features, cells set).
pub(crate) type WaysBurnt = (String, usize, usize);

/// Ways burnt per class, and the skipped features by value.
type WaysResult = (Vec<WaysBurnt>, Vec<(String, usize)>);

const WARPED_NODATA: u16 = 65535;

/// Builds the site: see the module documentation.
pub fn init(job: &SiteInit) -> Result<SiteInitReport> {
    let out_dir = out_dir_of(job)?;
    refuse_unmetric_dem(job)?;
    let warped_dem;
    let dem_src: &Path = if job.reproject {
        warped_dem = crate::terrain::export::warp_to_utm(&job.dem)?;
        warped_dem.path()
    } else {
        &job.dem
    };
    let (dem_ds, grid) = crate::terrain::dem::open_dem(dem_src)?;
    let dem_crs = dem_ds
        .spatial_ref()
        .ok()
        .and_then(|s| crate::geo_crs::identify(&s))
        .ok_or_else(|| Error::Invalid(format!("{}: CRS lost", dem_src.display())))?;
    let (lc_epsg, lc_cell) = land_cover_cell(&job.land_cover, grid.epsg)?;
    let resampling = if lc_cell < grid.cell_m * 0.999 {
        "mode"
    } else {
        "near"
    };
    let warped = warp_onto_dem(job, &grid, resampling, &out_dir)?;
    let mut legend = presets::target_legend();
    let mapping = choose_mapping(job, &warped.present, &mut legend)?;
    let recode = recode_table(job, &mapping, &legend, &warped)?;
    let mut codes: Vec<u8> = warped
        .raw
        .iter()
        .map(|c| recode.get(c).copied().unwrap_or(0))
        .collect();
    let report_codes = warped
        .present
        .iter()
        .map(|c| {
            let class = recode
                .get(c)
                .and_then(|t| legend.iter().find(|e| e.code == *t))
                .map_or("no data".to_string(), |e| e.abbr.clone());
            (*c, warped.counts[c], class)
        })
        .collect();
    let no_land_cover = codes.iter().filter(|&&c| c == 0).count();
    let way_rows = match &job.ways_mapping {
        Some(p) => read_ways_mapping(p)?,
        None => presets::osm_ways(),
    };
    let (ways_burnt, ways_skipped) = match &job.ways {
        Some(w) => burn_ways(w, &job.way_field, &way_rows, &legend, &grid, &mut codes)?,
        None => (Vec::new(), Vec::new()),
    };
    let written = write::write_site(&write::SiteFiles {
        job,
        out_dir: &out_dir,
        dem_src,
        grid: &grid,
        legend: &legend,
        codes: &codes,
        resampling,
        mapping: &mapping,
        way_rows: &way_rows,
    })?;
    Ok(SiteInitReport {
        grid,
        land_cover_epsg: lc_epsg,
        land_cover_cell_m: lc_cell,
        resampling,
        codes: report_codes,
        no_land_cover,
        dem_crs,
        ways: ways_burnt,
        ways_skipped,
        written,
    })
}

/// The folder the site is written to; an existing site config is refused unless `force`.
fn out_dir_of(job: &SiteInit) -> Result<PathBuf> {
    if job.out.exists() && !job.force {
        return Err(Error::Option {
            field: "out",
            message: format!(
                "{} exists; choose another file or pass --force to replace it and its files",
                job.out.display()
            ),
        });
    }
    Ok(match job.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    })
}

/// A DEM in degrees or feet is refused unless it is to be warped to its UTM zone.
fn refuse_unmetric_dem(job: &SiteInit) -> Result<()> {
    if !job.reproject
        && let Ok(srs) = open_raster(&job.dem)?.spatial_ref()
        && (srs.is_geographic() || (srs.linear_units() - 1.0).abs() > 1e-9)
    {
        let unit = if srs.is_geographic() {
            "geographic coordinates (degrees)".to_string()
        } else {
            format!(
                "a CRS measured in {} ({} m)",
                srs.linear_units_name().unwrap_or_default(),
                srs.linear_units()
            )
        };
        return Err(Error::input(
            &job.dem,
            "CRS",
            format!(
                "the DEM is in {unit}, not metres; pass --reproject to warp it to its UTM zone \
                 (written as dem_utm.tif beside the site config)"
            ),
        ));
    }
    Ok(())
}

/// The land cover's source codes on the DEM grid, and how many cells hold each.
struct WarpedCodes {
    /// One source code per DEM cell (`WARPED_NODATA` outside the land cover).
    raw: Vec<u16>,
    counts: BTreeMap<u16, usize>,
    /// The codes present, nodata left out.
    present: Vec<u16>,
}

/// Warps the land cover onto the DEM grid; refused when no land-cover cell falls on the DEM.
fn warp_onto_dem(
    job: &SiteInit,
    grid: &GridSpec,
    resampling: &str,
    out_dir: &Path,
) -> Result<WarpedCodes> {
    let scratch = tempfile::tempdir().map_err(|e| Error::io(out_dir, e))?;
    let warped = scratch.path().join("land_cover_on_dem.tif");
    warp_land_cover(&job.land_cover, grid, resampling, &warped)?;
    let raw = crate::io::geotiff::read_band::<u16>(&warped, 1)?.values;
    let mut counts: BTreeMap<u16, usize> = BTreeMap::new();
    for &c in &raw {
        *counts.entry(c).or_default() += 1;
    }
    let present: Vec<u16> = counts
        .keys()
        .copied()
        .filter(|&c| c != WARPED_NODATA)
        .collect();
    if present.is_empty() {
        let (a, b) = (extent_in(&job.land_cover, grid.epsg)?, grid.extent());
        return Err(Error::input(
            &job.land_cover,
            "extent",
            format!(
                "no land-cover cell falls on the DEM: in EPSG:{} the land cover spans x {:.0}–{:.0}, \
                 y {:.0}–{:.0} and the DEM {} x {:.0}–{:.0}, y {:.0}–{:.0} (or the overlap is all \
                 nodata); give the land-cover tile that covers the DEM",
                grid.epsg,
                a.0,
                a.2,
                a.1,
                a.3,
                job.dem.display(),
                b.0,
                b.2,
                b.1,
                b.3
            ),
        ));
    }
    Ok(WarpedCodes {
        raw,
        counts,
        present,
    })
}

/// How the source codes become the site's classes.
struct Mapping {
    rows: Vec<MappingRow>,
    /// Where the rows came from, for messages and the site's description.
    source: String,
    /// The raster's own categories are the legend (no mapping CSV is written).
    own_legend: bool,
}

/// The mapping: the user's CSV, the preset's, or the raster's own categories (which then
/// replace `legend`, codes unchanged).
fn choose_mapping(
    job: &SiteInit,
    present: &[u16],
    legend: &mut Vec<LegendEntry>,
) -> Result<Mapping> {
    let (rows, source, own_legend) = match (&job.mapping, job.preset) {
        (Some(p), _) => (read_mapping(p)?, p.display().to_string(), false),
        (None, Some(preset)) => (
            preset.mapping(present),
            format!("the {} preset", preset.name()),
            false,
        ),
        (None, None) => {
            let own = raster_legend(&job.land_cover, present)?;
            let rows = own
                .iter()
                .map(|e| MappingRow {
                    code: e.code as u16,
                    name: e.name.clone(),
                    abbr: e.abbr.clone(),
                })
                .collect();
            *legend = own;
            (rows, "the raster's own category names".to_string(), true)
        }
    };
    Ok(Mapping {
        rows,
        source,
        own_legend,
    })
}

/// Source code → legend code; a row naming a class outside the legend, or a present code
/// without a row (and not the product's nodata), is refused.
fn recode_table(
    job: &SiteInit,
    mapping: &Mapping,
    legend: &[LegendEntry],
    warped: &WarpedCodes,
) -> Result<BTreeMap<u16, u8>> {
    let present = &warped.present;
    let grid_codes = !present.is_empty() && present.iter().all(|&c| c <= 48);
    let nodata_codes: &[u16] = job.preset.map_or(&[0], |p| p.nodata_codes(grid_codes));
    let code_of = |abbr: &str| legend.iter().find(|e| e.abbr == abbr).map(|e| e.code);
    let mut recode: BTreeMap<u16, u8> = BTreeMap::new();
    for row in &mapping.rows {
        let target = code_of(&row.abbr).ok_or_else(|| {
            Error::input(
                Path::new(&mapping.source),
                format!("code {}", row.code),
                format!(
                    "class {:?} is not in the site legend ({})",
                    row.abbr,
                    legend
                        .iter()
                        .map(|e| e.abbr.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
        recode.insert(row.code, target);
    }
    let unmapped: Vec<String> = present
        .iter()
        .filter(|c| !recode.contains_key(c) && !nodata_codes.contains(c))
        .map(|c| format!("{c} ({} cells)", warped.counts[c]))
        .collect();
    if !unmapped.is_empty() {
        return Err(Error::input(
            &job.land_cover,
            "its codes",
            format!(
                "{} not in {}; add a row (code,name,abbr) for each to the mapping \
                 and pass it with --mapping",
                unmapped.join(", "),
                mapping.source
            ),
        ));
    }
    Ok(recode)
}

/// A raster's geotransform, EPSG code (declared or matched) and size, in any CRS.
fn georeferencing(path: &Path) -> Result<([f64; 6], u32, (usize, usize))> {
    let ds = open_raster(path)?;
    let gt = ds
        .geo_transform()
        .map_err(|_| Error::input(path, "georeferencing", "the raster has no geotransform"))?;
    let srs = ds
        .spatial_ref()
        .map_err(|_| Error::input(path, "CRS", "the raster declares no CRS"))?;
    let epsg = crate::geo_crs::epsg_of(&srs).ok_or_else(|| {
        Error::input(
            path,
            "CRS",
            "the CRS matches no EPSG code (`gdalsrsinfo -e` lists PROJ's matches); assign the \
             right one (gdal_edit.py -a_srs EPSG:<code>)",
        )
    })?;
    Ok((gt, epsg, ds.raster_size()))
}

/// The land cover's EPSG and its cell size in the DEM's CRS: the area of its centre cell
/// transformed there, as a square's side.
fn land_cover_cell(path: &Path, dem_epsg: u32) -> Result<(u32, f64)> {
    let (gt, epsg, (cols, rows)) = georeferencing(path)?;
    let (c, r) = ((cols / 2) as f64, (rows / 2) as f64);
    let at = |c: f64, r: f64| (gt[0] + c * gt[1] + r * gt[2], gt[3] + c * gt[4] + r * gt[5]);
    let pts = [at(c, r), at(c + 1.0, r), at(c, r + 1.0)];
    let p = crate::geo_crs::transform(epsg, dem_epsg, &pts).map_err(|e| Error::gdal(path, e))?;
    let (ux, uy) = (p[1].0 - p[0].0, p[1].1 - p[0].1);
    let (vx, vy) = (p[2].0 - p[0].0, p[2].1 - p[0].1);
    Ok((epsg, (ux * vy - uy * vx).abs().sqrt()))
}

/// The extent (min x, min y, max x, max y) of a raster in EPSG `epsg`: its corners and edge
/// midpoints transformed there.
fn extent_in(path: &Path, epsg: u32) -> Result<(f64, f64, f64, f64)> {
    let (gt, from, (cols, rows)) = georeferencing(path)?;
    let mut pts = Vec::new();
    for c in [0.0, cols as f64 / 2.0, cols as f64] {
        for r in [0.0, rows as f64 / 2.0, rows as f64] {
            pts.push((gt[0] + c * gt[1] + r * gt[2], gt[3] + c * gt[4] + r * gt[5]));
        }
    }
    let p = crate::geo_crs::transform(from, epsg, &pts).map_err(|e| Error::gdal(path, e))?;
    let fold = |f: fn(f64, f64) -> f64, init: f64, get: fn(&(f64, f64)) -> f64| {
        p.iter().map(get).fold(init, f)
    };
    Ok((
        fold(f64::min, f64::INFINITY, |q| q.0),
        fold(f64::min, f64::INFINITY, |q| q.1),
        fold(f64::max, f64::NEG_INFINITY, |q| q.0),
        fold(f64::max, f64::NEG_INFINITY, |q| q.1),
    ))
}

/// `gdalwarp` of the land cover onto the DEM grid (UInt16, 65535 outside).
fn warp_land_cover(src: &Path, grid: &GridSpec, resampling: &str, out: &Path) -> Result<()> {
    let min_y = grid.max_y - grid.rows as f64 * grid.cell_m;
    let max_x = grid.min_x + grid.cols as f64 * grid.cell_m;
    let o = std::process::Command::new("gdalwarp")
        .args(["-q", "-of", "GTiff", "-ot", "UInt16", "-r", resampling])
        .args(["-t_srs", &format!("EPSG:{}", grid.epsg)])
        .arg("-te")
        .args([grid.min_x, min_y, max_x, grid.max_y].map(|v| format!("{v}")))
        .arg("-ts")
        .args([grid.cols, grid.rows].map(|v| v.to_string()))
        .args(["-dstnodata", &WARPED_NODATA.to_string()])
        .args(["-co", "TILED=YES", "-co", "COMPRESS=DEFLATE"])
        .arg(src)
        .arg(out)
        .output()
        .map_err(|e| Error::io(Path::new("gdalwarp"), e))?;
    if !o.status.success() {
        return Err(Error::input(
            src,
            "warping onto the DEM grid",
            format!(
                "gdalwarp failed: {}",
                String::from_utf8_lossy(&o.stderr).trim()
            ),
        ));
    }
    Ok(())
}

/// Burns every way feature with a mapped value, narrow classes first (P, DR, then RO).
fn burn_ways(
    path: &Path,
    field: &str,
    rows: &[WayRow],
    legend: &[LegendEntry],
    grid: &GridSpec,
    codes: &mut [u8],
) -> Result<WaysResult> {
    if let Some(r) = rows
        .iter()
        .find(|r| !["P", "DR", "RO"].contains(&r.abbr.as_str()))
    {
        return Err(Error::Option {
            field: "ways_mapping",
            message: format!(
                "way value {:?} has class {:?}; a way is RO, DR or P",
                r.value, r.abbr
            ),
        });
    }
    let raw = crate::io::vector::read_lines(path, field)?;
    if raw.features.is_empty() {
        return Err(Error::input(
            path,
            "its layers",
            format!(
                "hold no line geometry{}",
                raw.other_geometry
                    .map(|g| format!(" (found {g})"))
                    .unwrap_or_default()
            ),
        ));
    }
    let Some(epsg) = raw.epsg else {
        return Err(Error::input(path, "its layers", "declare no CRS"));
    };
    let mut skipped: BTreeMap<String, usize> = BTreeMap::new();
    let mut burnt: Vec<WaysBurnt> = Vec::new();
    for class in ["P", "DR", "RO"] {
        let code = legend
            .iter()
            .find(|e| e.abbr == class)
            .map(|e| e.code)
            .unwrap_or(0);
        let (mut features, mut cells) = (0, 0);
        for f in &raw.features {
            let Some(row) = f
                .attribute
                .as_ref()
                .and_then(|v| rows.iter().find(|r| &r.value == v))
            else {
                continue;
            };
            if row.abbr != class {
                continue;
            }
            features += 1;
            for part in &f.parts {
                let pts = crate::geo_crs::transform(epsg, grid.epsg, part)
                    .map_err(|e| Error::gdal(path, e))?;
                cells += ways::burn_line(codes, grid, &pts, row.width_m, code);
            }
        }
        burnt.push((class.to_string(), features, cells));
    }
    for f in &raw.features {
        let known = f
            .attribute
            .as_ref()
            .is_some_and(|v| rows.iter().any(|r| &r.value == v));
        if !known {
            let v = f
                .attribute
                .clone()
                .unwrap_or_else(|| format!("(no {field})"));
            *skipped.entry(v).or_default() += 1;
        }
    }
    Ok((burnt, skipped.into_iter().collect()))
}

#[cfg(test)]
mod tests;
