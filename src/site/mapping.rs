//! The editable tables of `site init`: the land-cover mapping (`code,name,abbr`) and the way
//! mapping (`value,abbr,width_m`) as written and read back, and the legend a raster's own
//! category names and colours give.

use super::presets::{MappingRow, WayRow};
use crate::config::LegendEntry;
use crate::error::{Error, Result};
use std::path::Path;

/// A legend from the raster's own category names (GDAL's, e.g. from a `.aux.xml` or the
/// product's format) and colour table, for the codes it holds: abbreviations from the names'
/// initials (made unique with the code), nothing blocked (edit `blocked` in site.toml).
pub(super) fn raster_legend(path: &Path, present: &[u16]) -> Result<Vec<LegendEntry>> {
    let o = std::process::Command::new("gdalinfo")
        .arg("-json")
        .arg(path)
        .output()
        .map_err(|e| Error::io(Path::new("gdalinfo"), e))?;
    let info: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap_or_default();
    let band = &info["bands"][0];
    let names: Vec<String> = band["categories"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|v| v.as_str().unwrap_or("").to_string())
                .collect()
        })
        .unwrap_or_default();
    let colours = band["colorTable"]["entries"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    if names.iter().all(|n| n.trim().is_empty()) {
        return Err(Error::Option {
            field: "preset",
            message: format!(
                "{} has no category names to build a legend from; give --preset \
                 worldcover|corine, or --mapping FILE.csv (columns code,name,abbr) onto the \
                 paper's classes",
                path.display()
            ),
        });
    }
    let mut legend: Vec<LegendEntry> = Vec::new();
    for &code in present {
        let name = names.get(code as usize).map(|n| n.trim()).unwrap_or("");
        if name.is_empty() {
            continue; // left out: the check after this names it as a code without a class
        }
        let code8 = match u8::try_from(code) {
            Ok(c) if (1..=254).contains(&c) => c,
            _ => {
                return Err(Error::input(
                    path,
                    format!("code {code} ({name})"),
                    "a legend code is 1–254; recode the raster through a --mapping instead",
                ));
            }
        };
        let mut abbr: String = name
            .split(|c: char| !c.is_alphanumeric())
            .filter_map(|w| w.chars().next())
            .flat_map(char::to_uppercase)
            .take(3)
            .collect();
        if abbr.is_empty() || legend.iter().any(|e| e.abbr == abbr) {
            abbr = format!("{abbr}{code}");
        }
        let rgb = colours
            .get(code as usize)
            .and_then(|e| e.as_array())
            .map(|e| {
                let c = |i: usize| e.get(i).and_then(|v| v.as_u64()).unwrap_or(128) as u8;
                format!("#{:02x}{:02x}{:02x}", c(0), c(1), c(2))
            });
        legend.push(LegendEntry {
            code: code8,
            abbr,
            name: name.to_string(),
            blocked: false,
            color: rgb.unwrap_or_else(|| "#808080".into()),
        });
    }
    Ok(legend)
}

pub(super) fn mapping_text(rows: &[MappingRow]) -> String {
    let mut s = String::from("code,name,abbr\n");
    for r in rows {
        s.push_str(&format!(
            "{},{},{}\n",
            r.code,
            r.name.replace(',', " "),
            r.abbr
        ));
    }
    s
}

pub(super) fn ways_mapping_text(rows: &[WayRow]) -> String {
    let mut s = String::from("value,abbr,width_m\n");
    for r in rows {
        s.push_str(&format!("{},{},{}\n", r.value, r.abbr, r.width_m));
    }
    s
}

/// CSV rows of `path` (header first), each split on commas, with their line numbers.
fn csv_rows(path: &Path, header: &str) -> Result<Vec<(usize, Vec<String>)>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim() == header => {}
        other => {
            return Err(Error::input(
                path,
                "line 1",
                format!(
                    "the header must be `{header}`, found `{}`",
                    other.map_or("", |(_, h)| h)
                ),
            ));
        }
    }
    let width = header.split(',').count();
    let mut out = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<String> = line.split(',').map(|c| c.trim().to_string()).collect();
        if cells.len() != width {
            return Err(Error::input(
                path,
                format!("line {}", i + 1),
                format!("{} fields, expected {width} ({header})", cells.len()),
            ));
        }
        out.push((i + 1, cells));
    }
    Ok(out)
}

/// An edited land-cover mapping (`code,name,abbr`).
pub(crate) fn read_mapping(path: &Path) -> Result<Vec<MappingRow>> {
    let mut rows = Vec::new();
    for (line, c) in csv_rows(path, "code,name,abbr")? {
        let code = c[0].parse::<u16>().map_err(|_| {
            Error::input(
                path,
                format!("line {line}, field `code`"),
                format!("{:?} is not a code 0–65534", c[0]),
            )
        })?;
        if rows.iter().any(|r: &MappingRow| r.code == code) {
            return Err(Error::input(
                path,
                format!("line {line}, field `code`"),
                format!("code {code} is listed twice"),
            ));
        }
        rows.push(MappingRow {
            code,
            name: c[1].clone(),
            abbr: c[2].clone(),
        });
    }
    Ok(rows)
}

/// An edited way mapping (`value,abbr,width_m`).
pub(crate) fn read_ways_mapping(path: &Path) -> Result<Vec<WayRow>> {
    let mut rows = Vec::new();
    for (line, c) in csv_rows(path, "value,abbr,width_m")? {
        let width_m = c[2]
            .parse::<f64>()
            .ok()
            .filter(|w| w.is_finite() && *w > 0.0)
            .ok_or_else(|| {
                Error::input(
                    path,
                    format!("line {line}, field `width_m`"),
                    format!("{:?} is not a width > 0 in metres", c[2]),
                )
            })?;
        rows.push(WayRow {
            value: c[0].clone(),
            abbr: c[1].clone(),
            width_m,
        });
    }
    Ok(rows)
}
