//! Horn's 3×3 gradient of a DEM and the slope quantities derived from it.
//!
//! Horn (1981), "Hill shading and the reflectance map": the gradient at a cell is a weighted
//! difference of its eight neighbours (weights 1-2-1). Edges and nodata follow `gdaldem
//! -compute_edges` (GDAL's `GDALGeneric3x3Processing`), so maps, samples and `gdaldem` agree: a
//! neighbour beyond the raster's edge is extrapolated linearly, 2·z(edge) − z(inner), except
//! along the first and last row, where a neighbour beyond the side edge repeats the edge column;
//! a nodata neighbour (or an extrapolation from one) takes the centre's value; a nodata centre
//! gives NaN. One kernel, [`horn_at`], for every caller.

use rayon::prelude::*;

/// The gradient of a DEM: dz/dx (towards east) and dz/dy (towards north), in metres per metre.
pub struct Gradient {
    /// Columns.
    pub cols: usize,
    /// Rows.
    pub rows: usize,
    /// ∂z/∂x (east) per cell, NaN where the window holds nodata.
    pub dz_dx: Vec<f32>,
    /// ∂z/∂y (north) per cell, NaN where the window holds nodata.
    pub dz_dy: Vec<f32>,
}

/// Horn gradient (dz/dx east, dz/dy north) of cell (c, r) of a `cols` × `rows` north-up DEM
/// with square cells of `cell_m` metres, `z(c, r)` giving the elevation or `None` for nodata.
/// `None` when the centre is nodata. Edges and nodata neighbours as in the module header.
#[inline]
pub fn horn_at(
    z: impl Fn(usize, usize) -> Option<f64>,
    (c, r): (usize, usize),
    (cols, rows): (usize, usize),
    cell_m: f64,
) -> Option<(f64, f64)> {
    let centre = z(c, r)?;
    let extrapolate = |edge: Option<f64>, inner: Option<f64>| Some(2.0 * edge? - inner?);
    let tiny = cols < 2 || rows < 2; // nothing to extrapolate from: repeat the edge
    let edge_row = r == 0 || r + 1 == rows;
    let at = |dc: i64, dr: i64| -> f64 {
        let (cc, rr) = (c as i64 + dc, r as i64 + dr);
        let clamp_c = cc.clamp(0, cols as i64 - 1) as usize;
        let clamp_r = rr.clamp(0, rows as i64 - 1) as usize;
        let v = if tiny {
            z(clamp_c, clamp_r)
        } else if rr < 0 || rr >= rows as i64 {
            let inner = if rr < 0 { r + 1 } else { r - 1 };
            extrapolate(z(clamp_c, r), z(clamp_c, inner))
        } else if (cc < 0 || cc >= cols as i64) && !edge_row {
            let inner = if cc < 0 { c + 1 } else { c - 1 };
            extrapolate(z(c, rr as usize), z(inner, rr as usize))
        } else {
            z(clamp_c, rr as usize)
        };
        v.unwrap_or(centre)
    };
    let (a, b, cc_, d, f, g, h, i) = (
        at(-1, -1),
        at(0, -1),
        at(1, -1),
        at(-1, 0),
        at(1, 0),
        at(-1, 1),
        at(0, 1),
        at(1, 1),
    );
    let inv = 1.0 / (8.0 * cell_m);
    Some((
        ((cc_ + 2.0 * f + i) - (a + 2.0 * d + g)) * inv,
        ((a + 2.0 * b + cc_) - (g + 2.0 * h + i)) * inv,
    ))
}

