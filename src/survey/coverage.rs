//! Coverage of what was driven: per class of the table, the samples driven, its provenance and
//! the share of the map (cell-headings) it covers, and so the share of the map whose cost rests
//! on measurement, on filling, or on nothing. Written as `coverage.csv`, `coverage.tif` (per
//! cell the weakest basis over its headings, and how many of its headings are measured) and,
//! drawn by `report`, `coverage.png`.

use super::classes::{BlockClasses, NO_CLASS};
use crate::config::SiteConfig;
use crate::error::Result;
use crate::heading::Headings;
use crate::io::geotiff::{TiledWriter, WriteOptions};
use crate::io::table::{TableColumn, write_table};
use crate::table::{CostTable, Provenance};
use crate::terrain::blocks::{SiteBlock, SiteBlocks};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// On what a cell-heading's cost rests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// A land cover the site blocks (no driving needed to know).
    Blocked,
    /// At least ε samples of the class (measured, saturated, over the limit).
    Measured,
    /// Attempted and not traversable (an attempt mark, or steeper than one).
    Marked,
    /// Interpolated or extrapolated from measured classes of the same land cover.
    Filled,
    /// Nothing: never driven enough and not filled (the fallback).
    Unknown,
}

impl Basis {
    /// Every basis, strongest first (a cell's basis is the weakest of its headings').
    pub const ALL: [Basis; 5] = [
        Basis::Blocked,
        Basis::Measured,
        Basis::Marked,
        Basis::Filled,
        Basis::Unknown,
    ];

    /// The basis of a table cell's provenance.
    pub fn of(p: Provenance) -> Self {
        match p {
            Provenance::Blocked => Basis::Blocked,
            Provenance::Measured | Provenance::Saturated | Provenance::OverLimit => Basis::Measured,
            Provenance::NotTraversable => Basis::Marked,
            Provenance::Interpolated | Provenance::Extrapolated | Provenance::Predicted(_) => {
                Basis::Filled
            }
            Provenance::Fallback => Basis::Unknown,
        }
    }

    /// The name used in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Basis::Blocked => "blocked",
            Basis::Measured => "measured",
            Basis::Marked => "marked",
            Basis::Filled => "filled",
            Basis::Unknown => "unknown",
        }
    }

    /// Its value in the `basis` band of `coverage.tif` (1–5; [`BASIS_NODATA`] is nodata).
    pub fn code(self) -> u8 {
        self as u8 + 1
    }
}

/// Nodata of `coverage.tif`.
pub const BASIS_NODATA: u8 = 255;

/// One class of the table and the part of the map it covers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassCoverage {
    /// Index into the table's cells.
    pub index: usize,
    /// Land-cover code.
    pub land_cover: u8,
    /// Slope class.
    pub slope_class: i32,
    /// Training samples driven in the class.
    pub n: usize,
    /// The table's provenance.
    pub provenance: Provenance,
    /// On what its cost rests.
    pub basis: Basis,
    /// Cell-headings of the map in the class.
    pub cell_headings: u64,
    /// Cell-headings in the class per heading.
    pub per_heading: Vec<u64>,
}

/// What [`coverage`] found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coverage {
    /// Platform of the table.
    pub platform: String,
    /// Heading names (the map's).
    pub headings: Vec<String>,
    /// ε of the table.
    pub min_samples: usize,
    /// Cells with data.
    pub data_cells: u64,
    /// Every class of the table, in table order.
    pub classes: Vec<ClassCoverage>,
    /// Share of the data cell-headings per basis [%], in [`Basis::ALL`] order.
    pub basis_pct: Vec<(Basis, f64)>,
    /// The `basis` band decimated for the figure (row-major, [`BASIS_NODATA`] for nodata).
    #[serde(skip)]
    pub preview: Vec<u8>,
    /// Preview columns and rows, and the size of a preview cell [m].
    #[serde(skip)]
    pub preview_size: (usize, usize, f64),
}

impl Coverage {
    /// The share [%] of the map's cell-headings whose cost rests on `b`.
    pub fn pct(&self, b: Basis) -> f64 {
        self.basis_pct
            .iter()
            .find(|(x, _)| *x == b)
            .map_or(0.0, |(_, p)| *p)
    }

    /// Share [%] of the map's cell-headings in class `c`.
    pub(crate) fn class_pct(&self, c: &ClassCoverage) -> f64 {
        100.0 * c.cell_headings as f64
            / (self.data_cells * self.headings.len() as u64).max(1) as f64
    }
}

