//! `locomap terrain`: Horn slope, aspect and gradient bands of a DEM.

use crate::error::Result;
use crate::grid::GridSpec;
use std::path::Path;

/// Horn slope, aspect and gradient bands of a DEM (`locomap terrain`), warped to its UTM zone
/// first when `reproject` is set, computed and compressed by `threads` threads (all cores by
/// default; the bytes are the same whatever the number). Returns the grid written.
pub fn terrain(
    dem: &Path,
    reproject: bool,
    out: &Path,
    progress: Option<&dyn crate::progress::Progress>,
    compress: crate::io::geotiff::Compression,
    threads: Option<usize>,
) -> Result<GridSpec> {
    let warped;
    let src = if reproject {
        warped = crate::terrain::export::warp_to_utm(dem)?;
        warped.path()
    } else {
        dem
    };
    let threads = threads.unwrap_or_else(rayon::current_num_threads).max(1);
    super::thread_pool(threads)?.install(|| {
        crate::terrain::export::write_terrain(src, out, progress, compress, Some(threads))
    })
}
