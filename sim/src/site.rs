//! The simulated alpine site: a 2 km × 2 km DEM at 2 m with a valley floor, a river and a lake,
//! a long east slope with spurs, gullies and a cliff band, graded roads and paths, a village,
//! a hut, a fenced pasture, and a land-cover map with the paper's 17 classes.

pub use super::layout::{CELL_M, Places, SIZE, Way, code};
use super::layout::{Layout, smoothstep};
use super::noise::{fbm, value};
use locomap::config::LegendEntry;
use locomap::io::geotiff::GridSpec;
use locomap::terrain::horn_gradient;

/// The legend of the simulated site: ten traversable classes and seven blocked ones.
pub fn legend() -> Vec<LegendEntry> {
    let e = |code: u8, abbr: &str, name: &str, blocked: bool, color: &str| LegendEntry {
        code,
        abbr: abbr.into(),
        name: name.into(),
        blocked,
        color: color.into(),
    };
    vec![
        e(code::NF, "NF", "Natural forest", false, "#1f5f2a"),
        e(code::SL, "SL", "Shrubland", false, "#7a9a3a"),
        e(code::DR, "DR", "Dirt road", false, "#b08850"),
        e(code::P, "P", "Path", false, "#d9b98c"),
        e(code::RO, "RO", "Road (paved)", false, "#5a5a5a"),
        e(code::AM, "AM", "Alpine meadow", false, "#b5d96a"),
        e(code::DV, "DV", "Dry vegetation", false, "#d8cf7a"),
        e(code::LV, "LV", "Low vegetation (pasture)", false, "#9fe08a"),
        e(code::MV, "MV", "Medium vegetation", false, "#5fae57"),
        e(
            code::HV,
            "HV",
            "High vegetation (dwarf pine)",
            false,
            "#2f8a4a",
        ),
        e(code::RI, "RI", "River", true, "#2a6fdb"),
        e(code::L, "L", "Lake", true, "#1c4fa8"),
        e(code::B, "B", "Building", true, "#c0392b"),
        e(code::WR, "WR", "Wetland and reed", true, "#5fb8b0"),
        e(code::S, "S", "Scree and boulder field", true, "#a7a29a"),
        e(code::C, "C", "Cliff and rock face", true, "#4a3f3a"),
        e(code::F, "F", "Fence", true, "#ff7f00"),
    ]
}

/// The generated site.
pub struct Site {
    pub grid: GridSpec,
    pub dem: Vec<f32>,
    pub land_cover: Vec<u8>,
    pub ways: Vec<Way>,
    /// Named places (local metres) the recording routes and expert tasks are built around.
    pub places: Places,
}

/// Cumulative rise of a slope profile: θ(d) ramps up from the floor edge, eases off near the top.
fn rise_table(
    len: usize,
    max_deg: f64,
    ramp_m: f64,
    ease_from: f64,
    ease_to: f64,
    ease: f64,
) -> Vec<f64> {
    let mut t = Vec::with_capacity(len);
    let mut z = 0.0;
    for d in 0..len {
        let d = d as f64;
        let theta =
            max_deg * smoothstep(0.0, ramp_m, d) * (1.0 - ease * smoothstep(ease_from, ease_to, d));
        z += theta.to_radians().tan();
        t.push(z);
    }
    t
}

fn lookup(t: &[f64], d: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let i = d.floor() as usize;
    if i + 1 >= t.len() {
        return t[t.len() - 1];
    }
    let f = d - i as f64;
    t[i] * (1.0 - f) + t[i + 1] * f
}

/// Builds the whole site for `seed` on `grid` (1000 × 1000 cells of 2 m), phase by phase:
/// relief, water, ways, buildings, fence, softened embankments, land cover. Each phase draws
/// from its own noise seeds, so the order below is the only coupling between them.
pub fn build(seed: u64, grid: GridSpec) -> Site {
    let l = Layout::new(seed, grid);
    let mut z = relief(&l);
    let mut land_cover = water(&l, &mut z);
    let places = l.places();
    // Natural slope (before roads are cut in), for cliffs and scree.
    let natural: Vec<f32> = z.iter().map(|&v| v as f32).collect();
    let natural_slope = horn_gradient(&natural, l.cols, l.rows, CELL_M, None);
    drop(natural);
    let ways = super::ways::lay_ways(&l, &places, &mut z, &mut land_cover);
    buildings(&l, &places, &mut z, &mut land_cover);
    let fence = fence(&l, &mut land_cover);
    soften_embankments(&l, &mut z, &land_cover, &natural_slope);
    let dem = assign_land_cover(&l, &z, &mut land_cover, &natural_slope, &fence);
    Site {
        grid,
        dem,
        land_cover,
        ways,
        places,
    }
}

