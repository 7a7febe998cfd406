//! The map's header: the metadata items a layered map carries (docs/formats.md, "layers.tif"),
//! as one typed value, written and read here only. The planner, the no-route explanation and
//! the mosaic read a map through [`MapHeader::read`]; the map writer writes
//! [`MapHeader::items`]. Items this module does not know (a user's own, set with
//! `gdal_edit.py -mo`) are kept in `extra`, in their order, and written back after ours.

use crate::config::{Method, SlopeMode, UnknownCost};
use crate::error::{Error, Result};
use crate::heading::Headings;
use crate::table::turns::TurnProvenance;
use crate::table::{CostTable, Passability, Provenance};
use std::path::Path;

/// Version of the layer layout, written as `LAYOUT` into the map's metadata. Layout 3 carries
/// the class in the reserved values; layout 2 (exactly 2 and 1.5) is still read.
pub const LAYOUT: &str = "locomap-layers-3";
/// The layout before the reserved values carried their class.
pub const LAYOUT_2: &str = "locomap-layers-2";

/// How the map's values are laid out (`LAYOUT`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Float32 costs in [0, 1], reserved values carrying their class (layout 3).
    Float32,
    /// Float32 costs, reserved values exactly 2 (impassable) and 1.5 (unknown) (layout 2).
    Float32Layout2,
    /// The UInt8 copy: cost × 253, 254 impassable or unknown, 255 nodata.
    UInt8,
}

impl Layout {
    /// The `LAYOUT` value.
    pub fn as_str(self) -> String {
        match self {
            Layout::Float32 => LAYOUT.into(),
            Layout::Float32Layout2 => LAYOUT_2.into(),
            Layout::UInt8 => format!("{LAYOUT}-uint8"),
        }
    }

    fn parse(s: &str) -> Option<Self> {
        [Layout::Float32, Layout::Float32Layout2, Layout::UInt8]
            .into_iter()
            .find(|l| l.as_str() == s)
    }
}

/// Where a tile of `locomap map --tile I/N` lies in the whole map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tile {
    /// I, from 1.
    pub index: usize,
    /// N.
    pub of: usize,
    /// The tile's rows of the whole grid, end exclusive.
    pub rows: (usize, usize),
    /// Rows of the whole grid.
    pub full_rows: usize,
}

/// A class the table does not price (impassable or never driven), and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotPriced {
    /// Land-cover code.
    pub land_cover: u8,
    /// The slope class's label (as `SLOPE_CLASSES` numbers it).
    pub slope_class: i32,
    /// Why it is not priced.
    pub provenance: Provenance,
}

/// One land cover's turn cost as the map carries it (4 decimals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapTurnCost {
    /// Land-cover code.
    pub land_cover: u8,
    /// Cost·m per 45° of heading change, as written (4 decimals).
    pub turn_cost: f64,
    /// Where it came from.
    pub provenance: TurnProvenance,
}

/// Everything a layered map says about itself.
#[derive(Debug, Clone, PartialEq)]
pub struct MapHeader {
    /// The values' layout.
    pub layout: Layout,
    /// The platform the table is of.
    pub platform: String,
    /// The method the table was built by.
    pub method: Method,
    /// The table's config hash.
    pub config_hash: String,
    /// Which slope the cells are classed by.
    pub slope_mode: SlopeMode,
    /// What never-driven classes are on the map.
    pub unknown: UnknownCost,
    /// Bearings of the heading bands [deg clockwise from north].
    pub headings_deg: Vec<f64>,
    /// The tile's place, for a tile.
    pub tile: Option<Tile>,
    /// Slope-class edges [deg]; class k spans edges k to k + 1 (not in the UInt8 copy).
    pub slope_edges_deg: Vec<f64>,
    /// Slope-class labels (not in the UInt8 copy).
    pub slope_classes: Vec<i32>,
    /// Land covers: code and name (not in the UInt8 copy).
    pub land_covers: Vec<(u8, String)>,
    /// The classes the table does not price (not in the UInt8 copy).
    pub not_priced: Vec<NotPriced>,
    /// Turn costs per land cover (band `turn_cost`), when the table has them.
    pub turn_costs: Vec<MapTurnCost>,
    /// Whether the map has the `cost_sd` band.
    pub cost_sd: bool,
    /// Items this module does not know, as read.
    pub extra: Vec<(String, String)>,
}

const IMPASSABLE_VALUES: &str =
    "2 + (land-cover code * 100 + slope class index) / 32768, in [2, 3)";
