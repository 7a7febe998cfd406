//! The site's rasters read block by block (memory grows with the area a track covers, not with
//! the raster), sample classification (land cover + directional slope class), and the tiled
//! `locomap terrain` export of slope, aspect and gradient bands.

use crate::config::SiteConfig;
use crate::error::{Error, Result};
use crate::io::geotiff::{GridSpec, Raster, nodata_of, read_window};
use crate::sample::{DropReason, Sample, TerrainClass};
use crate::terrain::{horn_gradient, slope_class};
use gdal::raster::GdalType;
use std::collections::HashMap;
use std::path::Path;

/// Side of the blocks read from a raster (cells).
pub const BLOCK: usize = 256;

/// Lazily read blocks of band 1 of a raster.
pub struct BlockCache<T: GdalType + Copy> {
    /// The raster, open (also for the map and the coverage of a run: [`SiteRasters`]).
    pub raster: Raster,
    /// Its nodata value.
    pub nodata: Option<f64>,
    blocks: HashMap<(usize, usize), Vec<T>>,
}

impl<T: GdalType + Copy + Into<f64>> BlockCache<T> {
    /// Opens band 1 of a projected raster.
    pub fn open(path: &Path) -> Result<Self> {
        Self::new(Raster::open(path)?)
    }

    /// Band 1 of a raster already open.
    pub fn new(raster: Raster) -> Result<Self> {
        let nodata = nodata_of(&raster.ds, &raster.path, 1)?;
        Ok(Self {
            raster,
            nodata,
            blocks: HashMap::new(),
        })
    }

    /// The value of cell (col, row), `None` where it is nodata (or NaN).
    pub fn get(&mut self, col: usize, row: usize) -> Result<Option<T>> {
        let key = (col / BLOCK, row / BLOCK);
        if !self.blocks.contains_key(&key) {
            let (c0, r0) = (key.0 * BLOCK, key.1 * BLOCK);
            let g = self.raster.grid;
            let w = BLOCK.min(g.cols - c0);
            let h = BLOCK.min(g.rows - r0);
            let v = read_window::<T>(&self.raster.ds, &self.raster.path, 1, c0, r0, w, h)?;
            self.blocks.insert(key, v);
        }
        let (c0, r0) = (key.0 * BLOCK, key.1 * BLOCK);
        let w = BLOCK.min(self.raster.grid.cols - c0);
        let v = self.blocks[&key][(row - r0) * w + (col - c0)];
        let f: f64 = v.into();
        Ok((!(f.is_nan() || self.nodata.is_some_and(|nd| f == nd))).then_some(v))
    }
}

/// DEM and land cover of a site, opened once for sample lookups (and, in a run, for the map
/// and the coverage: `dem.raster`, `land_cover.raster`).
pub struct SiteRasters {
    /// The DEM, block-cached.
    pub dem: BlockCache<f32>,
    /// The land cover, block-cached.
    pub land_cover: BlockCache<u8>,
}

impl SiteRasters {
    /// Opens both rasters and checks they share a CRS.
    pub fn open(site: &SiteConfig) -> Result<Self> {
        let dem_path = site.dem_path();
        let (ds, grid) = super::dem::open_dem(&dem_path)?;
        let dem = BlockCache::new(Raster {
            path: dem_path,
            ds,
            grid,
        })?;
        let land_cover = BlockCache::open(&site.land_cover_path())?;
        if dem.raster.grid.epsg != land_cover.raster.grid.epsg {
            return Err(Error::Invalid(format!(
                "CRS mismatch: {} is in EPSG:{}, {} in EPSG:{}; warp one onto the other \
                 (gdalwarp -t_srs EPSG:{})",
                dem.raster.path.display(),
                dem.raster.grid.epsg,
                land_cover.raster.path.display(),
                land_cover.raster.grid.epsg,
                dem.raster.grid.epsg
            )));
        }
        if let Some(epsg) = site.epsg().filter(|&e| e != dem.raster.grid.epsg) {
            return Err(Error::Invalid(format!(
                "CRS mismatch: site.toml says EPSG:{epsg} but {} is in EPSG:{}",
                dem.raster.path.display(),
                dem.raster.grid.epsg
            )));
        }
        Ok(Self { dem, land_cover })
    }

