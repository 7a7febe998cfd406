//! The land-cover products `site init` knows, mapped to the paper's classes (Eder et al. 2023,
//! Table 1) and their blocked flags, and the way classes of OpenStreetMap highways. Each table is
//! written beside the site config as an editable CSV; `--mapping` / `--ways-mapping` read an
//! edited one back. The choices below are judgement, not measurement: a user who knows the site
//! should edit them (docs/formats.md "Site init").

use crate::config::LegendEntry;

/// The site legend `site init` writes: the paper's seventeen classes (codes 1–17, the demo
/// site's) and snow and ice, which the paper's site lacks but land-cover products have.
pub(crate) fn target_legend() -> Vec<LegendEntry> {
    const CLASSES: [(&str, &str, bool, &str); 18] = [
        ("NF", "Natural forest", false, "#1f5f2a"),
        ("SL", "Shrubland", false, "#7a9a3a"),
        ("DR", "Dirt road", false, "#b08850"),
        ("P", "Path", false, "#d9b98c"),
        ("RO", "Road (paved)", false, "#5a5a5a"),
        ("AM", "Alpine meadow", false, "#b5d96a"),
        ("DV", "Dry vegetation", false, "#d8cf7a"),
        ("LV", "Low vegetation (pasture)", false, "#9fe08a"),
        ("MV", "Medium vegetation", false, "#5fae57"),
        ("HV", "High vegetation (dwarf pine)", false, "#2f8a4a"),
        ("RI", "River", true, "#2a6fdb"),
        ("L", "Lake", true, "#1c4fa8"),
        ("B", "Building", true, "#c0392b"),
        ("WR", "Wetland and reed", true, "#5fb8b0"),
        ("S", "Scree and boulder field", true, "#a7a29a"),
        ("C", "Cliff and rock face", true, "#4a3f3a"),
        ("F", "Fence", true, "#ff7f00"),
        ("SI", "Snow and ice", true, "#e8f4fa"),
    ];
    CLASSES
        .iter()
        .enumerate()
        .map(|(i, (abbr, name, blocked, color))| LegendEntry {
            code: i as u8 + 1,
            abbr: (*abbr).into(),
            name: (*name).into(),
            blocked: *blocked,
            color: (*color).into(),
        })
        .collect()
}

/// A land-cover product.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// ESA WorldCover 2020 / 2021 (10 m, 11 classes, codes 10–100, 0 = no data).
    WorldCover,
    /// CORINE Land Cover (100 m, 44 classes; level-3 codes 111–523, or the raster product's
    /// grid codes 1–44).
    Corine,
}

/// One row of a land-cover mapping: a product code, its name, the target class.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MappingRow {
    /// The code in the product's raster.
    pub code: u16,
    /// The product's name for it.
    pub name: String,
    /// The target legend's abbreviation.
    pub abbr: String,
}

/// ESA WorldCover v100/v200 classes (product user manual, Table 1).
const WORLDCOVER: [(u16, &str, &str); 11] = [
    (10, "Tree cover", "NF"),
    (20, "Shrubland", "SL"),
    (30, "Grassland", "LV"),
    (40, "Cropland", "MV"),
    (50, "Built-up", "B"),
    (60, "Bare / sparse vegetation", "DV"),
    (70, "Snow and ice", "SI"),
    (80, "Permanent water bodies", "L"),
    (90, "Herbaceous wetland", "WR"),
    (95, "Mangroves", "WR"),
    (100, "Moss and lichen", "AM"),
];

