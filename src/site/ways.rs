//! Ways burnt into a land-cover grid: every cell whose centre lies within half the way's width of
//! the line (at least half a cell, so a narrow path stays a connected chain of cells) takes the
//! way's class. Hand-written: GDAL's rasteriser burns a line one cell wide (or needs buffered
//! polygons), and the distance rule is five lines.

use crate::grid::GridSpec;

/// Burns `line` (in the grid's CRS) with `width_m` as `code`; returns the cells it set.
pub(crate) fn burn_line(
    codes: &mut [u8],
    grid: &GridSpec,
    line: &[(f64, f64)],
    width_m: f64,
    code: u8,
) -> usize {
    let radius = (width_m / 2.0).max(grid.cell_m / 2.0);
    let mut set = 0;
    for seg in line.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let (x0, x1) = (a.0.min(b.0) - radius, a.0.max(b.0) + radius);
        let (y0, y1) = (a.1.min(b.1) - radius, a.1.max(b.1) + radius);
        let col = |x: f64| ((x - grid.min_x) / grid.cell_m).floor();
        let row = |y: f64| ((grid.max_y - y) / grid.cell_m).floor();
        let (c0, c1) = (col(x0).max(0.0), col(x1).min(grid.cols as f64 - 1.0));
        let (r0, r1) = (row(y1).max(0.0), row(y0).min(grid.rows as f64 - 1.0));
        if c0 > c1 || r0 > r1 {
            continue;
        }
        for r in r0 as usize..=r1 as usize {
            for c in c0 as usize..=c1 as usize {
                let p = grid.cell_centre(c, r);
                if distance_to_segment(p, a, b) <= radius {
                    let cell = &mut codes[r * grid.cols + c];
                    if *cell != code {
                        *cell = code;
                        set += 1;
                    }
                }
            }
        }
    }
    set
}

/// Euclidean distance from `p` to the segment `a`–`b`.
fn distance_to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    };
    let (qx, qy) = (a.0 + t * dx, a.1 + t * dy);
    ((p.0 - qx).powi(2) + (p.1 - qy).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> GridSpec {
        GridSpec {
            min_x: 0.0,
            max_y: 20.0,
            cell_m: 2.0,
            cols: 10,
            rows: 10,
            epsg: 32633,
        }
    }

    /// A horizontal 6 m road along y = 11 burns the rows whose centres are within 3 m (y = 9, 11,
    /// 13: rows 5, 4, 3) from x = 3 to 15 plus the 3 m caps (centres x = 1 … 17).
    #[test]
    fn a_road_burns_the_cells_within_half_its_width() {
        let g = grid();
        let mut codes = vec![0u8; 100];
        let n = burn_line(&mut codes, &g, &[(3.0, 11.0), (15.0, 11.0)], 6.0, 5);
        let burnt: Vec<(usize, usize)> = (0..100)
            .filter(|i| codes[*i] == 5)
            .map(|i| (i % 10, i / 10))
            .collect();
        let mut want = Vec::new();
        for r in 3..=5 {
            for c in 0..=8 {
                let (x, y) = g.cell_centre(c, r);
                if distance_to_segment((x, y), (3.0, 11.0), (15.0, 11.0)) <= 3.0 {
                    want.push((c, r));
                }
            }
        }
        want.sort_by_key(|&(c, r)| (r, c));
        assert_eq!(burnt, want);
        assert_eq!(n, want.len());
        // Centres (1, 11) and (17, 11) are 2 m beyond the ends: inside the cap; (1, 9) is 2.8 m.
        assert!(burnt.contains(&(0, 4)) && burnt.contains(&(8, 4)) && burnt.contains(&(0, 5)));
        assert!(!burnt.contains(&(9, 4)));
    }

    /// A path narrower than a cell still gives a chain of cells every 8-neighbour step apart.
    #[test]
    fn a_narrow_diagonal_path_stays_connected() {
        let g = grid();
        let mut codes = vec![0u8; 100];
        burn_line(&mut codes, &g, &[(1.0, 19.0), (19.0, 1.0)], 0.5, 4);
        for k in 0..10 {
            assert_eq!(codes[k * 10 + k], 4, "diagonal cell {k}");
        }
    }
}