    /// Horn gradient (dz/dx east, dz/dy north) at DEM cell (col, row), by the one kernel
    /// [`super::slope::horn_at`] the maps use; `None` if any cell of the 3×3 neighbourhood
    /// (within the raster) is nodata: a sample's gradient is never guessed from a replaced
    /// neighbour.
    pub(crate) fn gradient_at(&mut self, col: usize, row: usize) -> Result<Option<(f64, f64)>> {
        let g = self.dem.raster.grid;
        // The 3×3 cells within the raster, row-major from (col − 1, row − 1); the kernel also
        // reads nothing else (its edge extrapolation uses these).
        let (c0, r0) = (col.saturating_sub(1), row.saturating_sub(1));
        let (c1, r1) = ((col + 1).min(g.cols - 1), (row + 1).min(g.rows - 1));
        let mut z = [[0.0f64; 3]; 3];
        for r in r0..=r1 {
            for c in c0..=c1 {
                match self.dem.get(c, r)? {
                    Some(v) => {
                        super::dem::check_elevation(&self.dem.raster.path, (c, r), v as f64, None)?;
                        z[r - r0][c - c0] = v as f64
                    }
                    None => return Ok(None),
                }
            }
        }
        Ok(super::slope::horn_at(
            |c, r| Some(z[r - r0][c - c0]),
            (col, row),
            (g.cols, g.rows),
            g.cell_m,
        ))
    }

    /// Land-cover code and slope (read by `mode`) at a position for a heading; `Err(reason)`
    /// when it is off a raster or on nodata.
    pub(crate) fn class_at(
        &mut self,
        x: f64,
        y: f64,
        heading_deg: f64,
        classes: &SlopeClassing,
        site: &SiteConfig,
    ) -> Result<std::result::Result<TerrainClass, DropReason>> {
        let (Some((dc, dr)), Some((lc_c, lc_r))) = (
            self.dem.raster.grid.cell_of(x, y),
            self.land_cover.raster.grid.cell_of(x, y),
        ) else {
            return Ok(Err(DropReason::OffRaster));
        };
        let Some((gx, gy)) = self.gradient_at(dc, dr)? else {
            return Ok(Err(DropReason::Nodata));
        };
        let Some(code) = self.land_cover.get(lc_c, lc_r)? else {
            return Ok(Err(DropReason::Nodata));
        };
        if site.by_code(code).is_none() {
            return Err(Error::input(
                &self.land_cover.raster.path,
                format!("cell (col {lc_c}, row {lc_r}) at x = {x:.1}, y = {y:.1}"),
                format!("land-cover code {code} is not in the legend of the site config"),
            ));
        }
        if heading_deg.is_nan() {
            return Ok(Err(DropReason::Stationary));
        }
        let s = classes.mode.slope_deg((gx, gy), heading_deg);
        Ok(Ok(TerrainClass {
            land_cover: code,
            slope_deg: s,
            slope_class: slope_class(s, classes.edges),
        }))
    }
}

/// How slopes become classes: the class edges and which slope is read.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SlopeClassing<'a> {
    /// Slope-class edges [deg].
    pub edges: &'a [f64],
    /// Along the heading, or the terrain's slope signed by the motion.
    pub mode: crate::config::SlopeMode,
}

/// What classification did.
#[derive(Debug, Clone, Default)]
pub struct ClassifyReport {
    /// Samples given a class.
    pub classified: usize,
    /// Samples off the rasters.
    pub off_raster: usize,
    /// Samples on nodata (or with nodata in the Horn window).
    pub nodata: usize,
    /// Samples dropped as standing still.
    pub stationary: usize,
    /// Windows that start or end on another land cover.
    pub mixed: usize,
}