/// Horn gradient of a row-major, north-up DEM with square cells of `cell_m` metres.
/// `nodata` cells (and NaN) give NaN gradients. Interior cells take a fast path with the same
/// arithmetic as [`horn_at`], which edge cells use.
pub fn horn_gradient(
    z: &[f32],
    cols: usize,
    rows: usize,
    cell_m: f64,
    nodata: Option<f32>,
) -> Gradient {
    let is_nd = |v: f32| v.is_nan() || nodata.is_some_and(|nd| v == nd);
    let mut dz_dx = vec![0.0f32; cols * rows];
    let mut dz_dy = vec![0.0f32; cols * rows];
    let inv = 1.0 / (8.0 * cell_m);
    dz_dx
        .par_chunks_mut(cols)
        .zip(dz_dy.par_chunks_mut(cols))
        .enumerate()
        .for_each(|(r, (gx_row, gy_row))| {
            let rn = r.saturating_sub(1);
            let rs = (r + 1).min(rows - 1);
            let edge_row = r == 0 || r + 1 == rows;
            for c in 0..cols {
                let centre = z[r * cols + c];
                if is_nd(centre) {
                    gx_row[c] = f32::NAN;
                    gy_row[c] = f32::NAN;
                    continue;
                }
                if edge_row || c == 0 || c + 1 == cols {
                    let get = |cc: usize, rr: usize| {
                        let v = z[rr * cols + cc];
                        (!is_nd(v)).then_some(v as f64)
                    };
                    let (gx, gy) =
                        horn_at(get, (c, r), (cols, rows), cell_m).unwrap_or((f64::NAN, f64::NAN));
                    gx_row[c] = gx as f32;
                    gy_row[c] = gy as f32;
                    continue;
                }
                let cw = c.saturating_sub(1);
                let ce = (c + 1).min(cols - 1);
                let at = |rr: usize, cc: usize| {
                    let v = z[rr * cols + cc];
                    if is_nd(v) { centre as f64 } else { v as f64 }
                };
                let (a, b, cc_, d, f, g, h, i) = (
                    at(rn, cw),
                    at(rn, c),
                    at(rn, ce),
                    at(r, cw),
                    at(r, ce),
                    at(rs, cw),
                    at(rs, c),
                    at(rs, ce),
                );
                gx_row[c] = (((cc_ + 2.0 * f + i) - (a + 2.0 * d + g)) * inv) as f32;
                gy_row[c] = (((a + 2.0 * b + cc_) - (g + 2.0 * h + i)) * inv) as f32;
            }
        });
    Gradient {
        cols,
        rows,
        dz_dx,
        dz_dy,
    }
}

impl Gradient {
    /// Steepest slope of cell `i` in degrees.
    pub fn slope_deg(&self, i: usize) -> f32 {
        (self.dz_dx[i].hypot(self.dz_dy[i])).atan().to_degrees()
    }

    /// Aspect of cell `i`: the compass direction the slope faces (downhill), degrees clockwise from north.
    pub fn aspect_deg(&self, i: usize) -> f32 {
        let (gx, gy) = (self.dz_dx[i], self.dz_dy[i]);
        if gx == 0.0 && gy == 0.0 {
            return f32::NAN;
        }
        // Downhill direction is −∇z.
        let a = (-gx).atan2(-gy).to_degrees();
        if a < 0.0 { a + 360.0 } else { a }
    }

    /// Directional slope of cell `i` for travel towards `heading_deg` (clockwise from north):
    /// positive uphill, negative downhill, in degrees.
    pub fn directional_slope_deg(&self, i: usize, heading_deg: f64) -> f64 {
        directional_slope_deg(self.dz_dx[i] as f64, self.dz_dy[i] as f64, heading_deg)
    }
}

/// `atan(∇z · ĥ)` in degrees for the heading ĥ = (sin h, cos h).
pub fn directional_slope_deg(dz_dx: f64, dz_dy: f64, heading_deg: f64) -> f64 {
    crate::config::SlopeMode::AlongHeading.slope_deg((dz_dx, dz_dy), heading_deg)
}

