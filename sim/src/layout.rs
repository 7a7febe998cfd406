//! The simulated site's layout: its grid constants, land-cover codes, the valley's geometry and
//! the [`Layout`] every generator phase shares (`site.rs` builds the rasters, `ways.rs` lays the
//! roads and paths; both read this file, neither the other's).

use super::noise::value;
use locomap::io::geotiff::GridSpec;

/// Cell size of the simulated rasters (m).
pub const CELL_M: f64 = 2.0;
/// Columns and rows of the simulated rasters.
pub const SIZE: usize = 1000;

/// Land-cover codes of the simulated site (the paper's Fig. 3c classes).
pub mod code {
    pub const NF: u8 = 1;
    pub const SL: u8 = 2;
    pub const DR: u8 = 3;
    pub const P: u8 = 4;
    pub const RO: u8 = 5;
    pub const AM: u8 = 6;
    pub const DV: u8 = 7;
    pub const LV: u8 = 8;
    pub const MV: u8 = 9;
    pub const HV: u8 = 10;
    pub const RI: u8 = 11;
    pub const L: u8 = 12;
    pub const B: u8 = 13;
    pub const WR: u8 = 14;
    pub const S: u8 = 15;
    pub const C: u8 = 16;
    pub const F: u8 = 17;
}

/// One laid-out road or path: its land cover and its centre line (local metres).
pub struct Way {
    pub code: u8,
    pub name: &'static str,
    pub line: Vec<(f64, f64)>,
}

/// Landmarks of the site in local metres (u east, v north from the south-west corner).
#[derive(Clone, Copy, Debug)]
pub struct Places {
    pub village: (f64, f64),
    pub hut: (f64, f64),
    pub alpine_pasture: (f64, f64),
    pub summit: (f64, f64),
    pub lake: (f64, f64),
}

pub(crate) fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Geometry of the valley shared by the generators.
pub(crate) struct Valley {
    seed: u64,
}

impl Valley {
    /// u of the valley axis at northing v.
    pub(crate) fn axis(&self, v: f64) -> f64 {
        420.0
            + 70.0 * (std::f64::consts::TAU * v / 1700.0 + 0.6).sin()
            + 25.0 * value(self.seed ^ 11, 0.0, v, 400.0)
    }
    /// u of the river at v.
    pub(crate) fn river(&self, v: f64) -> f64 {
        self.axis(v) - 25.0 + 9.0 * (v / 55.0).sin()
    }
    /// Valley-floor elevation at v (the river flows south).
    pub(crate) fn floor(&self, v: f64) -> f64 {
        1150.0 + 0.018 * v
    }
}

/// What every phase of [`crate::site::build`] shares: the seed, the grid and the valley's geometry.
pub(crate) struct Layout {
    pub(crate) seed: u64,
    pub(crate) cols: usize,
    pub(crate) rows: usize,
    pub(crate) n: usize,
    pub(crate) valley: Valley,
    pub(crate) lake_c: (f64, f64),
}

impl Layout {
    pub(crate) fn new(seed: u64, grid: GridSpec) -> Self {
        let valley = Valley { seed };
        let lake_c = (valley.axis(1520.0) + 5.0, 1520.0);
        Self {
            seed,
            cols: grid.cols,
            rows: grid.rows,
            n: grid.cols * grid.rows,
            valley,
            lake_c,
        }
    }

    /// Local metres (u east, v north) of the centre of cell `i`.
    pub(crate) fn uv(&self, i: usize) -> (f64, f64) {
        let (c, r) = (i % self.cols, i / self.cols);
        (
            (c as f64 + 0.5) * CELL_M,
            ((self.rows - 1 - r) as f64 + 0.5) * CELL_M,
        )
    }

    /// The cell under local metres (u, v), clamped to the grid.
    pub(crate) fn cell_of(&self, (u, v): (f64, f64)) -> usize {
        let c = ((u / CELL_M).floor() as usize).min(self.cols - 1);
        let r = self.rows - 1 - ((v / CELL_M).floor() as usize).min(self.rows - 1);
        r * self.cols + c
    }

    pub(crate) fn in_lake(&self, u: f64, v: f64) -> bool {
        let (du, dv) = ((u - self.lake_c.0) / 85.0, (v - self.lake_c.1) / 150.0);
        du * du + dv * dv + 0.25 * value(self.seed ^ 21, u, v, 60.0) < 1.0
    }

    pub(crate) fn places(&self) -> Places {
        let valley = &self.valley;
        Places {
            village: (valley.axis(620.0) + 75.0, 620.0),
            hut: (valley.axis(980.0) + 110.0 + 560.0, 980.0),
            alpine_pasture: (valley.axis(1250.0) + 110.0 + 1010.0, 1250.0),
            summit: (1960.0, 1620.0),
            lake: self.lake_c,
        }
    }
}