/// Classifies every kept sample; samples off a raster or on nodata (and, with `drop_mixed`,
/// boundary windows) are dropped and counted.
/// If no sample at all lies on the rasters, that is an error (wrong site or CRS, not bad luck).
pub(crate) fn classify_samples(
    samples: &mut [Sample],
    site: &SiteConfig,
    rasters: &mut SiteRasters,
    classes: &SlopeClassing,
    drop_mixed: bool,
) -> Result<ClassifyReport> {
    let mut rep = ClassifyReport::default();
    let candidates = samples.iter().filter(|s| s.kept()).count();
    for s in samples.iter_mut().filter(|s| s.kept()) {
        match rasters.class_at(s.x, s.y, s.heading_deg, classes, site)? {
            Ok(t) => {
                let mut mixed = false;
                for &(x, y) in s.ends.iter().filter(|_| drop_mixed) {
                    let end_lc = match rasters.land_cover.raster.grid.cell_of(x, y) {
                        Some((c, r)) => rasters.land_cover.get(c, r)?,
                        None => None,
                    };
                    mixed |= end_lc != Some(t.land_cover);
                }
                // A boundary sample keeps its (centre) class so validation segments can run
                // across land covers, but it never reaches a bin.
                s.terrain = Some(t);
                if mixed {
                    rep.mixed += 1;
                    s.drop_for(DropReason::MixedLandCover);
                    continue;
                }
                rep.classified += 1;
            }
            Err(reason) => {
                match reason {
                    DropReason::OffRaster => rep.off_raster += 1,
                    DropReason::Stationary => rep.stationary += 1,
                    _ => rep.nodata += 1,
                }
                s.drop_for(reason);
            }
        }
    }
    if candidates > 0 && rep.off_raster == candidates {
        let g = rasters.dem.raster.grid;
        let first = samples
            .iter()
            .find(|s| s.dropped == Some(DropReason::OffRaster));
        return Err(Error::Invalid(format!(
            "none of the {candidates} samples lies on {} (x {:.0}…{:.0}, y {:.0}…{:.0}, EPSG:{}); \
             the first is at x = {:.0}, y = {:.0}. Is this the right site, and are the recording \
             and the site in the same area?",
            rasters.dem.raster.path.display(),
            g.min_x,
            g.min_x + g.cols as f64 * g.cell_m,
            g.max_y - g.rows as f64 * g.cell_m,
            g.max_y,
            g.epsg,
            first.map(|s| s.x).unwrap_or(f64::NAN),
            first.map(|s| s.y).unwrap_or(f64::NAN),
        )));
    }
    if candidates > 0 && rep.classified + rep.mixed == 0 && rep.nodata > 0 {
        return Err(Error::Invalid(format!(
            "none of the {candidates} samples lies on data: {} on nodata cells of {} or {}, {} off \
             the rasters, {} stationary",
            rep.nodata,
            rasters.dem.raster.path.display(),
            rasters.land_cover.raster.path.display(),
            rep.off_raster,
            rep.stationary
        )));
    }
    Ok(rep)
}

/// A block of a raster and the window around it with a one-cell halo (clipped at the raster's
/// edges), for 3×3 operators computed block by block: the result equals the whole-raster one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HaloBlock {
    /// The block: first column and row, width and height.
    pub c0: usize,
    /// First row of the block.
    pub r0: usize,
    /// Block width.
    pub w: usize,
    /// Block height.
    pub h: usize,
    /// The window to read: first column and row, width and height.
    pub hc0: usize,
    /// First row of the window.
    pub hr0: usize,
    /// Window width.
    pub hw: usize,
    /// Window height.
    pub hh: usize,
}

impl HaloBlock {
    /// Index into the halo window of block cell (`c`, `r`) (relative to the block).
    #[inline]
    pub fn halo_index(&self, c: usize, r: usize) -> usize {
        (self.r0 + r - self.hr0) * self.hw + (self.c0 + c - self.hc0)
    }
}

/// The Horn gradient over `block`'s halo window of a DEM, read and checked (finite or nodata,
/// elevations in range); index it with [`HaloBlock::halo_index`].
pub(crate) fn block_gradient(
    dem: &gdal::Dataset,
    dem_path: &Path,
    nodata: Option<f64>,
    block: &HaloBlock,
    cell_m: f64,
) -> Result<super::Gradient> {
    let (c0, r0, w, h) = (block.hc0, block.hr0, block.hw, block.hh);
    let z = read_window::<f32>(dem, dem_path, 1, c0, r0, w, h)?;
    super::dem::check_window(dem_path, &z, (c0, r0), w, nodata)?;
    Ok(horn_gradient(&z, w, h, cell_m, nodata.map(|v| v as f32)))
}

