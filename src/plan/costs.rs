//! How a layered map's costs are held: Float32 as in the file, or quantised to UInt8 codes
//! (a quarter of the memory, for maps too large for Float32), read the same way by the search.

/// How a map's costs are held.
#[derive(Debug, Clone, PartialEq)]
pub enum Costs {
    /// Float32, as in the file (4 bytes per cell and heading).
    Float32(Vec<f32>),
    /// UInt8 codes (1 byte per cell and heading): code c < 254 stands for c × `step`, 254 for
    /// impassable, 255 for nodata. A route is then optimal for the quantised costs.
    Quantised {
        /// The codes, interleaved like [`Costs::Float32`].
        codes: Vec<u8>,
        /// The cost of one code step.
        step: f32,
        /// The cost each code stands for.
        lut: Box<[f32; 256]>,
    },
}

/// How [`super::LayeredMap::read_as`] holds the costs it reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// Float32, as stored.
    #[default]
    Float32,
    /// UInt8 codes in 254 even steps from 0 to the largest cost (a quarter of the memory).
    Quantised,
}

/// The UInt8 code of a cost for [`Costs::Quantised`] with code step `step`.
pub(super) fn quantise(v: f32, step: f32) -> u8 {
    if v.is_nan() {
        NODATA_CODE
    } else if v.is_infinite() {
        IMPASSABLE_CODE
    } else if step > 0.0 {
        (v / step).round().min(253.0) as u8
    } else {
        0
    }
}

/// The cost of each UInt8 code at code step `step`.
pub(super) fn code_table(step: f32) -> [f32; 256] {
    let mut lut = [0f32; 256];
    for (c, v) in lut.iter_mut().enumerate() {
        *v = c as f32 * step;
    }
    lut[IMPASSABLE_CODE as usize] = f32::INFINITY;
    lut[NODATA_CODE as usize] = f32::NAN;
    lut
}

pub(super) const IMPASSABLE_CODE: u8 = crate::costmap::IMPASSABLE_U8;
pub(super) const NODATA_CODE: u8 = crate::costmap::NODATA_U8;

impl Costs {
    /// The cost at interleaved index `j`.
    #[inline]
    pub fn get(&self, j: usize) -> f32 {
        match self {
            Costs::Float32(v) => v[j],
            Costs::Quantised { codes, lut, .. } => lut[codes[j] as usize],
        }
    }

    /// Number of values (cells × headings).
    pub fn len(&self) -> usize {
        match self {
            Costs::Float32(v) => v.len(),
            Costs::Quantised { codes, .. } => codes.len(),
        }
    }

    /// Whether there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The Float32 costs, to change them; `None` for quantised ones.
    pub(crate) fn as_f32_mut(&mut self) -> Option<&mut Vec<f32>> {
        match self {
            Costs::Float32(v) => Some(v),
            Costs::Quantised { .. } => None,
        }
    }

    /// The code step of quantised costs.
    pub(crate) fn quantised_step(&self) -> Option<f32> {
        match self {
            Costs::Float32(_) => None,
            Costs::Quantised { step, .. } => Some(*step),
        }
    }
}