/// The coverage of `table` on the site with `headings` headings; with `tif`, its per-cell
/// bands are written there block by block (memory stays flat in the raster size).
pub fn coverage(
    site: &SiteConfig,
    open: Option<super::classes::SiteHandles>,
    table: &CostTable,
    headings: usize,
    tif: Option<&Path>,
) -> Result<Coverage> {
    let mut opened = None;
    let (dem, land_cover) = super::classes::given_or_open(open, site, &mut opened)?;
    let blocks = SiteBlocks::new(dem, Some(land_cover))?;
    let mut tally = CoverageTally::new(site, table, headings, tif, &blocks)?;
    blocks.for_each(None, |b| tally.add(b))?;
    tally.finish()
}

/// The coverage counted block by block: fed by [`coverage`], or by the map's pass over the
/// site in a run (`costmap::write_layers_on`'s `also`), so both read each block once.
pub(crate) struct CoverageTally<'t> {
    table: &'t CostTable,
    classes: BlockClasses<'t>,
    /// The basis of each class of the table.
    basis: Vec<Basis>,
    /// Cell-headings per class and heading.
    counts: Vec<Vec<u64>>,
    by_basis: [u64; 5],
    data_cells: u64,
    headings: usize,
    writer: Option<TiledWriter<u8>>,
    grid: crate::grid::GridSpec,
    /// Every `stride`-th cell goes into the preview, `pw` preview columns a row.
    stride: usize,
    pw: usize,
    ph: usize,
    preview: Vec<u8>,
}

impl<'t> CoverageTally<'t> {
    /// An empty tally of `table` with `headings` headings on the blocks of `blocks`; with
    /// `tif`, the per-cell bands are written there as blocks come.
    pub fn new(
        site: &SiteConfig,
        table: &'t CostTable,
        headings: usize,
        tif: Option<&Path>,
        blocks: &SiteBlocks,
    ) -> Result<Self> {
        let grid = blocks.grid();
        let writer = match tif {
            Some(p) => Some(coverage_writer(p, &grid, table, headings)?),
            None => None,
        };
        // At most ~600 px on the long side: the figure is read beside two others in the report.
        let stride = grid.cols.max(grid.rows).div_ceil(600).max(1);
        let (pw, ph) = (grid.cols.div_ceil(stride), grid.rows.div_ceil(stride));
        Ok(CoverageTally {
            table,
            classes: BlockClasses::new(site, table, headings, blocks),
            basis: table
                .cells
                .iter()
                .map(|c| Basis::of(c.provenance))
                .collect(),
            counts: vec![vec![0u64; headings]; table.cells.len()],
            by_basis: [0; 5],
            data_cells: 0,
            headings,
            writer,
            grid,
            stride,
            pw,
            ph,
            preview: vec![BASIS_NODATA; pw * ph],
        })
    }

    /// Counts block `site_block` (and writes its bands).
    pub fn add(&mut self, site_block: &SiteBlock) -> Result<()> {
        self.classes.of(site_block)?;
        let (b, headings) = (&site_block.block, self.headings);
        let n = b.w * b.h;
        let (mut band, mut measured) = (vec![BASIS_NODATA; n], vec![BASIS_NODATA; n]);
        for o in 0..n {
            if self.classes.gradients[o].0.is_nan() {
                continue;
            }
            self.data_cells += 1;
            let cell = &self.classes.classes[o * headings..(o + 1) * headings];
            let (weakest, m) =
                weakest_basis(cell, &self.basis, &mut self.counts, &mut self.by_basis);
            band[o] = weakest.code();
            measured[o] = m;
            let (gr, gc) = (b.r0 + o / b.w, b.c0 + o % b.w);
            if gr % self.stride == 0 && gc % self.stride == 0 {
                self.preview[(gr / self.stride) * self.pw + gc / self.stride] = weakest.code();
            }
        }
        if let Some(w) = self.writer.as_mut() {
            w.write_window(0, b.c0, b.r0, b.w, b.h, band)?;
            w.write_window(1, b.c0, b.r0, b.w, b.h, measured)?;
        }
        Ok(())
    }