/// The [`BLOCK`]-sized blocks of a grid, row by row, with their halo windows; `progress` (if
/// any) gets the number of blocks as its length and advances by one per block.
pub fn halo_blocks<'a>(
    grid: &GridSpec,
    progress: Option<&'a dyn crate::progress::Progress>,
) -> impl Iterator<Item = HaloBlock> + use<'a> {
    halo_blocks_in(grid, 0..grid.rows, progress)
}

/// The blocks of [`halo_blocks`] whose rows lie in `rows` (which starts on a block row), their
/// halos still reaching into the rows around (a tile of the map equals the same rows of the
/// whole map).
pub(crate) fn halo_blocks_in<'a>(
    grid: &GridSpec,
    rows_in: std::ops::Range<usize>,
    progress: Option<&'a dyn crate::progress::Progress>,
) -> impl Iterator<Item = HaloBlock> + use<'a> {
    let (cols, rows) = (grid.cols, grid.rows);
    let end = rows_in.end.min(rows);
    if let Some(b) = progress {
        b.set_length((cols.div_ceil(BLOCK) * (end - rows_in.start).div_ceil(BLOCK)) as u64);
    }
    (rows_in.start..end)
        .step_by(BLOCK)
        .flat_map(move |r0| {
            (0..cols).step_by(BLOCK).map(move |c0| {
                let (w, h) = (BLOCK.min(cols - c0), BLOCK.min(end - r0));
                let (hc0, hr0) = (c0.saturating_sub(1), r0.saturating_sub(1));
                let (hc1, hr1) = ((c0 + w + 1).min(cols), (r0 + h + 1).min(rows));
                HaloBlock {
                    c0,
                    r0,
                    w,
                    h,
                    hc0,
                    hr0,
                    hw: hc1 - hc0,
                    hh: hr1 - hr0,
                }
            })
        })
        .inspect(move |_| {
            if let Some(b) = progress {
                b.inc(1);
            }
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::geotiff::{Band, read_band, write_bands};

    fn grid(epsg: u32, cols: usize, rows: usize) -> GridSpec {
        GridSpec {
            min_x: 500_000.0,
            max_y: 5_200_000.0,
            cell_m: 2.0,
            cols,
            rows,
            epsg,
        }
    }

    /// A bumpy DEM with a nodata hole, and a two-class land cover.
    fn site(dir: &Path, lc_epsg: u32) -> SiteConfig {
        let g = grid(32633, 600, 300);
        let dem: Vec<f32> = (0..g.cols * g.rows)
            .map(|i| {
                let (c, r) = ((i % g.cols) as f32, (i / g.cols) as f32);
                if (c - 400.0).abs() < 3.0 && (r - 100.0).abs() < 3.0 {
                    -9999.0
                } else {
                    0.2 * c + 0.001 * r * r + (0.05 * c).sin() * 3.0
                }
            })
            .collect();
        let lc: Vec<u8> = (0..g.cols * g.rows)
            .map(|i| if i % g.cols < 300 { 1 } else { 2 })
            .collect();
        let nd = crate::io::geotiff::WriteOptions {
            nodata: Some(-9999.0),
            ..Default::default()
        };
        write_bands(
            &dir.join("dem.tif"),
            &g,
            &[Band {
                description: "elevation_m",
                values: &dem,
            }],
            &nd,
        )
        .unwrap();
        write_bands(
            &dir.join("lc.tif"),
            &grid(lc_epsg, 600, 300),
            &[Band {
                description: "land_cover",
                values: &lc,
            }],
            &Default::default(),
        )
        .unwrap();
        let text = "[site]\nname = \"t\"\ndem = \"dem.tif\"\nland_cover = \"lc.tif\"\ncrs = \"EPSG:32633\"\n\n\
                    [[legend]]\ncode = 1\nabbr = \"NF\"\nname = \"forest\"\ncolor = \"#00ff00\"\n\n\
                    [[legend]]\ncode = 2\nabbr = \"RO\"\nname = \"road\"\ncolor = \"#888888\"\n";
        std::fs::write(dir.join("site.toml"), text).unwrap();
        SiteConfig::load(&dir.join("site.toml")).unwrap()
    }

    #[test]
    fn tiled_terrain_equals_the_whole_raster_computation() {
        let dir = tempfile::tempdir().unwrap();
        let s = site(dir.path(), 32633);
        let out = dir.path().join("terrain.tif");
        crate::terrain::export::write_terrain(&s.dem_path(), &out, None, Default::default(), None)
            .unwrap();
        let dem = read_band::<f32>(&s.dem_path(), 1).unwrap();
        let g = horn_gradient(&dem.values, 600, 300, 2.0, Some(-9999.0));
        let slope = read_band::<f32>(&out, 1).unwrap();
        let dzdx = read_band::<f32>(&out, 3).unwrap();
        for i in 0..600 * 300 {
            if g.dz_dx[i].is_nan() {
                assert_eq!(slope.values[i], -9999.0);
            } else {
                assert!((slope.values[i] - g.slope_deg(i)).abs() < 1e-4, "cell {i}");
                assert_eq!(dzdx.values[i], g.dz_dx[i]);
            }
        }
        assert_eq!(
            crate::io::geotiff::band_descriptions(&out).unwrap(),
            ["slope_deg", "aspect_deg", "dz_dx", "dz_dy"]
        );
        // Point lookups agree with the raster computation too (block edges included).
        let mut r = SiteRasters::open(&s).unwrap();
        for (c, row) in [
            (10usize, 10usize),
            (255, 255),
            (256, 256),
            (599, 0),
            (0, 299),
        ] {
            let (gx, gy) = r.gradient_at(c, row).unwrap().unwrap();
            let i = row * 600 + c;
            assert!((gx - g.dz_dx[i] as f64).abs() < 1e-5 && (gy - g.dz_dy[i] as f64).abs() < 1e-5);
        }
        assert_eq!(
            r.gradient_at(402, 100).unwrap(),
            None,
            "nodata inside the 3×3 window"
        );
    }

    #[test]
    fn samples_off_the_raster_or_on_nodata_are_dropped_and_counted() {
        let dir = tempfile::tempdir().unwrap();
        let s = site(dir.path(), 32633);
        let mut r = SiteRasters::open(&s).unwrap();
        let at = |x: f64, y: f64| Sample {
            recording: 0,
            t: 0.0,
            x,
            y,
            heading_deg: 90.0,
            turn_deg: 0.0,
            values: [1.0, -2.0, 0.01],
            dropped: None,
            terrain: None,
            ends: [(x, y); 2],
        };
        let (x0, y0) = (500_000.0, 5_200_000.0);
        let mut samples = vec![
            at(x0 + 100.0, y0 - 100.0),  // forest, class by the east-facing gradient
            at(x0 + 801.0, y0 - 201.0),  // in the nodata hole
            at(x0 - 50.0, y0 - 100.0),   // west of the raster
            at(x0 + 1000.0, y0 - 100.0), // road
        ];
        let edges = crate::config::paper::slope_edges_deg();
        let along = SlopeClassing {
            edges: &edges,
            mode: crate::config::SlopeMode::AlongHeading,
        };
        let rep = classify_samples(&mut samples, &s, &mut r, &along, true).unwrap();
        assert_eq!((rep.classified, rep.nodata, rep.off_raster), (2, 1, 1));
        let t = samples[0].terrain.unwrap();
        assert_eq!(t.land_cover, 1);
        assert!(
            t.slope_deg > 1.0 && t.slope_class == 0,
            "driving east climbs gently: {}",
            t.slope_deg
        );
        assert_eq!(samples[3].terrain.unwrap().land_cover, 2);
        assert_eq!(samples[1].dropped, Some(DropReason::Nodata));
        assert_eq!(samples[2].dropped, Some(DropReason::OffRaster));
        let mut far = vec![at(0.0, 0.0); 3];
        let e = classify_samples(&mut far, &s, &mut r, &along, true).unwrap_err();
        assert!(
            e.to_string().contains("none of the 3 samples lies on"),
            "{e}"
        );
    }

    #[test]
    fn rasters_in_different_crs_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let s = site(dir.path(), 32632);
        let e = SiteRasters::open(&s).err().unwrap().to_string();
        assert!(
            e.contains("CRS mismatch") && e.contains("EPSG:32632"),
            "{e}"
        );
    }
}
