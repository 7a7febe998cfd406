//! Start and goal of a route: the cell under a point, moved to the nearest passable cell when
//! it is impassable or nodata. One rule for `locomap plan` and `locomap run`.

use super::{LayeredMap, nearest_passable, passable};
use crate::grid::GridSpec;

/// How far [cells] an endpoint on impassable ground may move to reach passable ground.
pub const SNAP_RADIUS_CELLS: usize = 50;

/// A resolved endpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Endpoint {
    /// The cell the route starts or ends on.
    pub cell: usize,
    /// The point asked for.
    pub asked: (f64, f64),
    /// Where the endpoint moved to (the cell centre), when the asked cell was impassable.
    pub snapped_to: Option<(f64, f64)>,
}

impl Endpoint {
    /// "moved from (x, y) to the nearest passable cell at (x, y), d m away", when it moved.
    pub(crate) fn snap_note(&self) -> Option<String> {
        let (x, y) = self.snapped_to?;
        let (ax, ay) = self.asked;
        Some(format!(
            "({ax:.1}, {ay:.1}) is on an impassable cell; moved to the nearest passable cell at \
             ({x:.1}, {y:.1}), {:.0} m away",
            (x - ax).hypot(y - ay)
        ))
    }
}

/// The cell under `xy` (in the grid's CRS), or the sentence saying it is off the map.
pub fn cell_on_grid(g: &GridSpec, xy: (f64, f64)) -> Result<usize, String> {
    let (x, y) = xy;
    let (c, r) = g.cell_of(x, y).ok_or_else(|| {
        format!(
            "({x:.1}, {y:.1}) is outside the map (x {:.0}…{:.0}, y {:.0}…{:.0}, EPSG:{})",
            g.min_x,
            g.min_x + g.cols as f64 * g.cell_m,
            g.max_y - g.rows as f64 * g.cell_m,
            g.max_y,
            g.epsg
        )
    })?;
    Ok(r * g.cols + c)
}

/// The cell of `xy` (in the map's CRS) to plan from or to. A point off the map is an error; a
/// point on an impassable or nodata cell moves to the nearest passable cell within
/// [`SNAP_RADIUS_CELLS`] when `snap` is set, and is an error naming that cell when not.
/// The error is a sentence about the point, for the caller to prefix with a flag or a route.
pub fn resolve_endpoint(
    map: &LayeredMap,
    xy: (f64, f64),
    impassable: f64,
    snap: bool,
) -> Result<Endpoint, String> {
    let g = &map.grid;
    let (x, y) = xy;
    let i = cell_on_grid(g, xy)?;
    if passable(map, i, impassable) {
        return Ok(Endpoint {
            cell: i,
            asked: xy,
            snapped_to: None,
        });
    }
    let near = nearest_passable(map, i, impassable, SNAP_RADIUS_CELLS);
    let centre = |j: usize| g.cell_centre(j % g.cols, j / g.cols);
    match (near, snap) {
        (Some(j), true) => Ok(Endpoint {
            cell: j,
            asked: xy,
            snapped_to: Some(centre(j)),
        }),
        (Some(j), false) => {
            let (nx, ny) = centre(j);
            Err(format!(
                "({x:.1}, {y:.1}) is on an impassable or nodata cell; the nearest passable cell \
                 is at ({nx:.1}, {ny:.1}) (pass --snap to start there)"
            ))
        }
        (None, _) => Err(format!(
            "({x:.1}, {y:.1}) is on an impassable or nodata cell and no passable cell is within \
             {SNAP_RADIUS_CELLS} cells ({:.0} m)",
            SNAP_RADIUS_CELLS as f64 * g.cell_m
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;

    /// A 200 × 1 strip, impassable except for the cell at column `open`.
    fn strip(open: usize) -> LayeredMap {
        let grid = GridSpec {
            cols: 200,
            rows: 1,
            min_x: 0.0,
            max_y: 10.0,
            cell_m: 10.0,
            epsg: 32633,
        };
        let mut costs = vec![1.0f32; 200];
        costs[open] = 0.5;
        LayeredMap::from_layers(grid, vec![costs])
    }

    #[test]
    fn snaps_within_the_radius_and_says_how_far() {
        let map = strip(SNAP_RADIUS_CELLS);
        let e = resolve_endpoint(&map, (5.0, 5.0), 1.0, true).unwrap();
        assert_eq!(e.cell, SNAP_RADIUS_CELLS);
        assert_eq!(e.snapped_to, Some((505.0, 5.0)));
        assert!(e.snap_note().unwrap().contains("500 m away"), "{e:?}");
        // Without --snap: refused, naming the cell it would have moved to.
        let err = resolve_endpoint(&map, (5.0, 5.0), 1.0, false).unwrap_err();
        assert!(
            err.contains("nearest passable cell is at (505.0, 5.0)"),
            "{err}"
        );
    }

    #[test]
    fn one_radius_for_every_caller() {
        // One cell beyond the radius: refused with or without snapping, with the same message.
        let map = strip(SNAP_RADIUS_CELLS + 1);
        let a = resolve_endpoint(&map, (5.0, 5.0), 1.0, true).unwrap_err();
        let b = resolve_endpoint(&map, (5.0, 5.0), 1.0, false).unwrap_err();
        assert_eq!(a, b);
        assert!(
            a.contains("no passable cell is within 50 cells (500 m)"),
            "{a}"
        );
    }

    #[test]
    fn off_the_map_is_refused() {
        let err = resolve_endpoint(&strip(0), (-5.0, 5.0), 1.0, true).unwrap_err();
        assert!(err.contains("outside the map"), "{err}");
    }
}