    /// The coverage of every block added (the bands' file finished).
    pub fn finish(self) -> Result<Coverage> {
        if let Some(w) = self.writer {
            w.finish()?;
        }
        let table = self.table;
        let headings = self.headings;
        let h = Headings::new(headings);
        let total = (self.data_cells * headings as u64).max(1) as f64;
        Ok(Coverage {
            platform: table.platform.clone(),
            headings: (0..headings).map(|k| h.name(k)).collect(),
            min_samples: table.min_samples,
            data_cells: self.data_cells,
            classes: class_rows(table, &self.basis, self.counts),
            basis_pct: Basis::ALL
                .iter()
                .map(|&b| (b, 100.0 * self.by_basis[b as usize] as f64 / total))
                .collect(),
            preview: self.preview,
            preview_size: (self.pw, self.ph, self.stride as f64 * self.grid.cell_m),
        })
    }
}

/// A cell's weakest basis over its headings and how many headings are measured; counts each
/// heading's class and basis.
fn weakest_basis(
    classes: &[u16],
    basis: &[Basis],
    counts: &mut [Vec<u64>],
    by_basis: &mut [u64; 5],
) -> (Basis, u8) {
    let (mut weakest, mut measured) = (Basis::Blocked, 0u8);
    for (k, &cl) in classes.iter().enumerate() {
        let bk = if cl == NO_CLASS {
            Basis::Blocked
        } else {
            counts[cl as usize][k] += 1;
            basis[cl as usize]
        };
        by_basis[bk as usize] += 1;
        weakest = weakest.max(bk);
        measured += (bk == Basis::Measured) as u8;
    }
    (weakest, measured)
}

/// The coverage raster's writer: bands `basis` and `measured_headings`, the basis codes and
/// the table it was made from in its metadata.
fn coverage_writer(
    path: &Path,
    grid: &crate::grid::GridSpec,
    table: &CostTable,
    headings: usize,
) -> Result<TiledWriter<u8>> {
    TiledWriter::<u8>::create(
        path,
        grid,
        &["basis", "measured_headings"],
        &WriteOptions {
            nodata: Some(BASIS_NODATA as f64),
            metadata: &[
                ("PLATFORM", table.platform.clone()),
                ("CONFIG_HASH", table.config_hash.clone()),
                (
                    "BASIS_CODES",
                    Basis::ALL
                        .iter()
                        .map(|b| format!("{}={}", b.code(), b.as_str()))
                        .collect::<Vec<_>>()
                        .join(","),
                ),
                ("HEADINGS", headings.to_string()),
            ],
            ..Default::default()
        },
    )
}

fn class_rows(table: &CostTable, basis: &[Basis], counts: Vec<Vec<u64>>) -> Vec<ClassCoverage> {
    table
        .cells
        .iter()
        .zip(counts)
        .enumerate()
        .map(|(index, (c, per_heading))| ClassCoverage {
            index,
            land_cover: c.land_cover,
            slope_class: c.slope_class,
            n: c.n,
            provenance: c.provenance,
            basis: basis[index],
            cell_headings: per_heading.iter().sum(),
            per_heading,
        })
        .collect()
}

/// `coverage.csv`: one row per class of `table` (the coverage's) — samples, provenance, basis,
/// and the share of the map's cell-headings it covers, in all and per heading [%].
pub(crate) fn write_coverage_csv(path: &Path, cov: &Coverage, table: &CostTable) -> Result<()> {
    let c = &cov.classes;
    let per = (cov.data_cells.max(1)) as f64;
    let mut cols = crate::table::io::class_columns(table);
    cols.extend([
        TableColumn::int("n", c.iter().map(|x| x.n as i64).collect()),
        TableColumn::text(
            "provenance",
            c.iter()
                .map(|x| x.provenance.as_str().to_string())
                .collect(),
        ),
        TableColumn::text(
            "basis",
            c.iter().map(|x| x.basis.as_str().to_string()).collect(),
        ),
        TableColumn::f64(
            "map_share_pct",
            c.iter().map(|x| cov.class_pct(x)).collect(),
            3,
        ),
    ]);
    for (k, name) in cov.headings.iter().enumerate() {
        cols.push(TableColumn::f64(
            &format!("share_{name}_pct"),
            c.iter()
                .map(|x| 100.0 * x.per_heading[k] as f64 / per)
                .collect(),
            3,
        ));
    }
    write_table(path, &cols)
}

#[cfg(test)]
#[path = "coverage_tests.rs"]
mod tests;
