use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::Pose;

/// `[camera]`: the RGB-D source that feeds `camera/frame`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    pub source: CameraSource,
    /// Frames per second, 0.1..=120.
    pub rate_hz: f64,
    /// Pixels, 16..=4096; frame buffers are sized from width x height.
    pub width: u32,
    /// Pixels, 16..=4096.
    pub height: u32,
    pub replay: ReplayConfig,
    pub intrinsics: Intrinsics,
    pub pose_in_world: Pose,
}

/// Where frames come from; `zed2i` comes with the live driver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CameraSource {
    /// Replays recorded samples from a data set directory.
    Replay,
    /// The simulated cell: renders the simulated cloth (`[sim.scene]`) on the table
    /// and hanging from the right gripper (steps i-ii), then, once the cloth hangs
    /// from the left gripper alone, replays `[camera.replay]` (step iii on real
    /// images, as the ICRA 2024 samples begin there).
    Sim,
}

/// `[camera.replay]`: settings of the replay source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReplayConfig {
    /// Data set directory; relative paths are relative to the config file's directory
    /// (use [`crate::LoadedConfig::resolve_path`]). Non-empty; its existence is checked by
    /// the camera process, not by the loader.
    pub dir: PathBuf,
    /// Start again at the first sample after the last one (TOML key `loop`).
    #[serde(rename = "loop")]
    pub looping: bool,
    /// Memory budget for decoded frames, MiB, 0..=16384.
    pub cache_mb: u32,
    /// Metres, 0.2..=10: synthetic depth plane for a sample that has neither a depth
    /// map nor a grasp annotation.
    pub fallback_depth_m: f64,
}

/// `[camera.intrinsics]`: pinhole intrinsics in pixels, used by live sources
/// (replay uses each sample's own).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Intrinsics {
    /// > 0.
    pub fx: f64,
    /// > 0.
    pub fy: f64,
    /// In 0..width.
    pub cx: f64,
    /// In 0..height.
    pub cy: f64,
}