const UNKNOWN_VALUES: &str =
    "1.5 + (land-cover code * 100 + slope class index) / 65536, in [1.5, 2)";
const TURN_COST_UNITS: &str = "cost * m per 45 degrees of heading change (band turn_cost)";
const COST_SD: &str = "band cost_sd: the largest over the headings of the sd of the heading's \
     class (the standard error of a measured class's mean cost, a learned model's predictive sd \
     of a predicted one); plan --risk K plans on cost + K * cost_sd";

/// Every key [`MapHeader::items`] may write; the rest of a map's items are `extra`.
const KNOWN: [&str; 21] = [
    "LAYOUT",
    "PLATFORM",
    "METHOD",
    "CONFIG_HASH",
    "SLOPE_MODE",
    "UNKNOWN_CLASSES",
    "HEADINGS_DEG_CLOCKWISE_FROM_NORTH",
    "TILE",
    "TILE_ROWS",
    "FULL_GRID_ROWS",
    "COST_RANGE",
    "IMPASSABLE_VALUES",
    "UNKNOWN_VALUES",
    "IMPASSABLE_VALUE",
    "SLOPE_EDGES_DEG",
    "SLOPE_CLASSES",
    "LAND_COVERS",
    "CLASS_PROVENANCE",
    "TURN_COSTS",
    "TURN_COST_UNITS",
    "COST_SD",
];

fn joined<T>(v: &[T], sep: &str, f: impl Fn(&T) -> String) -> String {
    v.iter().map(f).collect::<Vec<_>>().join(sep)
}

impl MapHeader {
    /// The header of a Float32 map of `table` with these headings (and tile).
    pub fn of_table(
        table: &CostTable,
        unknown: UnknownCost,
        headings: Headings,
        tile: Option<Tile>,
    ) -> Self {
        let not_priced = table
            .cells
            .iter()
            .filter(|c| table.passability(c.land_cover, c.slope_class) != Passability::Passable)
            .map(|c| NotPriced {
                land_cover: c.land_cover,
                slope_class: c.slope_class,
                provenance: c.provenance,
            })
            .collect();
        let turn_costs = table
            .turn_costs
            .iter()
            .map(|t| MapTurnCost {
                land_cover: t.land_cover,
                turn_cost: t.turn_cost,
                provenance: t.provenance,
            })
            .collect();
        Self {
            layout: Layout::Float32,
            platform: table.platform.clone(),
            method: table.method,
            config_hash: table.config_hash.clone(),
            slope_mode: table.slope_mode,
            unknown,
            headings_deg: (0..headings.count())
                .map(|k| headings.bearing_deg(k))
                .collect(),
            tile,
            slope_edges_deg: table.slope_edges_deg.clone(),
            slope_classes: table.slope_classes.clone(),
            land_covers: table
                .land_covers
                .iter()
                .map(|l| (l.code, l.name.clone()))
                .collect(),
            not_priced,
            turn_costs,
            cost_sd: super::class_sds(table).is_some(),
            extra: Vec::new(),
        }
    }

    /// The header of the UInt8 copy of this map: its layout, and neither the tile's place nor
    /// the classes (its reserved value carries none).
    pub fn uint8(&self) -> Self {
        Self {
            layout: Layout::UInt8,
            tile: None,
            slope_edges_deg: Vec::new(),
            slope_classes: Vec::new(),
            land_covers: Vec::new(),
            not_priced: Vec::new(),
            turn_costs: Vec::new(),
            cost_sd: false,
            ..self.clone()
        }
    }

