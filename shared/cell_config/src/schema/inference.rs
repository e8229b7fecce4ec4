use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// `[inference]`: the grasp model the inference process runs on each frame it takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InferenceConfig {
    /// Dense CeDiRNet ONNX file (its model card beside it); relative to the config
    /// file's directory. Checked against its card by the inference process at start.
    pub dense_model: PathBuf,
    /// LocNet ONNX file (its card beside it).
    pub locnet_model: PathBuf,
    /// `cpu`, `cuda[:N]` or `tensorrt[:N]`.
    pub execution_provider: String,
    /// Threads ONNX Runtime uses within one operator, 0..=64; 0 = one per core.
    pub intra_threads: u32,
    /// Peak threshold on LocNet's heat, 0..=10; absent: the LocNet card's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_threshold: Option<f64>,
    /// Candidates published per frame, 1..=64.
    pub max_candidates: u32,
    /// Side of the square window whose valid depths' median is a candidate's depth,
    /// pixels, odd, 1..=31.
    pub depth_window_px: u32,
    /// Valid depths, metres, 0.05..=20, increasing.
    pub depth_range_m: [f64; 2],
    /// One frame taking longer than this stops the process's heartbeats, so the
    /// supervisor restarts a hung model, milliseconds, 100..=600000.
    pub frame_timeout_ms: u64,
}
