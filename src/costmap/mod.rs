//! Layered, direction-dependent cost maps (METHOD.md §9, the paper's §4.3 and Fig. 6).
//!
//! One Float32 band per heading (N, NE, … for 8): per cell the directional slope of the Horn
//! gradient along that heading gives the slope class, the table gives the cost; blocked land
//! cover costs 1; nodata stays nodata. A last band, `max_uphill`, is the largest cost over the
//! headings that climb (all headings on flat cells): the paper's display layer. The map is
//! computed and written block by block (256 × 256 with a one-cell halo), so memory stays flat in
//! the raster size. Classes are found by comparing the directional *tangent* with the tangents
//! of the class edges (precomputed), so no cell-heading needs an `atan`.

use crate::error::{Error, Result};
use crate::io::geotiff::{
    GridSpec, TiledWriter, WriteOptions, nodata_of, open_projected, read_window,
};
use crate::table::CostTable;
use crate::terrain::horn_gradient;
use crate::terrain::raster::{HaloBlock, halo_blocks};
use std::path::Path;

/// Nodata of the Float32 layers.
pub const NODATA: f32 = -9999.0;
/// Nodata of the optional UInt8 copy (costs scale to 0–254).
pub const NODATA_U8: u8 = 255;

/// Cost lookup for one cell: land cover × slope class → cost, by tangent thresholds.
pub struct CostLookup {
    /// tan of the inner class edges, increasing.
    edge_tangents: Vec<f64>,
    /// Slope class of each interval between the edges (lowest first).
    classes: Vec<i32>,
    /// costs[code][interval]; 1 for codes the table does not know.
    costs: Vec<Vec<f32>>,
    /// Whether the table has a column for the code.
    known: Vec<bool>,
}

impl CostLookup {
    /// The lookup of a cost table (codes it lacks cost 1).
    pub fn new(table: &CostTable) -> Self {
        let e = &table.slope_edges_deg;
        let edge_tangents = e[1..e.len() - 1]
            .iter()
            .map(|d| d.to_radians().tan())
            .collect();
        let classes = crate::terrain::slope_classes(e);
        let mut costs = vec![vec![1.0f32; classes.len()]; 256];
        let mut known = vec![false; 256];
        for lc in &table.land_covers {
            known[lc.code as usize] = true;
            for (k, &c) in classes.iter().enumerate() {
                costs[lc.code as usize][k] = table.cost(lc.code, c) as f32;
            }
        }
        Self {
            edge_tangents,
            classes,
            costs,
            known,
        }
    }

    /// Whether the table knows land cover `code`.
    #[inline]
    pub fn knows(&self, code: u8) -> bool {
        self.known[code as usize]
    }

    /// Cost of travelling with directional tangent `tan` over land cover `code`.
    #[inline]
    pub fn cost(&self, code: u8, tan: f64) -> f32 {
        let k = self.edge_tangents.partition_point(|&e| e <= tan);
        self.costs[code as usize][k]
    }

    /// The slope classes, lowest first.
    pub fn classes(&self) -> &[i32] {
        &self.classes
    }
}

/// What `write_layers` produced.
#[derive(Debug, Clone)]
pub struct MapSummary {
    /// The map's grid (the DEM's).
    pub grid: GridSpec,
    /// Heading layers written.
    pub headings: usize,
    /// Cells of the grid.
    pub cells: usize,
    /// Cells without data (DEM or land-cover nodata).
    pub nodata_cells: usize,
    /// Mean of the display band over data cells.
    pub mean_max_uphill: f64,
    /// The display band and hillshade, decimated, when [`MapOptions::preview`] asked for it.
    pub preview: Option<Preview>,
}

/// A decimated copy of the display band with the hillshade under it, for `report` to draw.
#[derive(Debug, Clone)]
pub struct Preview {
    /// Row-major (display cost or NaN for nodata, hillshade in [0, 1]).
    pub cells: Vec<(f32, f32)>,
    /// Preview columns.
    pub cols: usize,
    /// Preview rows.
    pub rows: usize,
    /// Size of a preview cell [m].
    pub cell_m: f64,
}

/// Options of [`write_layers`].
pub struct MapOptions<'a> {
    /// Heading layers: 4, 8 or 16.
    pub headings: usize,
    /// Also write a UInt8 copy (0–254, 255 = nodata) here.
    pub uint8: Option<&'a Path>,
    /// Also return a decimated display band with hillshade ([`MapSummary::preview`]).
    pub preview: bool,
    /// Advanced by one per block written (its length is set here).
    pub progress: Option<&'a indicatif::ProgressBar>,
}

