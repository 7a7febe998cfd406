//! The "no route" of `locomap plan`, explained: which classes close off the enclosed side and
//! where (the blocking front of [`crate::plan::blocking`]), by class with names, provenance and
//! share from the map's own metadata, and a figure of the blocking cells beside the route file.

use crate::costmap::MapHeader;
use crate::costmap::Reserved;
use crate::costmap::header::Layout;
use crate::error::Result;
use crate::io::geotiff::{band_descriptions, nodata_of, open_raster, read_window};
use crate::plan::blocking::{Enclosure, Side, enclosure};
use crate::plan::{LayeredMap, PlanOptions};
use crate::report::blocking_png::{BlockKind, BlockingFigure, write_blocking_png};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One class of the blocking front.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FrontClass {
    /// What blocks: "lake (code 2), class +1 [3°, 10°), impassable: blocked land cover".
    pub label: String,
    /// Its colour in the figure.
    pub kind: BlockKind,
    /// Front cell-headings of the class.
    pub count: usize,
}

/// Why no route joins `start` and `goal`: the sentence for the error and the figure written
/// (`<out stem>_blocked.png`), or `None` when the map cannot say (a route exists after all).
///
/// Long: cost surfaces from both ends, the blocking front, the classes on it and the sentence and figure made of them: one explanation read top to bottom.
pub fn explain(
    path: &Path,
    map: &LayeredMap,
    (start, goal): (usize, usize),
    opts: &PlanOptions,
    out: &Path,
) -> Result<Option<(String, PathBuf)>> {
    let Some(e) = enclosure(map, start, goal, opts) else {
        return Ok(None);
    };
    let (raw, nodata) = raw_values(path, &e, map.headings)?;
    let kinds: Vec<BlockKind> = e
        .front
        .iter()
        .zip(&raw)
        .map(|(&(cell, k), &v)| kind_of(map.cost(k, cell), v, nodata[k]))
        .collect();
    let classes = front_classes(path, &e, &raw, &kinds, opts)?;
    let total: usize = classes.iter().map(|c| c.1.count).sum::<usize>().max(1);
    let mut sorted: Vec<FrontClass> = classes.into_values().collect();
    sorted.sort_by(|a, b| b.count.cmp(&a.count).then(a.label.cmp(&b.label)));
    let side = match e.side {
        Side::Start => "the start reaches",
        Side::Goal => "the goal is reached from",
    };
    let shares: Vec<String> = sorted
        .iter()
        .take(5)
        .map(|c| format!("{:.0} % {}", 100.0 * c.count as f64 / total as f64, c.label))
        .collect();
    let more = if sorted.len() > 5 {
        format!("; and {} more classes", sorted.len() - 5)
    } else {
        String::new()
    };
    let png = out.with_file_name(format!(
        "{}_blocked.png",
        out.file_stem().unwrap_or_default().to_string_lossy()
    ));
    let front_cells: Vec<(usize, BlockKind)> = e
        .front
        .iter()
        .zip(&kinds)
        .map(|(&(cell, _), &kind)| (cell, kind))
        .collect();
    let base: Vec<u8> = (0..e.inside.len())
        .map(|i| {
            if e.inside[i] {
                2
            } else {
                crate::plan::passable(map, i, opts.impassable) as u8
            }
        })
        .collect();
    let title = format!(
        "{side} {} cells;\nthe front that closes it off: {} cell-headings, by class:",
        e.cells,
        e.front.len()
    );
    let legend: Vec<(String, BlockKind, f64)> = sorted
        .iter()
        .map(|c| {
            (
                c.label.clone(),
                c.kind,
                100.0 * c.count as f64 / total as f64,
            )
        })
        .collect();
    write_blocking_png(
        &png,
        &BlockingFigure {
            size: (map.grid.cols, map.grid.rows, map.grid.cell_m),
            base: &base,
            front: &front_cells,
            ends: (start, goal),
            title: &title,
            legend: &legend,
        },
    )?;
    Ok(Some((
        format!(
            "{side} only {} cells ({:.2} km²), closed off by {} cell-headings: {}{more}",
            e.cells,
            e.cells as f64 * map.grid.cell_m * map.grid.cell_m / 1e6,
            e.front.len(),
            shares.join("; ")
        ),
        png,
    )))
}