/// CORINE Land Cover level-3 nomenclature, in grid-code order (grid code = position + 1).
const CORINE: [(u16, &str, &str); 44] = [
    (111, "Continuous urban fabric", "B"),
    (112, "Discontinuous urban fabric", "B"),
    (121, "Industrial or commercial units", "B"),
    (122, "Road and rail networks and associated land", "RO"),
    (123, "Port areas", "B"),
    (124, "Airports", "B"),
    (131, "Mineral extraction sites", "S"),
    (132, "Dump sites", "S"),
    (133, "Construction sites", "B"),
    (141, "Green urban areas", "LV"),
    (142, "Sport and leisure facilities", "LV"),
    (211, "Non-irrigated arable land", "MV"),
    (212, "Permanently irrigated land", "MV"),
    (213, "Rice fields", "WR"),
    (221, "Vineyards", "MV"),
    (222, "Fruit trees and berry plantations", "HV"),
    (223, "Olive groves", "HV"),
    (231, "Pastures", "LV"),
    (241, "Annual crops associated with permanent crops", "MV"),
    (242, "Complex cultivation patterns", "MV"),
    (
        243,
        "Land principally occupied by agriculture with significant areas of natural vegetation",
        "MV",
    ),
    (244, "Agro-forestry areas", "NF"),
    (311, "Broad-leaved forest", "NF"),
    (312, "Coniferous forest", "NF"),
    (313, "Mixed forest", "NF"),
    (321, "Natural grasslands", "AM"),
    (322, "Moors and heathland", "SL"),
    (323, "Sclerophyllous vegetation", "SL"),
    (324, "Transitional woodland-shrub", "SL"),
    (331, "Beaches dunes sands", "DV"),
    (332, "Bare rocks", "C"),
    (333, "Sparsely vegetated areas", "DV"),
    (334, "Burnt areas", "DV"),
    (335, "Glaciers and perpetual snow", "SI"),
    (411, "Inland marshes", "WR"),
    (412, "Peat bogs", "WR"),
    (421, "Salt marshes", "WR"),
    (422, "Salines", "WR"),
    (423, "Intertidal flats", "WR"),
    (511, "Water courses", "RI"),
    (512, "Water bodies", "L"),
    (521, "Coastal lagoons", "L"),
    (522, "Estuaries", "L"),
    (523, "Sea and ocean", "L"),
];

impl Preset {
    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Preset::WorldCover => "worldcover",
            Preset::Corine => "corine",
        }
    }

    /// The mapping for a raster whose codes are `codes` (the distinct codes it holds): for
    /// CORINE, the raster product's grid codes 1–44 when every code is ≤ 48, else the level-3
    /// codes.
    pub fn mapping(self, codes: &[u16]) -> Vec<MappingRow> {
        let row = |code: u16, name: &str, abbr: &str| MappingRow {
            code,
            name: name.into(),
            abbr: abbr.into(),
        };
        match self {
            Preset::WorldCover => WORLDCOVER.iter().map(|r| row(r.0, r.1, r.2)).collect(),
            Preset::Corine if !codes.is_empty() && codes.iter().all(|&c| c <= 48) => CORINE
                .iter()
                .enumerate()
                .map(|(i, r)| row(i as u16 + 1, r.1, r.2))
                .collect(),
            Preset::Corine => CORINE.iter().map(|r| row(r.0, r.1, r.2)).collect(),
        }
    }

    /// Codes the product uses for "no data" (cells left without land cover).
    pub(crate) fn nodata_codes(self, grid_codes: bool) -> &'static [u16] {
        match (self, grid_codes) {
            (Preset::WorldCover, _) => &[0],
            // CLC rasters: 48 = NODATA, 49/50 = unclassified, 128/255 = outside.
            (Preset::Corine, true) => &[0, 48, 49, 50, 128, 255],
            (Preset::Corine, false) => &[0, 990, 995, 999],
        }
    }
}

/// One way class: an OpenStreetMap `highway` value, its class and its width.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WayRow {
    /// The attribute value (`highway=track`).
    pub value: String,
    /// The target legend's abbreviation (RO, DR or P).
    pub abbr: String,
    /// Width burnt into the land cover [m].
    pub width_m: f64,
}

/// OpenStreetMap highway values (wiki "Key:highway") as the paper's way classes, with typical
/// widths of the carriageway (the road's verge is left to the land cover).
pub(crate) fn osm_ways() -> Vec<WayRow> {
    const WAYS: [(&str, &str, f64); 22] = [
        ("motorway", "RO", 20.0),
        ("trunk", "RO", 14.0),
        ("primary", "RO", 9.0),
        ("secondary", "RO", 7.0),
        ("tertiary", "RO", 6.0),
        ("unclassified", "RO", 5.0),
        ("residential", "RO", 5.0),
        ("living_street", "RO", 4.0),
        ("service", "RO", 4.0),
        ("motorway_link", "RO", 8.0),
        ("trunk_link", "RO", 7.0),
        ("primary_link", "RO", 6.0),
        ("secondary_link", "RO", 6.0),
        ("tertiary_link", "RO", 5.0),
        ("road", "RO", 5.0),
        ("track", "DR", 3.0),
        ("path", "P", 1.5),
        ("footway", "P", 1.5),
        ("bridleway", "P", 2.0),
        ("cycleway", "P", 2.0),
        ("steps", "P", 1.5),
        ("pedestrian", "P", 3.0),
    ];
    WAYS.iter()
        .map(|(v, a, w)| WayRow {
            value: (*v).into(),
            abbr: (*a).into(),
            width_m: *w,
        })
        .collect()
}