/// The valley floor, its two slopes with spurs and gullies, a cliff band and small relief.
fn relief(l: &Layout) -> Vec<f64> {
    let (seed, valley, n) = (l.seed, &l.valley, l.n);
    let uv = |i: usize| l.uv(i);
    let half_floor = 110.0;
    let east = rise_table(2100, 25.0, 160.0, 900.0, 1500.0, 0.4);
    let west = rise_table(600, 22.0, 90.0, 250.0, 450.0, 0.3);
    (0..n)
        .map(|i| {
            let (u, v) = uv(i);
            let ax = valley.axis(v);
            let d = u - ax;
            let floor = valley.floor(v) + 0.02 * (u - valley.river(v)).abs().min(200.0);
            let (rise, up) = if d > half_floor {
                (lookup(&east, d - half_floor), d - half_floor)
            } else if d < -half_floor {
                (lookup(&west, -d - half_floor), -d - half_floor)
            } else {
                (0.0, 0.0)
            };
            // Spurs and gullies running down the slope, deeper higher up.
            let warp = 140.0 * fbm(seed ^ 31, u, v, 700.0, 2);
            let spur_amp = 15.0 * smoothstep(40.0, 420.0, up);
            let spurs = spur_amp * (std::f64::consts::TAU * (v + warp) / 330.0).cos();
            // A cliff band on part of the upper east slope.
            let cliff_mask = smoothstep(0.05, 0.25, fbm(seed ^ 41, 0.0, v, 500.0, 2));
            let cliff_at = 1230.0 + 40.0 * value(seed ^ 43, 0.0, v, 200.0);
            let cliff = if d > half_floor {
                10.0 * cliff_mask * smoothstep(-7.0, 7.0, up - cliff_at)
            } else {
                0.0
            };
            let relief = 16.0 * fbm(seed ^ 51, u, v, 520.0, 4) * smoothstep(0.0, 150.0, up);
            let micro = 0.35 * fbm(seed ^ 61, u, v, 14.0, 2);
            floor + rise + spurs + cliff + relief + micro
        })
        .collect()
}

/// The lake (flat water) and the river channel; returns the land cover with both burnt in.
fn water(l: &Layout, z: &mut [f64]) -> Vec<u8> {
    let (valley, n) = (&l.valley, l.n);
    let uv = |i: usize| l.uv(i);
    let in_lake = |u: f64, v: f64| l.in_lake(u, v);
    let lake_level = valley.floor(1520.0) - 0.6;
    // Lake: flat water, a shore just above it.
    for (i, zi) in z.iter_mut().enumerate() {
        let (u, v) = uv(i);
        if in_lake(u, v) {
            *zi = lake_level;
        }
    }
    // River: a channel 1.5 m below the floor, 8 m wide.
    let mut land_cover = vec![0u8; n];
    for (i, zi) in z.iter_mut().enumerate() {
        let (u, v) = uv(i);
        if in_lake(u, v) {
            land_cover[i] = code::L;
            continue;
        }
        let dr = (u - valley.river(v)).abs();
        if dr < 4.0 {
            *zi = valley.floor(v) - 1.5;
            land_cover[i] = code::RI;
        } else if dr < 9.0 {
            let t = (dr - 4.0) / 5.0;
            *zi = (valley.floor(v) - 1.5) * (1.0 - t) + *zi * t;
        }
    }

    land_cover
}

/// Building pads around the village, the hut and the alpine pasture (flattened, blocked).
fn buildings(l: &Layout, places: &Places, z: &mut [f64], land_cover: &mut [u8]) {
    let (seed, n) = (l.seed, l.n);
    let uv = |i: usize| l.uv(i);
    let (village, hut, alpine_pasture) = (places.village, places.hut, places.alpine_pasture);
    let mut pads: Vec<(f64, f64, f64, f64)> = Vec::new(); // centre u, v, half sizes
    for k in 0..11 {
        let h = super::noise::mix64(seed ^ (1000 + k));
        let du = 28.0 + (h % 60) as f64;
        let dv = -120.0 + ((h >> 8) % 240) as f64;
        let (hu, hv) = (5.0 + ((h >> 16) % 5) as f64, 4.0 + ((h >> 24) % 5) as f64);
        pads.push((village.0 + du, village.1 + dv, hu, hv));
    }
    pads.push((hut.0 + 14.0, hut.1 + 10.0, 6.0, 4.0));
    pads.push((alpine_pasture.0 - 16.0, alpine_pasture.1 + 12.0, 5.0, 4.0));
    for &(cu, cv, hu, hv) in &pads {
        let cells: Vec<usize> = (0..n)
            .filter(|&i| {
                let (u, v) = uv(i);
                (u - cu).abs() <= hu && (v - cv).abs() <= hv
            })
            .collect();
        if cells.iter().any(|&i| {
            matches!(
                land_cover[i],
                code::RO | code::DR | code::P | code::RI | code::L
            )
        }) {
            continue;
        }
        let mean = cells.iter().map(|&i| z[i]).sum::<f64>() / cells.len().max(1) as f64;
        for &i in &cells {
            z[i] = mean;
            land_cover[i] = code::B;
        }
    }
}

