//! The north-up grid every raster of locomap lies on: a leaf module (no GDAL), so the planner,
//! the cost lookup and any GDAL-free code can hold and index a grid. GDAL's readers and
//! writers (`io::geotiff`) make it from and into geotransforms.

/// A north-up grid: top-left corner, square cells, size and CRS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpec {
    /// x of the grid's west edge (CRS units, metres).
    pub min_x: f64,
    /// y of the grid's north edge (CRS units, metres).
    pub max_y: f64,
    /// Cell size (metres).
    pub cell_m: f64,
    /// Number of columns.
    pub cols: usize,
    /// Number of rows.
    pub rows: usize,
    /// EPSG code of the CRS.
    pub epsg: u32,
}

impl GridSpec {
    /// The GDAL geotransform of this grid.
    pub(crate) fn geo_transform(&self) -> [f64; 6] {
        [self.min_x, self.cell_m, 0.0, self.max_y, 0.0, -self.cell_m]
    }

    /// Centre of cell (col, row) in CRS coordinates.
    pub fn cell_centre(&self, col: usize, row: usize) -> (f64, f64) {
        (
            self.min_x + (col as f64 + 0.5) * self.cell_m,
            self.max_y - (row as f64 + 0.5) * self.cell_m,
        )
    }

    /// The grid's extent: (min x, min y, max x, max y).
    pub fn extent(&self) -> (f64, f64, f64, f64) {
        (
            self.min_x,
            self.max_y - self.rows as f64 * self.cell_m,
            self.min_x + self.cols as f64 * self.cell_m,
            self.max_y,
        )
    }

    /// The cell containing (x, y), or `None` outside the grid. A point on a cell's west or
    /// north edge belongs to that cell; the grid's east and south edges lie outside.
    ///
    /// ```
    /// use locomap::grid::GridSpec;
    /// let g = GridSpec { min_x: 100.0, max_y: 50.0, cell_m: 10.0, cols: 3, rows: 2, epsg: 32633 };
    /// assert_eq!(g.cell_of(100.0, 50.0), Some((0, 0)));
    /// assert_eq!(g.cell_of(125.0, 31.0), Some((2, 1)));
    /// assert_eq!(g.cell_of(130.0, 45.0), None); // the east edge
    /// assert_eq!(g.cell_of(g.cell_centre(1, 1).0, g.cell_centre(1, 1).1), Some((1, 1)));
    /// ```
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let c = ((x - self.min_x) / self.cell_m).floor();
        let r = ((self.max_y - y) / self.cell_m).floor();
        if c < 0.0 || r < 0.0 || c >= self.cols as f64 || r >= self.rows as f64 {
            None
        } else {
            Some((c as usize, r as usize))
        }
    }
}
