//! The inference process's parts: the frame step, the heartbeat thread, their shared
//! progress, and the detector as `[inference]` describes it (also used by `cell detect`,
//! so the offline command runs exactly what the process runs).

mod frame_step;
mod heartbeat;
mod progress;

use std::path::Path;

use anyhow::Context;
use cell_config::LoadedConfig;
use grasp_detection::{DepthWindow, DetectorOptions, GraspDetector};
use grasp_inference::{PipelineOptions, Runtime, SessionOptions};

pub use frame_step::FrameStep;
pub use heartbeat::Heartbeat;
pub use progress::Progress;

/// The detector `[inference]` describes (with another dense model when given);
/// every error names the file or key.
pub fn load_detector(loaded: &LoadedConfig, dense_model: Option<&Path>) -> anyhow::Result<GraspDetector> {
    let i = &loaded.config.inference;
    let dense = dense_model.map_or_else(|| loaded.resolve_path(&i.dense_model), Path::to_path_buf);
    let locnet = loaded.resolve_path(&i.locnet_model);
    let runtime = Runtime::load(None)?;
    let options = DetectorOptions {
        pipeline: PipelineOptions {
            session: SessionOptions {
                execution_provider: i.execution_provider.parse().with_context(|| format!("{}: inference.execution_provider", loaded.source))?,
                intra_threads: (i.intra_threads > 0).then_some(i.intra_threads as usize),
            },
            peak_threshold: i.peak_threshold.map(|t| t as f32),
            max_candidates: i.max_candidates as usize,
            image_size: Some((loaded.config.camera.width as usize, loaded.config.camera.height as usize)),
            ..PipelineOptions::default()
        },
        depth_window: DepthWindow::new(i.depth_window_px as usize, [i.depth_range_m[0] as f32, i.depth_range_m[1] as f32]),
    };
    GraspDetector::load(&runtime, &dense, &locnet, &options).with_context(|| format!("loading the grasp model of [inference] in {}", loaded.source))
}
