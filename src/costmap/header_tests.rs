//! The map header's round trip: items as a map carries them, read typed and written back.

use super::*;

fn items(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// A tile of a map with every optional part: turn costs, the sd band, a user's own item.
fn tile_items() -> Vec<(String, String)> {
    items(&[
        ("LAYOUT", "locomap-layers-3"),
        ("PLATFORM", "tracked"),
        ("METHOD", "paper"),
        ("CONFIG_HASH", "abc123"),
        ("SLOPE_MODE", "terrain_signed"),
        ("UNKNOWN_CLASSES", "0.8"),
        (
            "HEADINGS_DEG_CLOCKWISE_FROM_NORTH",
            "0,45,90,135,180,225,270,315",
        ),
        ("TILE", "2/4"),
        ("TILE_ROWS", "250,500"),
        ("FULL_GRID_ROWS", "1000"),
        ("COST_RANGE", "0,1"),
        ("IMPASSABLE_VALUES", IMPASSABLE_VALUES),
        ("UNKNOWN_VALUES", UNKNOWN_VALUES),
        ("SLOPE_EDGES_DEG", "-90,-22.5,-7.5,7.5,22.5,90"),
        ("SLOPE_CLASSES", "-2,-1,0,1,2"),
        ("LAND_COVERS", "1=Needle forest;4=Paved road, asphalt"),
        ("CLASS_PROVENANCE", "1/2=over_limit;4/-2=fallback"),
        ("TURN_COSTS", "1=0.1250/measured;4=0.0000/no_data"),
        ("TURN_COST_UNITS", TURN_COST_UNITS),
        ("COST_SD", COST_SD),
        ("SURVEYOR", "a user's own item"),
    ])
}

#[test]
fn a_tile_header_reads_typed_and_writes_back_the_same_items() {
    let written = tile_items();
    let h = MapHeader::from_items(&written).unwrap().unwrap();
    assert_eq!(h.layout, Layout::Float32);
    assert_eq!(h.method, Method::Paper);
    assert_eq!(h.slope_mode, SlopeMode::TerrainSigned);
    assert_eq!(h.unknown, UnknownCost::Cost(0.8));
    assert_eq!(h.headings_deg[3], 135.0);
    assert_eq!(
        h.tile,
        Some(Tile {
            index: 2,
            of: 4,
            rows: (250, 500),
            full_rows: 1000
        })
    );
    assert_eq!(h.slope_edges_deg[1], -22.5);
    assert_eq!(h.land_cover_name(4), Some("Paved road, asphalt"));
    assert_eq!(
        h.not_priced[1],
        NotPriced {
            land_cover: 4,
            slope_class: -2,
            provenance: Provenance::Fallback
        }
    );
    assert_eq!(h.turn_costs[0].turn_cost, 0.125);
    assert_eq!(h.turn_costs[1].provenance, TurnProvenance::NoData);
    assert!(h.cost_sd);
    assert_eq!(h.extra, items(&[("SURVEYOR", "a user's own item")]));
    assert_eq!(h.items(), written, "the items round-trip in their order");
    // The joined map: the same items without the tile's place.
    let joined: Vec<_> = written
        .iter()
        .filter(|(k, _)| !["TILE", "TILE_ROWS", "FULL_GRID_ROWS"].contains(&k.as_str()))
        .cloned()
        .collect();
    assert_eq!(h.without_tile().items(), joined);
}

#[test]
fn the_uint8_copy_carries_its_own_range_and_no_classes() {
    let h = MapHeader::from_items(&tile_items()).unwrap().unwrap();
    let u = h.uint8();
    let text = u.items();
    let keys: Vec<&str> = text.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        &keys[..8],
        [
            "LAYOUT",
            "PLATFORM",
            "METHOD",
            "CONFIG_HASH",
            "SLOPE_MODE",
            "UNKNOWN_CLASSES",
            "HEADINGS_DEG_CLOCKWISE_FROM_NORTH",
            "COST_RANGE"
        ]
    );
    assert_eq!(text[0].1, "locomap-layers-3-uint8");
    assert_eq!(text[7].1, "0,253 (cost × 253)");
    assert_eq!(
        text[8],
        ("IMPASSABLE_VALUE".into(), "254 (also unknown)".into())
    );
    assert_eq!(MapHeader::from_items(&text).unwrap().unwrap(), u);
}

#[test]
fn other_rasters_have_no_header_and_a_broken_item_is_named() {
    assert_eq!(
        MapHeader::from_items(&items(&[("AREA_OR_POINT", "Area")])).unwrap(),
        None
    );
    let mut broken = tile_items();
    broken[16].1 = "1/2=over the limit".into();
    let (key, message) = MapHeader::from_items(&broken).unwrap_err();
    assert_eq!(key, "CLASS_PROVENANCE");
    assert!(message.contains("over the limit"), "{message}");
    let mut missing = tile_items();
    missing.retain(|(k, _)| k != "SLOPE_MODE");
    assert_eq!(MapHeader::from_items(&missing).unwrap_err().0, "SLOPE_MODE");
    // GDAL drops empty items: a CSV table's map has no CONFIG_HASH.
    let mut unnamed = tile_items();
    unnamed.retain(|(k, _)| k != "CONFIG_HASH");
    assert_eq!(
        MapHeader::from_items(&unnamed)
            .unwrap()
            .unwrap()
            .config_hash,
        ""
    );
    // Layout 2 (before SLOPE_MODE and the classed reserved values): read for its layout.
    let old = MapHeader::from_items(&items(&[("LAYOUT", "locomap-layers-2")]))
        .unwrap()
        .unwrap();
    assert_eq!(old.layout, Layout::Float32Layout2);
    assert_eq!(old.slope_mode, SlopeMode::AlongHeading);
}