/// The fenced pasture's fence line (blocked where it does not cross a way); returns its polygon.
fn fence(l: &Layout, land_cover: &mut [u8]) -> [(f64, f64); 5] {
    let cols = l.cols;
    let cell_of = |p: (f64, f64)| l.cell_of(p);
    let fu = l.valley.axis(1050.0) + 150.0;
    let fence = [
        (fu, 930.0),
        (fu + 260.0, 915.0),
        (fu + 300.0, 1190.0),
        (fu + 20.0, 1210.0),
        (fu, 930.0),
    ];
    for w in fence.windows(2) {
        let (a, b) = (cell_of(w[0]), cell_of(w[1]));
        for i in line_cells_4(a, b, cols) {
            if !matches!(land_cover[i], code::RO | code::DR | code::P) {
                land_cover[i] = code::F;
            }
        }
    }
    fence
}

/// Where cut and fill made the ground steeper than 38° but nature did not, relax the DEM
/// towards its neighbours (a few diffusion sweeps), as earthworks settle into the slope.
fn soften_embankments(
    l: &Layout,
    z: &mut [f64],
    land_cover: &[u8],
    natural_slope: &locomap::terrain::Gradient,
) {
    let (cols, rows) = (l.cols, l.rows);
    for _ in 0..200 {
        let zf: Vec<f32> = z.iter().map(|&v| v as f32).collect();
        let g = horn_gradient(&zf, cols, rows, CELL_M, None);
        let mut changed = 0;
        for r in 1..rows - 1 {
            for c in 1..cols - 1 {
                let i = r * cols + c;
                if g.slope_deg(i) > 38.0
                    && natural_slope.slope_deg(i) < 40.0
                    && !matches!(land_cover[i], code::B | code::L | code::RI)
                {
                    let m = (z[i - 1] + z[i + 1] + z[i - cols] + z[i + cols]) / 4.0;
                    z[i] = 0.3 * z[i] + 0.7 * m;
                    changed += 1;
                }
            }
        }
        if changed == 0 {
            break;
        }
    }
}

