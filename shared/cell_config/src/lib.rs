//! `cell_config`: the typed, validated description of the cell (`rt_config/cell.toml`).
//!
//! Loading runs two stages and reports every problem it finds, each with the file,
//! the line and the key path:
//!
//! 1. structure (the `deserialize` module): TOML syntax, unknown keys, missing keys and
//!    wrong types, through serde with `deny_unknown_fields`;
//! 2. semantics ([`validate()`]): ranges, units and cross-field rules (heartbeat timeout
//!    vs. period, FR3 joint limits, arm base distance, the process graph).
//!
//! ```text
//! rt_config/cell.toml:14: camera.rate_hz = 500: expected 0.1..=120 (frames per second)
//! rt_config/cell.toml:7: unknown key `camera.rat_hz`; expected one of: `source`, ...
//! ```
//!
//! ```
//! let loaded = cell_config::load_embedded_default().unwrap();
//! assert_eq!(loaded.config.processes[0].name, "camera");
//! let replay_dir = loaded.resolve_path(&loaded.config.camera.replay.dir);
//! assert!(replay_dir.is_absolute() || replay_dir.starts_with(&loaded.base_dir));
//! ```

mod deserialize;
mod error;
mod fr3;
mod messages;
mod schema;
mod services;
mod span_locator;
pub mod validate;

use std::path::{Path, PathBuf};

pub use error::{ConfigError, ConfigErrors, ErrorKind};
pub use fr3::{fr3_within_limits, FR3_Q_LOWER, FR3_Q_UPPER};
pub use schema::{
    ArmBackend, ArmConfig, ArmsConfig, CameraConfig, CameraSource, CellConfig, CellSection,
    ClothConfig, SceneConfig, PickConfig, FrameQos, HealthQos, HoldingConfig, InferenceConfig, GraspPolicy, PointCloudApproach, PointCloudPolicyConfig, Intrinsics, Pose, ProcessConfig, QosConfig,
    RealtimeConfig, ReplayConfig, SimConfig, StretchConfig, SupervisorConfig, TorqueLoopConfig,
    BoxObstacle, ClothObstacleConfig, PlannerConfig, TableTop, TrialConfig, WorldConfig, TABLE_BOX,
};
pub use services::{is_known_service, FRAME_SERVICE, HEALTH_SERVICE, KNOWN_SERVICES};
pub use validate::{validate, Violation, EXTERNAL_INPUT_SERVICES, SUPERVISOR_SERVICES};

/// The default cell description, compiled in.
pub const EMBEDDED_DEFAULT: &str = include_str!("../../../rt_config/cell.toml");

/// Source name used for [`EMBEDDED_DEFAULT`].
pub const EMBEDDED_SOURCE_NAME: &str = "<embedded rt_config/cell.toml>";

/// Directory that relative paths of the embedded default resolve against.
pub const EMBEDDED_BASE_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../rt_config");

/// A validated cell description and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedConfig {
    pub config: CellConfig,
    /// The file path as given, or `<embedded rt_config/cell.toml>`.
    pub source: String,
    /// Directory that relative paths inside the file resolve against.
    pub base_dir: PathBuf,
}

impl LoadedConfig {
    /// An absolute path stays as it is; a relative one is joined to [`Self::base_dir`].
    pub fn resolve_path(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.base_dir.join(p)
        }
    }
}

/// Reads, parses and validates a cell description file. Relative paths inside it
/// resolve against the file's directory (made absolute against the current directory).
pub fn load_file(path: &Path) -> Result<LoadedConfig, ConfigErrors> {
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        ConfigErrors::single(ConfigError {
            file: source.clone(),
            line: None,
            key: String::new(),
            message: format!("cannot read the cell description: {e}"),
            kind: ErrorKind::Io,
        })
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let base_dir = std::path::absolute(&dir).unwrap_or(dir);
    parse_str(&text, &source, &base_dir)
}

/// Parses and validates the compiled-in default [`EMBEDDED_DEFAULT`].
pub fn load_embedded_default() -> Result<LoadedConfig, ConfigErrors> {
    parse_str(
        EMBEDDED_DEFAULT,
        EMBEDDED_SOURCE_NAME,
        Path::new(EMBEDDED_BASE_DIR),
    )
}

/// Parses and validates a cell description held in memory. `source_name` is used in
/// error messages; `base_dir` is what relative paths resolve against.
pub fn parse_str(
    text: &str,
    source_name: &str,
    base_dir: &Path,
) -> Result<LoadedConfig, ConfigErrors> {
    let structural = deserialize::deserialize(text, source_name);
    let mut errors = structural.errors;

    let config = match structural.config {
        Some(config) if !structural.patched => {
            let violations = validate::validate(&config);
            if !violations.is_empty() {
                // The text that deserialized is the original one or has only blanked
                // statements, so the original text locates every key.
                let sm = span_locator::SourceMap::parse(text).ok();
                errors.extend(violations.into_iter().map(|v| ConfigError {
                    file: source_name.to_string(),
                    line: sm.as_ref().and_then(|sm| sm.line_of_path(&v.key)),
                    key: v.key,
                    message: v.message,
                    kind: ErrorKind::Invalid,
                }));
            }
            Some(config)
        }
        other => other,
    };

    match config {
        Some(config) if errors.is_empty() => {
            tracing::debug!(source = source_name, cell = %config.cell.name, "cell description loaded");
            Ok(LoadedConfig {
                config,
                source: source_name.to_string(),
                base_dir: base_dir.to_path_buf(),
            })
        }
        _ => {
            errors.sort_by_key(|e| e.line.unwrap_or(0));
            Err(ConfigErrors::new(errors))
        }
    }
}
