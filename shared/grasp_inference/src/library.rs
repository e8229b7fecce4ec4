//! Where the ONNX Runtime shared library comes from. The `ort` crate's own binary
//! download does not work here (SPEC §7); the project's Python environment
//! (`training/run`) installs the PyPI `onnxruntime` wheel, which ships
//! `onnxruntime/capi/libonnxruntime.so.1.*`, and the cell loads that one.
//!
//! Order: an explicit path, `ORT_DYLIB_PATH`, the environment `CELL_PYTHON_ENV` names
//! (the override `training/run` honours), then every environment under
//! `~/.cache/cloth-cell/python-*` (complete ones first, newest first). This module
//! never runs `training/run` itself: on a machine without the environment that would
//! start a 6 GB install from inside a process start; the error says to run it instead.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use crate::error::InferenceError;

/// The variable `ort` itself reads; honoured here first after an explicit path.
pub const ORT_DYLIB_PATH: &str = "ORT_DYLIB_PATH";
/// The Python environment override of `training/run`.
pub const CELL_PYTHON_ENV: &str = "CELL_PYTHON_ENV";

/// A library found on disk and how it was found (for the start-up log).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FoundLibrary {
    pub path: PathBuf,
    pub origin: String,
}

/// Finds the ONNX Runtime library from the process environment (see the module doc).
pub fn find_onnxruntime(explicit: Option<&Path>) -> Result<FoundLibrary, InferenceError> {
    find_with(
        explicit,
        std::env::var_os(ORT_DYLIB_PATH),
        std::env::var_os(CELL_PYTHON_ENV),
        std::env::var_os("HOME").map(PathBuf::from),
    )
}

/// [`find_onnxruntime`] with the environment passed in, so tests need not change the
/// process's variables (which other test threads read).
pub fn find_with(
    explicit: Option<&Path>,
    ort_dylib_path: Option<OsString>,
    cell_python_env: Option<OsString>,
    home: Option<PathBuf>,
) -> Result<FoundLibrary, InferenceError> {
    // A path someone gave on purpose must exist: falling through to another library
    // would hide their mistake.
    if let Some(path) = explicit {
        return existing(path, "the explicit library path");
    }
    if let Some(path) = ort_dylib_path.filter(|p| !p.is_empty()) {
        return existing(Path::new(&path), ORT_DYLIB_PATH);
    }
    let mut searched = Vec::new();
    if let Some(env) = cell_python_env.filter(|p| !p.is_empty()) {
        let env = PathBuf::from(env);
        if let Some(path) = library_in_environment(&env) {
            return Ok(FoundLibrary { path, origin: format!("{CELL_PYTHON_ENV}={}", env.display()) });
        }
        searched.push(format!("{CELL_PYTHON_ENV}={}", env.display()));
    }
    match home {
        Some(home) => {
            let cache = home.join(".cache/cloth-cell");
            for env in environments(&cache) {
                if let Some(path) = library_in_environment(&env) {
                    return Ok(FoundLibrary { path, origin: format!("the Python environment {}", env.display()) });
                }
            }
            searched.push(format!("{}/python-*/lib/python3*/site-packages/onnxruntime/capi/", cache.display()));
        }
        None => searched.push("~/.cache/cloth-cell (HOME is not set)".to_string()),
    }
    searched.insert(0, format!("{ORT_DYLIB_PATH} (not set)"));
    Err(InferenceError::LibraryNotFound { searched: searched.join(", ") })
}

fn existing(path: &Path, origin: &str) -> Result<FoundLibrary, InferenceError> {
    if path.is_file() {
        Ok(FoundLibrary { path: path.to_path_buf(), origin: origin.to_string() })
    } else {
        Err(InferenceError::LibraryMissing { path: path.to_path_buf(), origin: origin.to_string() })
    }
}

/// `python-*` environments under `cache`: complete ones (`training/run` writes
/// `.complete` last) before half-installed ones, newest first within each.
fn environments(cache: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(cache) else { return Vec::new() };
    let mut found: Vec<(bool, SystemTime, PathBuf)> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir() && p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("python-")))
        .map(|p| {
            let complete = p.join(".complete").is_file();
            let modified = std::fs::metadata(&p).and_then(|m| m.modified()).unwrap_or(SystemTime::UNIX_EPOCH);
            (complete, modified, p)
        })
        .collect();
    found.sort_by(|a, b| b.0.cmp(&a.0).then(b.1.cmp(&a.1)));
    found.into_iter().map(|(_, _, p)| p).collect()
}