    /// The metadata items, in the order the map carries them.
    pub fn items(&self) -> Vec<(String, String)> {
        let mut m: Vec<(&str, String)> = vec![
            ("LAYOUT", self.layout.as_str()),
            ("PLATFORM", self.platform.clone()),
            ("METHOD", self.method.as_str().into()),
            ("CONFIG_HASH", self.config_hash.clone()),
            ("SLOPE_MODE", self.slope_mode.as_str().into()),
            ("UNKNOWN_CLASSES", self.unknown.to_string()),
            (
                "HEADINGS_DEG_CLOCKWISE_FROM_NORTH",
                joined(&self.headings_deg, ",", |b| b.to_string()),
            ),
        ];
        if let Some(t) = &self.tile {
            m.push(("TILE", format!("{}/{}", t.index, t.of)));
            m.push(("TILE_ROWS", format!("{},{}", t.rows.0, t.rows.1)));
            m.push(("FULL_GRID_ROWS", t.full_rows.to_string()));
        }
        if self.layout == Layout::UInt8 {
            let (max, impassable) = (super::MAX_COST_U8, super::IMPASSABLE_U8);
            m.push(("COST_RANGE", format!("0,{max} (cost × {max})")));
            m.push(("IMPASSABLE_VALUE", format!("{impassable} (also unknown)")));
        } else {
            m.push(("COST_RANGE", "0,1".into()));
            m.push(("IMPASSABLE_VALUES", IMPASSABLE_VALUES.into()));
            m.push(("UNKNOWN_VALUES", UNKNOWN_VALUES.into()));
            m.push((
                "SLOPE_EDGES_DEG",
                joined(&self.slope_edges_deg, ",", |e| e.to_string()),
            ));
            m.push((
                "SLOPE_CLASSES",
                joined(&self.slope_classes, ",", |c| c.to_string()),
            ));
            m.push((
                "LAND_COVERS",
                joined(&self.land_covers, ";", |(c, n)| format!("{c}={n}")),
            ));
            m.push((
                "CLASS_PROVENANCE",
                joined(&self.not_priced, ";", |c| {
                    format!(
                        "{}/{}={}",
                        c.land_cover,
                        c.slope_class,
                        c.provenance.as_str()
                    )
                }),
            ));
            if !self.turn_costs.is_empty() {
                m.push((
                    "TURN_COSTS",
                    joined(&self.turn_costs, ";", |t| {
                        format!(
                            "{}={:.4}/{}",
                            t.land_cover,
                            t.turn_cost,
                            t.provenance.as_str()
                        )
                    }),
                ));
                m.push(("TURN_COST_UNITS", TURN_COST_UNITS.into()));
            }
            if self.cost_sd {
                m.push(("COST_SD", COST_SD.into()));
            }
        }
        m.into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .chain(self.extra.iter().cloned())
            .collect()
    }

    /// The header of the map at `path`, or `None` for a raster that is not a locomap map (no
    /// `LAYOUT` of ours). A locomap map whose items do not parse, or that lacks one, is refused
    /// naming the item (a layout-2 map only needs its `LAYOUT`).
    pub fn read(path: &Path) -> Result<Option<Self>> {
        let items = crate::io::geotiff::metadata_items(path)?;
        Self::from_items(&items)
            .map_err(|(key, message)| Error::input(path, format!("metadata `{key}`"), message))
    }

    /// The header of these items (see [`MapHeader::read`]); an error names the item.
    pub fn from_items(
        items: &[(String, String)],
    ) -> std::result::Result<Option<Self>, (String, String)> {
        let get = |k: &str| {
            items
                .iter()
                .find(|(key, _)| key == k)
                .map(|(_, v)| v.as_str())
        };
        let Some(layout) = get("LAYOUT").and_then(Layout::parse) else {
            return Ok(None);
        };
        let bad = |k: &str, v: &str| (k.to_string(), format!("`{v}` does not parse"));
        // Layout-2 maps (older locomap) are read for their layout: items they may lack take
        // their defaults there, and are required of every later layout.
        let legacy = layout == Layout::Float32Layout2;
        let required = |k: &str| match get(k) {
            Some(v) => Ok(v),
            None if legacy => Ok(match k {
                "METHOD" => "locomap",
                "SLOPE_MODE" => "along_heading",
                "UNKNOWN_CLASSES" => "impassable",
                _ => "",
            }),
            None => Err((k.to_string(), "missing from a locomap map".to_string())),
        };
        let list = |k: &str, sep: char| -> Vec<&str> {
            get(k)
                .unwrap_or("")
                .split(sep)
                .map(str::trim)
                .filter(|x| !x.is_empty())
                .collect()
        };
        let numbers = |k: &str| -> std::result::Result<Vec<f64>, (String, String)> {
            list(k, ',')
                .into_iter()
                .map(|x| x.parse().map_err(|_| bad(k, x)))
                .collect()
        };
        let v = required("METHOD")?;
        let method = Method::parse(v).ok_or_else(|| bad("METHOD", v))?;
        let v = required("SLOPE_MODE")?;
        let slope_mode = SlopeMode::parse(v).ok_or_else(|| bad("SLOPE_MODE", v))?;
        let v = required("UNKNOWN_CLASSES")?;
        let unknown = UnknownCost::parse(v).ok_or_else(|| bad("UNKNOWN_CLASSES", v))?;
        let tile = match get("TILE") {
            None => None,
            Some(_) => Some(tile_of(&get)?),
        };
        let slope_classes = list("SLOPE_CLASSES", ',')
            .into_iter()
            .map(|x| x.parse().map_err(|_| bad("SLOPE_CLASSES", x)))
            .collect::<std::result::Result<_, _>>()?;
        let land_covers = list("LAND_COVERS", ';')
            .into_iter()
            .map(|p| {
                let (c, n) = p.split_once('=').ok_or_else(|| bad("LAND_COVERS", p))?;
                let code: u8 = c.parse().map_err(|_| bad("LAND_COVERS", p))?;
                Ok::<_, (String, String)>((code, n.to_string()))
            })
            .collect::<std::result::Result<_, _>>()?;
        let not_priced = list("CLASS_PROVENANCE", ';')
            .into_iter()
            .map(|p| not_priced_of(p).ok_or_else(|| bad("CLASS_PROVENANCE", p)))
            .collect::<std::result::Result<_, _>>()?;
        let turn_costs = list("TURN_COSTS", ';')
            .into_iter()
            .map(|p| turn_cost_of(p).ok_or_else(|| bad("TURN_COSTS", p)))
            .collect::<std::result::Result<_, _>>()?;
        Ok(Some(Self {
            layout,
            // GDAL drops an empty item: a table without a platform name or config hash (a CSV
            // table) writes none.
            platform: get("PLATFORM").unwrap_or_default().to_string(),
            method,
            config_hash: get("CONFIG_HASH").unwrap_or_default().to_string(),
            slope_mode,
            unknown,
            headings_deg: numbers("HEADINGS_DEG_CLOCKWISE_FROM_NORTH")?,
            tile,
            slope_edges_deg: numbers("SLOPE_EDGES_DEG")?,
            slope_classes,
            land_covers,
            not_priced,
            turn_costs,
            cost_sd: get("COST_SD").is_some(),
            extra: items
                .iter()
                .filter(|(k, _)| !KNOWN.contains(&k.as_str()))
                .cloned()
                .collect(),
        }))
    }

