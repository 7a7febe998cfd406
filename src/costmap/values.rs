//! The values a layered map reserves besides its costs in [0, 1]: nodata, impassable and
//! never-driven cell-headings carrying their class (layout 3), and the UInt8 copy's codes
//! (docs/formats.md, "Layered cost map").

/// Nodata of the Float32 layers.
pub const NODATA: f32 = -9999.0;
/// A cell-heading that is never entered (blocked land cover, attempted but not traversable, a
/// feature over its safety limit, a land cover the table lacks): values in [2, 3), above every
/// cost so QGIS ramps show them as the dearest, carrying the class ([`impassable_value`]).
pub const IMPASSABLE: f32 = 2.0;
/// A cell-heading whose class was never driven (fallback), when `map.unknown = "impassable"`:
/// values in [1.5, 2), between the costs and [`IMPASSABLE`], carrying the class
/// ([`unknown_value`]); the planner treats them as impassable unless `plan --unknown C` prices
/// them.
pub const UNKNOWN: f32 = 1.5;
/// The class number a reserved value carries: land-cover code × 100 + slope class index (the
/// index into the table's slope classes, lowest first; tables have fewer than 100).
fn class_number(code: u8, k: usize) -> f32 {
    (code as u32 * 100 + k as u32) as f32
}

/// The value of an impassable cell-heading of land cover `code` and slope class index `k`:
/// 2 + (code · 100 + k) / 32768, exact in Float32 (every code and class fits below 3).
pub fn impassable_value(code: u8, k: usize) -> f32 {
    IMPASSABLE + class_number(code, k) / 32768.0
}

/// The value of a never-driven cell-heading of class (`code`, `k`): 1.5 + (code · 100 + k) /
/// 65536, exact in Float32 (below 2 for every code and class).
pub fn unknown_value(code: u8, k: usize) -> f32 {
    UNKNOWN + class_number(code, k) / 65536.0
}

/// What a reserved map value stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Reserved {
    /// Never entered.
    Impassable,
    /// Never driven.
    Unknown,
}

/// The reserved kind of a map value and the class it carries (land-cover code, slope class
/// index), or `None` for a cost or nodata. (In a layout-2 map every class reads as (0, 0).)
pub fn reserved(v: f32) -> Option<(Reserved, (u8, usize))> {
    let (kind, n) = if (IMPASSABLE..3.0).contains(&v) {
        (Reserved::Impassable, (v - IMPASSABLE) * 32768.0)
    } else if (UNKNOWN..IMPASSABLE).contains(&v) {
        (Reserved::Unknown, (v - UNKNOWN) * 65536.0)
    } else {
        return None;
    };
    let n = n.round() as u32;
    Some((kind, ((n / 100) as u8, (n % 100) as usize)))
}

/// Largest cost of the UInt8 copy (cost × 253).
pub const MAX_COST_U8: u8 = 253;
/// Impassable (and unknown) in the UInt8 copy: ROS costmap_2d's "lethal".
pub const IMPASSABLE_U8: u8 = 254;
/// Nodata of the UInt8 copy.
pub const NODATA_U8: u8 = 255;