/// Hillshade in [0, 1] of cell `i` (sun from the north-west, 45° high).
pub fn hillshade(grad: &Gradient, i: usize) -> f64 {
    // Vertical exaggeration 2 so gentle relief still reads.
    let (p, q) = (2.0 * grad.dz_dx[i] as f64, 2.0 * grad.dz_dy[i] as f64);
    if !p.is_finite() || !q.is_finite() {
        return 0.5;
    }
    let (az, alt) = (315f64.to_radians(), 45f64.to_radians());
    let l = (az.sin() * alt.cos(), az.cos() * alt.cos(), alt.sin());
    let norm = (1.0 + p * p + q * q).sqrt();
    ((-p * l.0 - q * l.1 + l.2) / norm).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane(cols: usize, rows: usize, cell: f64, ax: f64, ay: f64) -> Vec<f32> {
        // z = ax·x + ay·y with y growing northwards (row 0 is north).
        (0..rows)
            .flat_map(|r| {
                (0..cols)
                    .map(move |c| (ax * c as f64 * cell + ay * (rows - 1 - r) as f64 * cell) as f32)
            })
            .collect()
    }

    #[test]
    fn plane_gradient_is_exact_inside() {
        let z = plane(7, 6, 2.0, 0.3, -0.2);
        let g = horn_gradient(&z, 7, 6, 2.0, None);
        let i = 3 * 7 + 3;
        assert!((g.dz_dx[i] - 0.3).abs() < 1e-5);
        assert!((g.dz_dy[i] + 0.2).abs() < 1e-5);
        let expected = (0.3f64.hypot(0.2)).atan().to_degrees() as f32;
        assert!((g.slope_deg(i) - expected).abs() < 1e-3);
    }

    #[test]
    fn paraboloid_matches_hand_computation() {
        // z = x², cell 1: Horn at x = 3 gives ((4²+2·4²+4²) − (2²+2·2²+2²)) / 8 = (64 − 16)/8 = 6 = 2x.
        let z: Vec<f32> = (0..5)
            .flat_map(|_| (0..7).map(|c| (c * c) as f32))
            .collect();
        let g = horn_gradient(&z, 7, 5, 1.0, None);
        assert!((g.dz_dx[2 * 7 + 3] - 6.0).abs() < 1e-6);
        assert_eq!(g.dz_dy[2 * 7 + 3], 0.0);
    }

    #[test]
    fn directional_slope_sign() {
        // Terrain rising to the east: driving east is uphill, west downhill, north flat.
        assert!(directional_slope_deg(0.2, 0.0, 90.0) > 11.0);
        assert!(directional_slope_deg(0.2, 0.0, 270.0) < -11.0);
        assert!(directional_slope_deg(0.2, 0.0, 0.0).abs() < 1e-9);
    }

    #[test]
    fn aspect_faces_downhill() {
        let z = plane(5, 5, 1.0, 0.5, 0.0); // rising east, so it faces west
        let g = horn_gradient(&z, 5, 5, 1.0, None);
        assert!((g.aspect_deg(12) - 270.0).abs() < 1e-3);
    }

    #[test]
    fn nodata_centre_gives_nan() {
        let mut z = plane(5, 5, 1.0, 0.5, 0.0);
        z[12] = -9999.0;
        let g = horn_gradient(&z, 5, 5, 1.0, Some(-9999.0));
        assert!(g.dz_dx[12].is_nan());
        assert!(g.dz_dx[13].is_finite());
    }

    /// The fast interior path of `horn_gradient` and the kernel `horn_at` (which samples and
    /// edges use) agree on every cell of a rough DEM with nodata, so there is one policy.
    #[test]
    fn raster_and_kernel_agree_everywhere() {
        let (cols, rows) = (23usize, 17usize);
        let mut z: Vec<f32> = (0..cols * rows)
            .map(|i| (((i as f64 * 12.9898).sin() * 43_758.545_3).fract() * 4.0) as f32)
            .collect();
        for i in [0, 5, 40, 41, 100, cols * rows - 1] {
            z[i] = -9999.0;
        }
        let g = horn_gradient(&z, cols, rows, 2.0, Some(-9999.0));
        let get = |c: usize, r: usize| {
            let v = z[r * cols + c];
            (v != -9999.0).then_some(v as f64)
        };
        for r in 0..rows {
            for c in 0..cols {
                let i = r * cols + c;
                match horn_at(get, (c, r), (cols, rows), 2.0) {
                    None => assert!(g.dz_dx[i].is_nan()),
                    Some((gx, gy)) => {
                        assert!((g.dz_dx[i] as f64 - gx).abs() < 1e-6, "({c}, {r})");
                        assert!((g.dz_dy[i] as f64 - gy).abs() < 1e-6, "({c}, {r})");
                    }
                }
            }
        }
    }
}