/// Computes the layers of `table` on the site's DEM and land cover and writes them to `out`.
///
/// Long: the block loop keeps the per-block buffers, the running sums and the preview sampling in view together; the per-cell work is in `cell_costs`.
pub fn write_layers(
    dem_path: &Path,
    land_cover_path: &Path,
    blocked: &[u8],
    table: &CostTable,
    out: &Path,
    opts: &MapOptions,
) -> Result<MapSummary> {
    let n = opts.headings;
    if ![4, 8, 16].contains(&n) {
        return Err(Error::Flag {
            flag: "--headings".into(),
            message: format!("{n}: expected 4, 8 or 16"),
        });
    }
    let (dem, grid) = open_projected(dem_path)?;
    let (lc, lc_grid) = open_projected(land_cover_path)?;
    if lc_grid != grid {
        return Err(grid_mismatch(land_cover_path, dem_path, &lc_grid, &grid));
    }
    let dem_nd = nodata_of(&dem, dem_path, 1)?.map(|v| v as f32);
    let lc_nd = nodata_of(&lc, land_cover_path, 1)?.map(|v| v as u8);
    let lookup = CostLookup::new(table);
    let headings = crate::heading::Headings::new(n);
    let dirs: Vec<(f64, f64)> = (0..n).map(|k| headings.unit_vector(k)).collect();
    let (mut w, mut w8) = create_writers(out, opts.uint8, &grid, headings, table)?;
    // Preview: every `stride`-th cell, at most ~1000 px on the long side.
    let stride = grid.cols.max(grid.rows).div_ceil(1000).max(1);
    let (pw, ph) = (grid.cols.div_ceil(stride), grid.rows.div_ceil(stride));
    let mut preview = vec![(f32::NAN, 0.5f32); if opts.preview { pw * ph } else { 0 }];
    let (mut nodata_cells, mut sum, mut data_cells) = (0usize, 0.0f64, 0usize);
    for block in halo_blocks(&grid, opts.progress) {
        let HaloBlock {
            c0,
            r0,
            w: bw,
            h: bh,
            hc0,
            hr0,
            hw,
            hh,
        } = block;
        let z = read_window::<f32>(&dem, dem_path, 1, hc0, hr0, hw, hh)?;
        crate::terrain::dem::check_window(dem_path, &z, (hc0, hr0), hw, dem_nd.map(f64::from))?;
        let codes = read_window::<u8>(&lc, land_cover_path, 1, c0, r0, bw, bh)?;
        let g = horn_gradient(&z, hw, hh, grid.cell_m, dem_nd);
        let mut bands: Vec<Vec<f32>> = (0..=n).map(|_| vec![NODATA; bw * bh]).collect();
        for r in 0..bh {
            for c in 0..bw {
                let o = r * bw + c;
                let i = (r0 + r - hr0) * hw + (c0 + c - hc0);
                let code = codes[o];
                let (gx, gy) = (g.dz_dx[i] as f64, g.dz_dy[i] as f64);
                if gx.is_nan() || lc_nd == Some(code) {
                    nodata_cells += 1;
                    continue;
                }
                let is_blocked = blocked.contains(&code);
                if !is_blocked && !lookup.knows(code) {
                    return Err(Error::input(
                        land_cover_path,
                        format!("cell (col {}, row {})", c0 + c, r0 + r),
                        format!(
                            "land-cover code {code} is not in the legend of the site config \
                             (nor in the cost table)"
                        ),
                    ));
                }
                let display = cell_costs(
                    &lookup,
                    &dirs,
                    table.slope_mode,
                    code,
                    is_blocked,
                    (gx, gy),
                    |k, cost| bands[k][o] = cost,
                );
                bands[n][o] = display;
                sum += display as f64;
                data_cells += 1;
                let (gr, gc) = (r0 + r, c0 + c);
                if !preview.is_empty() && gr % stride == 0 && gc % stride == 0 {
                    preview[(gr / stride) * pw + gc / stride] =
                        (display, crate::terrain::hillshade(&g, i) as f32);
                }
            }
        }
        if let Some(w8) = w8.as_mut() {
            for (k, b) in bands.iter().enumerate() {
                w8.write_window(k, c0, r0, bw, bh, to_uint8(b))?;
            }
        }
        for (k, b) in bands.into_iter().enumerate() {
            w.write_window(k, c0, r0, bw, bh, b)?;
        }
    }
    w.finish()?;
    if let Some(w8) = w8 {
        w8.finish()?;
    }
    Ok(MapSummary {
        grid,
        headings: n,
        cells: grid.cols * grid.rows,
        nodata_cells,
        mean_max_uphill: if data_cells > 0 {
            sum / data_cells as f64
        } else {
            f64::NAN
        },
        preview: opts.preview.then_some(Preview {
            cells: preview,
            cols: pw,
            rows: ph,
            cell_m: stride as f64 * grid.cell_m,
        }),
    })
}

