//! iceoryx2 maps every preallocated sample up front; when /dev/shm is too small the
//! failure surfaces as a bus error or an opaque creation failure deep inside
//! iceoryx2. Checking the budget first turns that into an actionable message.

use std::ffi::CString;
use std::path::Path;

use crate::IpcError;

pub const SHM_DIR: &str = "/dev/shm";

pub fn shared_memory_free_bytes(dir: &Path) -> std::io::Result<u64> {
    let c = CString::new(dir.as_os_str().as_encoded_bytes())
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))?;
    // SAFETY: statvfs writes into the zeroed struct we pass; the path is NUL-terminated.
    let mut stat: libc::statvfs = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::statvfs(c.as_ptr(), &mut stat) };
    if rc != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(stat.f_bavail as u64 * stat.f_frsize as u64)
}

/// Fails when `dir` has less than `required_bytes` free. `what` says what needs it.
pub fn check_shared_memory(dir: &Path, required_bytes: u64, what: &str) -> Result<(), IpcError> {
    let free = shared_memory_free_bytes(dir).map_err(|e| IpcError::Service {
        service: dir.display().to_string(),
        operation: "statvfs",
        reason: e.to_string(),
    })?;
    if free < required_bytes {
        return Err(IpcError::SharedMemoryTooSmall {
            dir: dir.display().to_string(),
            free_mb: free / 1_000_000,
            required_mb: required_bytes.div_ceil(1_000_000),
            what: what.to_owned(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_free_space_of_a_real_filesystem() {
        let free = shared_memory_free_bytes(Path::new("/tmp")).unwrap();
        assert!(free > 0);
    }

    #[test]
    fn too_small_budget_is_a_clear_error() {
        let free = shared_memory_free_bytes(Path::new("/tmp")).unwrap();
        let err = check_shared_memory(Path::new("/tmp"), free + (1 << 40), "camera frames")
            .unwrap_err()
            .to_string();
        assert!(err.contains("/tmp has") && err.contains("camera frames"), "{err}");
        assert!(check_shared_memory(Path::new("/tmp"), 1, "x").is_ok());
    }

    #[test]
    fn missing_dir_is_an_error_not_a_panic() {
        assert!(check_shared_memory(Path::new("/nonexistent/shm"), 1, "x").is_err());
    }
}
