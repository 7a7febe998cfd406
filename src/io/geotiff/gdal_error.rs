//! GDAL's per-thread error state, read after writes that report failures only there.

use crate::error::{Error, Result};
use std::path::Path;

/// Clears GDAL's last error on this thread (see [`gdal_failure`]).
pub(super) fn gdal_failure_reset() {
    // SAFETY: CPLErrorReset only clears this thread's error state.
    unsafe { gdal_sys::CPLErrorReset() }
}

/// GDAL's last error on this thread as an error when it was a failure. Before GDAL 3.7,
/// writing blocks and closing a dataset report a failed write (ENOSPC, EROFS) only there, not in
/// their return values, so a truncated file would otherwise pass as written.
pub(super) fn gdal_failure(path: &Path) -> Result<()> {
    // SAFETY: these read this thread's error state; the message pointer is valid until the next
    // GDAL call on this thread and is copied at once.
    let (class, number, msg) = unsafe {
        let class = gdal_sys::CPLGetLastErrorType();
        let msg = std::ffi::CStr::from_ptr(gdal_sys::CPLGetLastErrorMsg())
            .to_string_lossy()
            .into_owned();
        (class, gdal_sys::CPLGetLastErrorNo(), msg)
    };
    if class >= gdal_sys::CPLErr::CE_Failure {
        gdal_failure_reset();
        return Err(Error::gdal(
            path,
            gdal::errors::GdalError::CplError { class, number, msg },
        ));
    }
    Ok(())
}