/// `ENV/lib/python3*/site-packages/onnxruntime/capi/libonnxruntime.so*` (the highest
/// version when there are several; never `libonnxruntime_providers_*.so`).
pub fn library_in_environment(env: &Path) -> Option<PathBuf> {
    let lib = env.join("lib");
    let mut candidates = Vec::new();
    for python in std::fs::read_dir(&lib).ok()?.flatten() {
        let is_python3 = python.file_name().to_str().is_some_and(|n| n.starts_with("python3"));
        if !is_python3 {
            continue;
        }
        let capi = python.path().join("site-packages/onnxruntime/capi");
        let Ok(files) = std::fs::read_dir(&capi) else { continue };
        for file in files.flatten() {
            let name = file.file_name();
            let Some(name) = name.to_str() else { continue };
            if name.starts_with("libonnxruntime.so") && file.path().is_file() {
                candidates.push((version_of(name), file.path()));
            }
        }
    }
    candidates.sort();
    candidates.pop().map(|(_, p)| p)
}

/// `libonnxruntime.so.1.32.0` -> [1, 32, 0]; unversioned names sort first.
fn version_of(name: &str) -> Vec<u32> {
    name.trim_start_matches("libonnxruntime.so").split('.').filter_map(|p| p.parse().ok()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fake_env(root: &Path, name: &str, files: &[&str], complete: bool) -> PathBuf {
        let env = root.join(name);
        let capi = env.join("lib/python3.11/site-packages/onnxruntime/capi");
        std::fs::create_dir_all(&capi).unwrap();
        for f in files {
            std::fs::write(capi.join(f), b"").unwrap();
        }
        if complete {
            std::fs::write(env.join(".complete"), b"").unwrap();
        }
        env
    }

    #[test]
    fn the_versioned_library_is_taken_never_the_providers_library() {
        let dir = tempfile::tempdir().unwrap();
        let env = fake_env(dir.path(), "python-a", &["libonnxruntime_providers_shared.so", "libonnxruntime.so.1.31.0", "libonnxruntime.so.1.32.0"], true);
        let path = library_in_environment(&env).unwrap();
        assert!(path.ends_with("libonnxruntime.so.1.32.0"), "{}", path.display());
    }

    #[test]
    fn an_explicit_path_or_ort_dylib_path_must_exist() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("nowhere/libonnxruntime.so");
        let err = find_with(Some(&missing), None, None, Some(dir.path().into())).unwrap_err().to_string();
        assert!(err.contains("nowhere/libonnxruntime.so") && err.contains("explicit") && err.contains("training/run env-path"), "{err}");
        let err = find_with(None, Some(missing.clone().into()), None, None).unwrap_err().to_string();
        assert!(err.contains("ORT_DYLIB_PATH") && err.contains("does not exist"), "{err}");
    }

    #[test]
    fn the_cache_is_searched_complete_environments_first() {
        let home = tempfile::tempdir().unwrap();
        let cache = home.path().join(".cache/cloth-cell");
        fake_env(&cache, "python-half", &["libonnxruntime.so.1.32.0"], false);
        let complete = fake_env(&cache, "python-done", &["libonnxruntime.so.1.32.0"], true);
        let found = find_with(None, None, None, Some(home.path().into())).unwrap();
        assert!(found.path.starts_with(&complete), "{found:?}");
        assert!(found.origin.contains("python-done"));
    }

    #[test]
    fn cell_python_env_comes_before_the_cache() {
        let home = tempfile::tempdir().unwrap();
        fake_env(&home.path().join(".cache/cloth-cell"), "python-x", &["libonnxruntime.so.1.32.0"], true);
        let other = fake_env(home.path(), "elsewhere", &["libonnxruntime.so.1.32.0"], true);
        let found = find_with(None, None, Some(other.clone().into()), Some(home.path().into())).unwrap();
        assert!(found.path.starts_with(&other));
    }

    #[test]
    fn nothing_found_says_how_to_fix_it() {
        let home = tempfile::tempdir().unwrap();
        let err = find_with(None, None, None, Some(home.path().into())).unwrap_err().to_string();
        assert!(err.contains("training/run env-path") && err.contains("ORT_DYLIB_PATH") && err.contains(".cache/cloth-cell"), "{err}");
    }
}
