//! `locomap compare`: a planned route against expert paths on a map (the paper's Tables 8–9).

use crate::error::{Error, Result};
use crate::plan::{LayeredMap, compare};
use std::path::{Path, PathBuf};

/// What [`compare`] found.
pub struct CompareReport {
    /// The planned route's row, then one per expert (the paper's Tables 8–9).
    pub rows: Vec<compare::PathRow>,
    /// Paths that came in another CRS and were reprojected: (file, its EPSG).
    pub reprojected: Vec<(PathBuf, u32)>,
    /// How files were read: "holds 3 paths", "2 parts joined end to end" (file, what).
    pub notes: Vec<(PathBuf, String)>,
    /// The map's EPSG (what they were reprojected to).
    pub map_epsg: u32,
}

/// Compares a planned route with expert paths on a map, writes the CSV and, if asked, the
/// figure of the routes on the map.
pub fn compare(
    map_path: &Path,
    planned: &Path,
    experts: &[PathBuf],
    spacing: f64,
    png: Option<&Path>,
    out: &Path,
) -> Result<CompareReport> {
    use crate::config::UnknownCost;
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(Error::option(
            "spacing",
            format!("{spacing}: must be a finite length > 0 [m]"),
        ));
    }
    // Never-driven cells count like impassable ones (cost 1, and counted) on the paths.
    let map = LayeredMap::read(map_path, UnknownCost::Impassable)?;
    let (mut reprojected, mut notes) = (Vec::new(), Vec::new());
    let mut read = |path: &Path| -> Result<Vec<crate::io::vector::MapPath>> {
        let paths = crate::io::vector::read_paths_on(path, &map.grid)?;
        if let Some(from) = paths[0].reprojected_from {
            reprojected.push((path.to_path_buf(), from));
        }
        if paths.len() > 1 {
            notes.push((path.to_path_buf(), format!("holds {} paths", paths.len())));
        } else if let Some(n) = &paths[0].note {
            notes.push((path.to_path_buf(), n.clone()));
        }
        Ok(paths)
    };
    let p = read(planned)?.swap_remove(0).points;
    let mut lines = Vec::new();
    for e in experts {
        lines.extend(read(e)?.into_iter().map(|m| (m.name, m.points)));
    }
    let rows = compare::compare_paths(&map, &p, &lines, spacing);
    compare::write_rows(out, &rows)?;
    if let Some(png) = png {
        let title = map_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut drawn = vec![("planned".to_string(), p)];
        drawn.extend(lines);
        crate::report::routes_png::write_routes_png(png, &map, &title, &drawn)?;
    }
    Ok(CompareReport {
        rows,
        reprojected,
        notes,
        map_epsg: map.grid.epsg,
    })
}
