//! The site's roads, tracks and paths: planned by A* on the relief, smoothed, graded into the
//! DEM and burnt into the land cover; and the polyline helpers the drives use too.

use super::grid_search::astar;
use super::layout::{CELL_M, Layout, Places, Way, code, smoothstep};

/// The roads, tracks and paths: each planned by A* on the relief, graded and burnt in.
///
/// Long: the list of the site's ways, one call each, reads as the map legend of the roads.
pub(crate) fn lay_ways(
    l: &Layout,
    places: &Places,
    z: &mut Vec<f64>,
    land_cover: &mut Vec<u8>,
) -> Vec<Way> {
    let (cols, rows, valley) = (l.cols, l.rows, &l.valley);
    let uv = |i: usize| l.uv(i);
    let cell_of = |p: (f64, f64)| l.cell_of(p);
    let Places {
        village,
        hut,
        alpine_pasture,
        summit,
        ..
    } = *places;
    let mut ways = Vec::new();
    let mut route = |z: &mut Vec<f64>,
                     lc: &mut Vec<u8>,
                     code: u8,
                     name: &'static str,
                     pts: &[(f64, f64)],
                     max_grade: f64,
                     half_w: f64| {
        let mut line: Vec<(f64, f64)> = Vec::new();
        for w in pts.windows(2) {
            let (a, b) = (cell_of(w[0]), cell_of(w[1]));
            let zz = &*z;
            let lcc = &*lc;
            let path = astar(cols, rows, CELL_M, a, b, true, 1.0, |p, q, dist| {
                if lcc[q] == code::L || lcc[q] == code::B {
                    return None;
                }
                let grade = (zz[q] - zz[p]).abs() / dist;
                let over = ((grade - max_grade * 0.85) / 0.02).max(0.0);
                let water = if lcc[q] == code::RI { 40.0 } else { 0.0 };
                Some(dist * (1.0 + 3.0 * over * over) + water)
            });
            if let Some(path) = path {
                let start = if line.is_empty() { 0 } else { 1 };
                line.extend(path[start..].iter().map(|&i| uv(i)));
            }
        }
        let line = smooth_line(&line, 4);
        grade_way(z, cols, rows, &line, half_w);
        burn_way(lc, cols, rows, &line, half_w, code);
        ways.push(Way { code, name, line });
    };

    let south = (valley.axis(4.0) + 55.0, 4.0);
    let north = (valley.axis(1996.0) + 55.0, 1996.0);
    route(
        z,
        land_cover,
        code::RO,
        "valley road",
        &[south, village, north],
        0.08,
        2.6,
    );
    route(
        z,
        land_cover,
        code::RO,
        "hut road",
        &[village, hut],
        0.12,
        2.4,
    );
    route(
        z,
        land_cover,
        code::DR,
        "alpine track",
        &[hut, alpine_pasture],
        0.12,
        1.8,
    );
    route(
        z,
        land_cover,
        code::P,
        "summit path",
        &[alpine_pasture, summit],
        0.25,
        1.0,
    );
    let south_spur = (valley.axis(250.0) + 110.0 + 420.0, 250.0);
    route(
        z,
        land_cover,
        code::P,
        "traverse path",
        &[hut, south_spur, (valley.axis(120.0) + 60.0, 120.0)],
        0.2,
        1.0,
    );
    let west_top = (60.0, 1900.0);
    route(
        z,
        land_cover,
        code::P,
        "west path",
        &[(valley.axis(1800.0) + 55.0, 1800.0), west_top],
        0.2,
        1.0,
    );
    route(
        z,
        land_cover,
        code::DR,
        "farm track",
        &[
            (valley.axis(300.0) + 55.0, 300.0),
            (valley.axis(420.0) + 300.0, 420.0),
        ],
        0.12,
        1.8,
    );

    ways
}

/// Moving-average smoothing of a polyline (keeps the end points).
pub fn smooth_line(line: &[(f64, f64)], half: usize) -> Vec<(f64, f64)> {
    if line.len() < 3 {
        return line.to_vec();
    }
    (0..line.len())
        .map(|i| {
            if i == 0 || i == line.len() - 1 {
                return line[i];
            }
            let h = half.min(i).min(line.len() - 1 - i);
            let s = &line[i - h..=i + h];
            let k = s.len() as f64;
            (
                s.iter().map(|p| p.0).sum::<f64>() / k,
                s.iter().map(|p| p.1).sum::<f64>() / k,
            )
        })
        .collect()
}

/// Resamples a polyline at `step` metres.
pub fn densify(line: &[(f64, f64)], step: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    if line.is_empty() {
        return out;
    }
    out.push(line[0]);
    let mut carry = 0.0;
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let mut s = step - carry;
        while s <= len {
            let t = s / len;
            out.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
            s += step;
        }
        carry = len - (s - step);
    }
    if let (Some(&last), Some(&end)) = (out.last(), line.last())
        && (last.0 - end.0).hypot(last.1 - end.1) > 1e-6
    {
        out.push(end);
    }
    out
}

