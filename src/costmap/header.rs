//! The map's header: the metadata items a layered map carries (docs/formats.md, "layers.tif"),
//! as one typed value, written and read here only. The planner, the no-route explanation and
//! the mosaic read a map through [`MapHeader::read`]; the map writer writes
//! [`MapHeader::items`]. Items this module does not know (a user's own, set with
//! `gdal_edit.py -mo`) are kept in `extra`, in their order, and written back after ours.

use crate::config::{Method, SlopeMode, UnknownCost};
use crate::error::{Error, Result};
use crate::heading::Headings;
use crate::io::geotiff::Raster;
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
    pub(crate) fn of_table(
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

    /// [`MapHeader::read`] of a raster already open.
    pub(crate) fn of_raster(raster: &Raster) -> Result<Option<Self>> {
        Self::from_items(&raster.metadata_items()).map_err(|(key, message)| {
            Error::input(&raster.path, format!("metadata `{key}`"), message)
        })
    }

    /// The header of these items (see [`MapHeader::read`]); an error names the item.
    pub(crate) fn from_items(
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
        let numbers = |k: &str| parts(get(k), k, ',', |x| x.parse::<f64>().ok());
        let v = required("METHOD")?;
        let method = v.parse::<Method>().map_err(|_| bad("METHOD", v))?;
        let v = required("SLOPE_MODE")?;
        let slope_mode = v.parse::<SlopeMode>().map_err(|_| bad("SLOPE_MODE", v))?;
        let v = required("UNKNOWN_CLASSES")?;
        let unknown = v
            .parse::<UnknownCost>()
            .map_err(|_| bad("UNKNOWN_CLASSES", v))?;
        let tile = match get("TILE") {
            None => None,
            Some(_) => Some(tile_of(&get)?),
        };
        let slope_classes = parts(get("SLOPE_CLASSES"), "SLOPE_CLASSES", ',', |x| {
            x.parse().ok()
        })?;
        let land_covers = parts(get("LAND_COVERS"), "LAND_COVERS", ';', |p| {
            let (c, n) = p.split_once('=')?;
            Some((c.parse::<u8>().ok()?, n.to_string()))
        })?;
        let not_priced = parts(
            get("CLASS_PROVENANCE"),
            "CLASS_PROVENANCE",
            ';',
            not_priced_of,
        )?;
        let turn_costs = parts(get("TURN_COSTS"), "TURN_COSTS", ';', turn_cost_of)?;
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
    pub(crate) fn without_tile(&self) -> Self {
        Self {
            tile: None,
            ..self.clone()
        }
    }

    /// The land cover's name, if the map names it.
    pub(crate) fn land_cover_name(&self, code: u8) -> Option<&str> {
        self.land_covers
            .iter()
            .find(|(c, _)| *c == code)
            .map(|(_, n)| n.as_str())
    }
}

/// Every part of item `k` (split at `sep`) parsed by `f`; an absent item is empty.
fn parts<T>(
    v: Option<&str>,
    k: &str,
    sep: char,
    f: impl Fn(&str) -> Option<T>,
) -> std::result::Result<Vec<T>, (String, String)> {
    v.unwrap_or("")
        .split(sep)
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(|x| f(x).ok_or_else(|| (k.to_string(), format!("`{x}` does not parse"))))
        .collect()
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
        provenance: provenance.parse().ok()?,
    })
}

/// `code=cost/provenance`.
fn turn_cost_of(p: &str) -> Option<MapTurnCost> {
    let (code, rest) = p.split_once('=')?;
    let (cost, provenance) = rest.split_once('/')?;
    Some(MapTurnCost {
        land_cover: code.parse().ok()?,
        turn_cost: cost.parse().ok()?,
        provenance: provenance.parse().ok()?,
    })
}

#[cfg(test)]
#[path = "header_tests.rs"]
mod tests;