    /// The header without the tile's place (what the joined map carries).
    pub fn without_tile(&self) -> Self {
        Self {
            tile: None,
            ..self.clone()
        }
    }

    /// The land cover's name, if the map names it.
    pub fn land_cover_name(&self, code: u8) -> Option<&str> {
        self.land_covers
            .iter()
            .find(|(c, _)| *c == code)
            .map(|(_, n)| n.as_str())
    }
}

type Lookup<'a> = dyn Fn(&str) -> Option<&'a str> + 'a;

/// `TILE` = `I/N`, `TILE_ROWS` = `a,b`, `FULL_GRID_ROWS` = `rows`.
fn tile_of<'a>(get: &Lookup<'a>) -> std::result::Result<Tile, (String, String)> {
    let item = |k: &str| {
        get(k).ok_or_else(|| {
            (
                k.to_string(),
                "missing: not a tile of `locomap map --tile I/N`".to_string(),
            )
        })
    };
    let pair = |k: &str, sep: char| {
        let v = item(k)?;
        let bad = || (k.to_string(), format!("`{v}`"));
        let (a, b) = v.split_once(sep).ok_or_else(bad)?;
        Ok::<_, (String, String)>((a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?))
    };
    let (index, of) = pair("TILE", '/')?;
    let rows = pair("TILE_ROWS", ',')?;
    let full = item("FULL_GRID_ROWS")?;
    let full_rows = full
        .parse()
        .map_err(|_| ("FULL_GRID_ROWS".to_string(), format!("`{full}`")))?;
    Ok(Tile {
        index,
        of,
        rows,
        full_rows,
    })
}

/// `code/class=provenance`.
fn not_priced_of(p: &str) -> Option<NotPriced> {
    let (class, provenance) = p.split_once('=')?;
    let (code, slope_class) = class.split_once('/')?;
    Some(NotPriced {
        land_cover: code.parse().ok()?,
        slope_class: slope_class.parse().ok()?,
        provenance: Provenance::parse(provenance)?,
    })
}

/// `code=cost/provenance`.
fn turn_cost_of(p: &str) -> Option<MapTurnCost> {
    let (code, rest) = p.split_once('=')?;
    let (cost, provenance) = rest.split_once('/')?;
    Some(MapTurnCost {
        land_cover: code.parse().ok()?,
        turn_cost: cost.parse().ok()?,
        provenance: TurnProvenance::parse(provenance)?,
    })
}

#[cfg(test)]
mod tests {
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
}