/// The Float32 writer of the layers (band names = headings, then `max_uphill`; metadata:
/// platform, table hash, heading bearings) and the optional UInt8 writer with the same layout.
fn create_writers(
    out: &Path,
    uint8: Option<&Path>,
    grid: &GridSpec,
    headings: crate::heading::Headings,
    table: &CostTable,
) -> Result<(TiledWriter<f32>, Option<TiledWriter<u8>>)> {
    let n = headings.count();
    let mut names: Vec<String> = (0..n).map(|k| headings.name(k)).collect();
    names.push("max_uphill".into());
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let meta = [
        ("PLATFORM", table.platform.clone()),
        ("CONFIG_HASH", table.config_hash.clone()),
        ("SLOPE_MODE", table.slope_mode.as_str().to_string()),
        (
            "HEADINGS_DEG_CLOCKWISE_FROM_NORTH",
            (0..n)
                .map(|k| format!("{}", headings.bearing_deg(k)))
                .collect::<Vec<_>>()
                .join(","),
        ),
    ];
    let w = TiledWriter::<f32>::create(
        out,
        grid,
        &name_refs,
        &WriteOptions {
            nodata: Some(NODATA as f64),
            metadata: &meta,
            ..Default::default()
        },
    )?;
    let w8 = match uint8 {
        Some(p) => Some(TiledWriter::<u8>::create(
            p,
            grid,
            &name_refs,
            &WriteOptions {
                nodata: Some(NODATA_U8 as f64),
                metadata: &meta,
                ..Default::default()
            },
        )?),
        None => None,
    };
    Ok((w, w8))
}

/// The error for a land cover that is not on the DEM's grid, with the gdalwarp way out.
fn grid_mismatch(
    land_cover_path: &Path,
    dem_path: &Path,
    lc_grid: &GridSpec,
    grid: &GridSpec,
) -> Error {
    Error::Invalid(format!(
        "{} and {} are on different grids ({}×{} cells of {} m at ({}, {}) EPSG:{} vs {}×{} of {} m \
             at ({}, {}) EPSG:{}); resample the land cover onto the DEM grid first, e.g. gdalwarp \
             -r near -te … -tr {} {}",
        land_cover_path.display(),
        dem_path.display(),
        lc_grid.cols,
        lc_grid.rows,
        lc_grid.cell_m,
        lc_grid.min_x,
        lc_grid.max_y,
        lc_grid.epsg,
        grid.cols,
        grid.rows,
        grid.cell_m,
        grid.min_x,
        grid.max_y,
        grid.epsg,
        grid.cell_m,
        grid.cell_m
    ))
}

/// The cost of one cell in every heading (given to `set` as (layer, cost)), and its display
/// value: the largest cost over the headings that climb (over all headings on flat ground).
#[inline]
fn cell_costs(
    lookup: &CostLookup,
    dirs: &[(f64, f64)],
    mode: crate::config::SlopeMode,
    code: u8,
    is_blocked: bool,
    (gx, gy): (f64, f64),
    mut set: impl FnMut(usize, f32),
) -> f32 {
    let (mut max_up, mut max_all) = (f32::NAN, 0.0f32);
    for (k, &dir) in dirs.iter().enumerate() {
        let tan = mode.tangent((gx, gy), dir);
        let cost = if is_blocked {
            1.0
        } else {
            lookup.cost(code, tan)
        };
        set(k, cost);
        max_all = max_all.max(cost);
        if tan > 1e-9 {
            max_up = if max_up.is_nan() {
                cost
            } else {
                max_up.max(cost)
            };
        }
    }
    if max_up.is_nan() { max_all } else { max_up }
}

/// A Float32 layer as UInt8: cost × 254, nodata 255.
fn to_uint8(band: &[f32]) -> Vec<u8> {
    band.iter()
        .map(|&x| {
            if x == NODATA {
                NODATA_U8
            } else {
                (x.clamp(0.0, 1.0) * 254.0).round() as u8
            }
        })
        .collect()
}

#[cfg(test)]
mod tests;