fn local_cell(u: f64, v: f64, cols: usize, rows: usize) -> Option<(usize, usize)> {
    let c = (u / CELL_M).floor();
    let r = rows as f64 - 1.0 - (v / CELL_M).floor();
    if c < 0.0 || r < 0.0 || c >= cols as f64 || r >= rows as f64 {
        None
    } else {
        Some((c as usize, r as usize))
    }
}

/// Cuts and fills the DEM along a way so its grade stays within `max_grade` where the terrain
/// allows: the elevation profile is smoothed, grade-limited, and blended in over a shoulder.
/// Widest embankment [m] a graded way gets on either side.
const MAX_SHOULDER_M: f64 = 24.0;

fn grade_way(z: &mut [f64], cols: usize, rows: usize, line: &[(f64, f64)], half_w: f64) {
    let outer = half_w + MAX_SHOULDER_M;
    let pts = densify(line, 1.0);
    if pts.len() < 2 {
        return;
    }
    let sample = |u: f64, v: f64| {
        local_cell(u, v, cols, rows)
            .map(|(c, r)| z[r * cols + c])
            .unwrap_or(0.0)
    };
    let raw: Vec<f64> = pts.iter().map(|&(u, v)| sample(u, v)).collect();
    let k = 15usize;
    let prof: Vec<f64> = (0..raw.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(k), (i + k).min(raw.len() - 1));
            raw[a..=b].iter().sum::<f64>() / (b - a + 1) as f64
        })
        .collect();
    let mut nearest: std::collections::HashMap<usize, (f64, f64)> =
        std::collections::HashMap::new();
    let reach = (outer / CELL_M).ceil() as i64 + 1;
    for (p, &(u, v)) in pts.iter().enumerate() {
        let Some((c0, r0)) = local_cell(u, v, cols, rows) else {
            continue;
        };
        for dr in -reach..=reach {
            for dc in -reach..=reach {
                let (c, r) = (c0 as i64 + dc, r0 as i64 + dr);
                if c < 0 || r < 0 || c >= cols as i64 || r >= rows as i64 {
                    continue;
                }
                let i = r as usize * cols + c as usize;
                let (cu, cv) = (
                    (c as f64 + 0.5) * CELL_M,
                    ((rows as i64 - 1 - r) as f64 + 0.5) * CELL_M,
                );
                let d = (cu - u).hypot(cv - v);
                let e = nearest.entry(i).or_insert((f64::INFINITY, 0.0));
                if d < e.0 {
                    *e = (d, prof[p]);
                }
            }
        }
    }
    let mut cells: Vec<_> = nearest.into_iter().collect();
    cells.sort_unstable_by_key(|e| e.0);
    for (i, (d, target)) in cells {
        // Embankments widen with the cut or fill height so they stay near 30° (smoothstep's
        // steepest grade is 1.5 × height / width); what stays too steep is relaxed afterwards.
        let shoulder = (2.6 * (target - z[i]).abs()).clamp(4.0, MAX_SHOULDER_M);
        let w = 1.0 - smoothstep(half_w, half_w + shoulder, d);
        z[i] = w * target + (1.0 - w) * z[i];
    }
}

/// Marks the cells within `half_w` of the way's centre line (at least the cells it crosses).
fn burn_way(lc: &mut [u8], cols: usize, rows: usize, line: &[(f64, f64)], half_w: f64, code: u8) {
    let reach = (half_w / CELL_M).ceil() as i64;
    for &(u, v) in &densify(line, 0.5) {
        let Some((c0, r0)) = local_cell(u, v, cols, rows) else {
            continue;
        };
        for dr in -reach..=reach {
            for dc in -reach..=reach {
                let (c, r) = (c0 as i64 + dc, r0 as i64 + dr);
                if c < 0 || r < 0 || c >= cols as i64 || r >= rows as i64 {
                    continue;
                }
                let (cu, cv) = (
                    (c as f64 + 0.5) * CELL_M,
                    ((rows as i64 - 1 - r) as f64 + 0.5) * CELL_M,
                );
                if (dc == 0 && dr == 0) || (cu - u).hypot(cv - v) <= half_w {
                    let i = r as usize * cols + c as usize;
                    // Roads win over paths, paths over tracks; nothing overwrites the lake.
                    let rank = |k: u8| match k {
                        code::RO => 3,
                        code::DR => 2,
                        code::P => 1,
                        _ => 0,
                    };
                    if lc[i] != code::L && rank(code) >= rank(lc[i]) {
                        lc[i] = code;
                    }
                }
            }
        }
    }
}
