//! `same_map` by hand: a tile on the first tile's grid `row` cells down passes; a tile that
//! differs from it in one thing only (CRS, cell size, columns, west edge, top, one metadata
//! item) is refused, naming what differs. The cell is 2 m, so a top computed with the cell
//! size divided instead of multiplied (or a tolerance of 1e-6 / cell) does not pass.

use super::*;
use crate::config::UnknownCost;
use crate::heading::Headings;

/// The first tile's grid: 10 columns of 2 m from x 600 000, top y 5 100 000.
fn first_grid() -> geotiff::GridSpec {
    geotiff::GridSpec {
        min_x: 600_000.0,
        max_y: 5_100_000.0,
        cell_m: 2.0,
        cols: 10,
        rows: 4,
        epsg: 32632,
    }
}

/// The header of a map of the committed tracked table, as tile `index` of 3 on 12 rows.
fn header(index: usize) -> MapHeader {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cost_tables/tracked/cost_table.json");
    let table = crate::table::io::read_cost_table_json(&path).unwrap();
    let tile = Tile {
        index,
        of: 3,
        rows: (4 * (index - 1), 4 * index),
        full_rows: 12,
    };
    MapHeader::of_table(
        &table,
        UnknownCost::Impassable,
        Headings::new(8),
        Some(tile),
    )
}

/// What `same_map` says of a tile at row 8 with grid `b` and header `mb`.
fn verdict(b: &geotiff::GridSpec, mb: &MapHeader) -> Option<String> {
    let (a, ma) = (first_grid(), header(1));
    same_map((Path::new("t1.tif"), &a, &ma), (b, mb), 8)
}

#[test]
fn a_tile_is_of_the_first_tile_s_map_only_on_its_grid_and_of_its_build() {
    let below = |dy: f64| geotiff::GridSpec {
        max_y: 5_100_000.0 - 8.0 * 2.0 + dy,
        ..first_grid()
    };
    // Row 8 of 2 m cells: 16 m below the first tile's top; within 1e-6 of a cell (2e-6 m).
    assert_eq!(verdict(&below(0.0), &header(3)), None);
    assert_eq!(verdict(&below(1e-6), &header(3)), None);
    assert_eq!(verdict(&below(-1e-6), &header(3)), None);
    let off_grid = [
        ("a top one cell off", below(2.0)),
        ("a top 4e-6 m off", below(4e-6)),
        (
            "another CRS",
            geotiff::GridSpec {
                epsg: 32633,
                ..below(0.0)
            },
        ),
        (
            "another cell size",
            geotiff::GridSpec {
                cell_m: 1.0,
                ..below(0.0)
            },
        ),
        (
            "other columns",
            geotiff::GridSpec {
                cols: 9,
                ..below(0.0)
            },
        ),
        (
            "another west edge",
            geotiff::GridSpec {
                min_x: 600_002.0,
                ..below(0.0)
            },
        ),
    ];
    for (what, b) in off_grid {
        let why = verdict(&b, &header(3)).unwrap_or_else(|| panic!("{what} passed"));
        assert!(
            why.starts_with("is not on the grid of t1.tif"),
            "{what}: {why}"
        );
        assert!(why.contains("top y 5099984"), "{what}: {why}");
    }
    let mut other = header(3);
    other.platform = "another".into();
    let why = verdict(&below(0.0), &other).expect("another platform passed");
    assert!(why.contains("metadata `PLATFORM` differs"), "{why}");
    let mut other = header(3);
    other.headings_deg.pop();
    let why = verdict(&below(0.0), &other).expect("other headings passed");
    assert!(
        why.contains("metadata `HEADINGS_DEG_CLOCKWISE_FROM_NORTH` differs"),
        "{why}"
    );
}
