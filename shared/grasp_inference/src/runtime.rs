//! The loaded ONNX Runtime: the shared library (once per process: `ort` keeps it in a
//! global and cannot unload or swap it) and the environment the sessions share.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use ort::environment::Environment;

use crate::error::InferenceError;
use crate::library::{find_onnxruntime, FoundLibrary};

/// The library this process loaded and the environment built on it.
static LOADED: Mutex<Option<(PathBuf, Environment)>> = Mutex::new(None);
/// Build information of the loaded library, for the start-up log.
static BUILD_INFO: OnceLock<String> = OnceLock::new();

/// A handle on the process's ONNX Runtime; cheap to clone.
#[derive(Clone)]
pub struct Runtime {
    library: PathBuf,
    origin: String,
    environment: Environment,
}

impl std::fmt::Debug for Runtime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Runtime").field("library", &self.library).field("origin", &self.origin).finish()
    }
}

impl Runtime {
    /// Finds the library (see [`crate::library`]) and loads it. `library`: an explicit
    /// path, which then must exist.
    pub fn load(library: Option<&Path>) -> Result<Runtime, InferenceError> {
        Runtime::from_found(find_onnxruntime(library)?)
    }

    /// Loads a library found by [`crate::find_onnxruntime`] or [`crate::library::find_with`].
    pub fn from_found(found: FoundLibrary) -> Result<Runtime, InferenceError> {
        let requested = std::fs::canonicalize(&found.path).map_err(|e| InferenceError::io(&found.path, e))?;
        let mut loaded = LOADED.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((path, environment)) = loaded.as_ref() {
            if *path != requested {
                return Err(InferenceError::LibraryConflict { loaded: path.clone(), requested });
            }
            return Ok(Runtime { library: path.clone(), origin: found.origin, environment: environment.clone() });
        }
        let builder = ort::init_from(&requested)
            .map_err(|e| InferenceError::LibraryLoad { path: requested.clone(), message: e.to_string() })?;
        let environment = builder
            .with_name("grasp_inference")
            .build()
            .map_err(|e| InferenceError::LibraryLoad { path: requested.clone(), message: e.to_string() })?;
        let info = BUILD_INFO.get_or_init(|| ort::info().to_string());
        tracing::info!(library = %requested.display(), origin = %found.origin, build = %info, "ONNX Runtime loaded");
        *loaded = Some((requested.clone(), environment.clone()));
        Ok(Runtime { library: requested, origin: found.origin, environment })
    }

    /// The library file (canonical path).
    pub fn library(&self) -> &Path {
        &self.library
    }

    /// How the library was found (argument, `ORT_DYLIB_PATH`, which environment).
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// ONNX Runtime's build string (version, commit).
    pub fn build_info(&self) -> &str {
        BUILD_INFO.get().map(String::as_str).unwrap_or("")
    }

    pub(crate) fn environment(&self) -> &Environment {
        &self.environment
    }
}