/// The raw value of every front cell-heading, read again from the file (the loaded map holds
/// only +∞ for a reserved value), band by band in strips.
fn raw_values(path: &Path, e: &Enclosure, headings: usize) -> Result<(Vec<f32>, Vec<Option<f32>>)> {
    let names = band_descriptions(path)?;
    let bands = crate::plan::heading_bands(path, &names)?;
    let ds = open_raster(path)?;
    let (cols, rows) = ds.raster_size();
    let mut values = vec![f32::NAN; e.front.len()];
    let mut nodata = Vec::new();
    for (k, &(index, _)) in bands.iter().enumerate().take(headings) {
        nodata.push(nodata_of(&ds, path, index + 1)?.map(|v| v as f32));
        let wanted: Vec<usize> = (0..e.front.len()).filter(|&j| e.front[j].1 == k).collect();
        if wanted.is_empty() {
            continue;
        }
        let strip = 256usize;
        let mut next = 0;
        for row0 in (0..rows).step_by(strip) {
            let h = strip.min(rows - row0);
            let end = (row0 + h) * cols;
            if next >= wanted.len() || e.front[wanted[next]].0 >= end {
                continue;
            }
            let v = read_window::<f32>(&ds, path, index + 1, 0, row0, cols, h)?;
            while next < wanted.len() && e.front[wanted[next]].0 < end {
                let j = wanted[next];
                values[j] = v[e.front[j].0 - row0 * cols];
                next += 1;
            }
        }
    }
    Ok((values, nodata))
}

/// What blocks a front cell-heading: its value as loaded (NaN nodata, +∞ impassable or never
/// driven, else a cost over the threshold) and as stored in the file.
fn kind_of(loaded: f32, raw: f32, nodata: Option<f32>) -> BlockKind {
    if loaded.is_nan() || nodata == Some(raw) || raw.is_nan() {
        BlockKind::Nodata
    } else if let Some((Reserved::Unknown, _)) = crate::costmap::reserved(raw)
        && loaded.is_infinite()
    {
        BlockKind::Unknown
    } else if loaded.is_infinite() {
        BlockKind::Impassable
    } else {
        BlockKind::Threshold
    }
}

/// The front grouped by class, labelled from the map's metadata.
fn front_classes(
    path: &Path,
    e: &Enclosure,
    raw: &[f32],
    kinds: &[BlockKind],
    opts: &PlanOptions,
) -> Result<BTreeMap<String, FrontClass>> {
    let header = MapHeader::read(path)?.filter(|h| h.layout == Layout::Float32);
    let mut out: BTreeMap<String, FrontClass> = BTreeMap::new();
    for ((_, &v), &kind) in e.front.iter().zip(raw).zip(kinds) {
        let label = match kind {
            BlockKind::Nodata => "nodata".to_string(),
            BlockKind::Threshold => format!("cost ≥ --impassable {}", opts.impassable),
            BlockKind::Impassable | BlockKind::Unknown => match crate::costmap::reserved(v) {
                Some((r, (code, index))) if header.is_some() => {
                    label(header.as_ref().unwrap(), r, code, index)
                }
                _ => "impassable (no class: not a layout-3 locomap map)".to_string(),
            },
        };
        out.entry(label.clone())
            .or_insert(FrontClass {
                label,
                kind,
                count: 0,
            })
            .count += 1;
    }
    Ok(out)
}

/// "forest (code 1), class +2 [10°, 25°), impassable: over_limit", from the map's header.
fn label(header: &MapHeader, kind: Reserved, code: u8, index: usize) -> String {
    let name = header.land_cover_name(code).map_or_else(
        || format!("land cover {code} (not in the cost table)"),
        |n| format!("{n} (code {code})"),
    );
    let label = header.slope_classes.get(index).copied();
    let class = label.map_or_else(|| index.to_string(), |c| c.to_string());
    let class_shown = match class.parse::<i32>() {
        Ok(c) if c > 0 => format!("+{c}"),
        _ => class.clone(),
    };
    let edges = &header.slope_edges_deg;
    let range = match (edges.get(index), edges.get(index + 1)) {
        (Some(a), Some(b)) => format!(" [{a}°, {b}°)"),
        _ => String::new(),
    };
    let why = match kind {
        Reserved::Unknown => "never driven".to_string(),
        Reserved::Impassable => match header
            .not_priced
            .iter()
            .find(|c| c.land_cover == code && Some(c.slope_class) == label)
        {
            Some(c) => format!("impassable: {}", c.provenance.as_str()),
            None => "impassable".to_string(),
        },
    };
    format!("{name}, class {class_shown}{range}, {why}")
}
