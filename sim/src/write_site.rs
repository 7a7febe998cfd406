//! The simulated site on disk: `rasters/<site>/` with the DEM, the land cover and its colour
//! table, `site.toml`, and the previews.

use super::site::Site;
use locomap::config::LegendEntry;
use locomap::error::Result;
use locomap::io::geotiff::{Band, WriteOptions, write_bands};
use locomap::io::write_atomic;
use std::fmt::Write as _;
use std::path::Path;

/// Folder name of the demo site under `rasters/`.
pub const DEMO_SITE: &str = "seetal";

/// `rasters/<site>/`: the DEM, the land cover with its colour table, and `site.toml`.
pub(crate) fn write_site(out: &Path, seed: u64, site: &Site, legend: &[LegendEntry]) -> Result<()> {
    let grid = site.grid;
    let rdir = out.join("rasters").join(DEMO_SITE);
    let made_by = [("LOCOMAP_SOURCE", format!("locomap simulate --seed {seed}"))];
    write_bands(
        &rdir.join("dem.tif"),
        &grid,
        &[Band {
            description: "elevation_m",
            values: &site.dem,
        }],
        &WriteOptions {
            nodata: Some(-9999.0),
            palette: None,
            metadata: &made_by,
            ..Default::default()
        },
    )?;
    let palette: Vec<(u8, u8, u8, u8)> = legend
        .iter()
        .map(|l| {
            let (r, g, b) = l.rgb().unwrap_or((0, 0, 0));
            (l.code, r, g, b)
        })
        .collect();
    write_bands(
        &rdir.join("land_cover.tif"),
        &grid,
        &[Band {
            description: "land_cover_code",
            values: &site.land_cover,
        }],
        &WriteOptions {
            nodata: Some(0.0),
            palette: Some(&palette),
            metadata: &made_by,
            ..Default::default()
        },
    )?;
    let mut toml = String::new();
    let _ = writeln!(
        toml,
        "# Simulated alpine site of the locomap demo (written by `locomap simulate --seed {seed}`)."
    );
    let _ = writeln!(
        toml,
        "[site]\nname = \"{DEMO_SITE}\"\ndescription = \"Simulated 2 km x 2 km alpine slope near 47.1 N, 14.6 E (Seetal Alps), 2 m cells\""
    );
    let _ = writeln!(
        toml,
        "dem = \"dem.tif\"\nland_cover = \"land_cover.tif\"\ncrs = \"EPSG:{}\"\n",
        grid.epsg
    );
    for l in legend {
        let _ = writeln!(
            toml,
            "[[legend]]\ncode = {}\nabbr = \"{}\"\nname = \"{}\"\nblocked = {}\ncolor = \"{}\"\n",
            l.code, l.abbr, l.name, l.blocked, l.color
        );
    }
    write_atomic(&rdir.join("site.toml"), toml.as_bytes())?;
    Ok(())
}
