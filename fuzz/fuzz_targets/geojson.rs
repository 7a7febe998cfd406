//! The GeoJSON path reader on arbitrary bytes, onto a map grid like the demo's: errors, never
//! panics, and what it accepts lies at least partly on the map.
#![no_main]
use libfuzzer_sys::fuzz_target;
use locomap::io::geotiff::GridSpec;
mod common;

fuzz_target!(|data: &[u8]| {
    let grid = GridSpec {
        min_x: 468000.0,
        max_y: 5218000.0,
        cell_m: 2.0,
        cols: 1000,
        rows: 1000,
        epsg: 32633,
    };
    let path = common::input_file("path.geojson", data);
    if let Ok(line) = locomap::io::vector::read_line_on(&path, &grid) {
        assert!(line.points.len() >= 2);
        assert!(line.points.iter().any(|&(x, y)| grid.cell_of(x, y).is_some()));
    }
});