/// Cliffs, wetland and scree by rule, then the vegetation classes by quantile allocation of
/// smooth score fields (so classes form coherent patches), the rest shrubland. Returns the DEM
/// as written (centimetre-rounded Float32).
///
/// Long: the rule-based classes and the quantile allocation share the score fields; the allocation table is data, one entry per class.
fn assign_land_cover(
    l: &Layout,
    z: &[f64],
    land_cover: &mut [u8],
    natural_slope: &locomap::terrain::Gradient,
    fence_poly: &[(f64, f64)],
) -> Vec<f32> {
    let (seed, cols, rows, n, valley, lake_c) = (l.seed, l.cols, l.rows, l.n, &l.valley, l.lake_c);
    let uv = |i: usize| l.uv(i);
    let zf: Vec<f32> = z
        .iter()
        .map(|&v| ((v * 100.0).round() / 100.0) as f32)
        .collect();
    let g = horn_gradient(&zf, cols, rows, CELL_M, None);
    let slope: Vec<f32> = (0..n).map(|i| g.slope_deg(i)).collect();
    let treeline = |u: f64, v: f64| 1560.0 + 70.0 * fbm(seed ^ 71, u, v, 400.0, 3);
    for i in 0..n {
        if land_cover[i] != 0 {
            continue;
        }
        let (u, v) = uv(i);
        let s = natural_slope.slope_deg(i) as f64;
        if s > 40.0 {
            land_cover[i] = code::C;
        } else if (in_lake_shore(u, v, lake_c) && value(seed ^ 81, u, v, 25.0) > -0.2 && s < 6.0)
            || ((u - valley.river(v)).abs() < 16.0
                && value(seed ^ 83, u, v, 40.0) > 0.45
                && s < 8.0)
        {
            // Wetland reed on the lake shore and in patches along the river.
            land_cover[i] = code::WR;
        } else if z[i] > treeline(u, v) + 100.0 && s > 27.0 && value(seed ^ 85, u, v, 60.0) > -0.1 {
            land_cover[i] = code::S;
        }
    }
    let inside_fence = |u: f64, v: f64| point_in_polygon(u, v, fence_poly);
    // Scores for the quantile allocation: smooth fields so classes form coherent patches.
    let free: Vec<usize> = (0..n).filter(|&i| land_cover[i] == 0).collect();
    let zfloor = |v: f64| valley.floor(v);
    type Score<'a> = Box<dyn Fn(usize) -> f64 + 'a>;
    let allocation: Vec<(u8, f64, Score)> = vec![
        (
            code::LV,
            0.13,
            Box::new(|i| {
                let (u, v) = uv(i);
                let fenced = if inside_fence(u, v) { 3.0 } else { 0.0 };
                fenced - (z[i] - zfloor(v)) / 90.0 - slope[i] as f64 / 18.0
                    + 0.8 * fbm(seed ^ 91, u, v, 220.0, 3)
            }),
        ),
        (
            code::NF,
            0.21,
            Box::new(|i| {
                let (u, v) = uv(i);
                -(z[i] - treeline(u, v)) / 70.0 + 1.3 * fbm(seed ^ 93, u, v, 260.0, 3)
                    - if z[i] > treeline(u, v) { 3.0 } else { 0.0 }
            }),
        ),
        (
            code::HV,
            0.18,
            Box::new(|i| {
                let (u, v) = uv(i);
                -(z[i] - treeline(u, v) - 110.0).abs() / 110.0
                    + 0.9 * fbm(seed ^ 95, u, v, 180.0, 3)
            }),
        ),
        (
            code::AM,
            0.13,
            Box::new(|i| {
                let (u, v) = uv(i);
                (z[i] - treeline(u, v)) / 140.0 - (slope[i] as f64 - 18.0).abs() / 25.0
                    + 0.7 * fbm(seed ^ 97, u, v, 200.0, 3)
            }),
        ),
        (
            code::DV,
            0.065,
            Box::new(|i| {
                let (u, v) = uv(i);
                let south = -(g.aspect_deg(i) as f64).to_radians().cos();
                south * slope[i] as f64 / 25.0 + 0.8 * fbm(seed ^ 99, u, v, 150.0, 3)
            }),
        ),
        (
            code::MV,
            0.085,
            Box::new(|i| {
                let (u, v) = uv(i);
                fbm(seed ^ 101, u, v, 160.0, 3)
            }),
        ),
    ];
    let mut remaining = free;
    for (class, share, score) in &allocation {
        let want = ((*share * n as f64) as usize).min(remaining.len());
        let mut scored: Vec<(f64, usize)> = remaining.iter().map(|&i| (score(i), i)).collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        for &(_, i) in &scored[..want] {
            land_cover[i] = *class;
        }
        remaining = scored[want..].iter().map(|&(_, i)| i).collect();
        remaining.sort_unstable();
    }
    for i in remaining {
        land_cover[i] = code::SL;
    }

    zf
}

fn in_lake_shore(u: f64, v: f64, c: (f64, f64)) -> bool {
    let (du, dv) = ((u - c.0) / 115.0, (v - c.1) / 185.0);
    du * du + dv * dv < 1.0
}

/// Even-odd point-in-polygon test.
pub fn point_in_polygon(x: f64, y: f64, poly: &[(f64, f64)]) -> bool {
    let mut inside = false;
    let n = poly.len();
    let mut j = n - 1;
    for i in 0..n {
        let (xi, yi) = poly[i];
        let (xj, yj) = poly[j];
        if (yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// Cells of a 4-connected line from cell a to cell b (no diagonal leaks).
fn line_cells_4(a: usize, b: usize, cols: usize) -> Vec<usize> {
    let (mut c, mut r) = ((a % cols) as i64, (a / cols) as i64);
    let (c1, r1) = ((b % cols) as i64, (b / cols) as i64);
    let (dc, dr) = ((c1 - c).abs(), (r1 - r).abs());
    let (sc, sr) = ((c1 - c).signum(), (r1 - r).signum());
    let mut err = dc - dr;
    let mut out = vec![(r * cols as i64 + c) as usize];
    while c != c1 || r != r1 {
        if 2 * err > -dr && (2 * err >= dc || r == r1) && c != c1 {
            err -= dr;
            c += sc;
        } else {
            err += dc;
            r += sr;
        }
        out.push((r * cols as i64 + c) as usize);
    }
    out
}
