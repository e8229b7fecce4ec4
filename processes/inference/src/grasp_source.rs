//! What finds the grasps, as `inference.policy` says: the grasp model (CeDiRNet-6DoF,
//! or the paper's 3-DoF baseline on its output) or the model-free point-cloud
//! heuristic. Both give world-frame candidates; only the model has dense fields.

use std::path::Path;

use anyhow::Context;
use cell_config::{GraspPolicy, LoadedConfig, PointCloudApproach};
use grasp_detection::{Approach, CameraFrame, DepthWindow, DetectorOptions, GraspDetector, NoPointCloudGrasp, PointCloudGrasp, PointCloudOptions, WorldCandidate};
use grasp_inference::{CropRect, PipelineOptions, Runtime, SessionOptions};

// One per process, made once: the size difference between the variants costs nothing.
#[allow(clippy::large_enum_variant)]
pub enum GraspSource {
    Model(GraspDetector),
    PointCloud(PointCloudGrasp),
}

/// One frame's candidates and crop, whichever source found them.
pub struct Found<'a> {
    pub crop: CropRect,
    pub candidates: &'a [WorldCandidate],
    /// Candidates the source dropped (a model's peaks without depth or pose).
    pub dropped: usize,
    pub total_ms: f64,
    /// Why the point-cloud policy found nothing in this frame (its list goes out
    /// empty, so the planner fails the attempt at once instead of waiting).
    pub nothing_because: Option<NoPointCloudGrasp>,
}

impl GraspSource {
    /// The source `[inference]` describes; every error names the file or key.
    pub fn load(loaded: &LoadedConfig) -> anyhow::Result<GraspSource> {
        let config = &loaded.config;
        Ok(match config.inference.policy {
            GraspPolicy::PointCloudHeuristic => {
                let (p, cloth) = (&config.inference.point_cloud, &config.world.cloth);
                let options = PointCloudOptions {
                    pixel_stride: p.pixel_stride as usize,
                    depth_range_m: [cloth.depth_range_m[0] as f32, cloth.depth_range_m[1] as f32],
                    region_min_m: cloth.region_min_m,
                    region_max_m: cloth.region_max_m,
                    neighbourhood_m: p.neighbourhood_m,
                    edge_variation: p.edge_variation,
                    lowest_band_m: p.lowest_band_m,
                    min_separation_m: p.min_separation_m,
                    approach: match p.approach {
                        PointCloudApproach::HorizontalNormal => Approach::HorizontalNormal,
                        PointCloudApproach::NeighbourhoodMean => Approach::NeighbourhoodMean,
                    },
                    max_candidates: config.inference.max_candidates as usize,
                };
                GraspSource::PointCloud(PointCloudGrasp::new(options, config.camera.width as usize, config.camera.height as usize))
            }
            GraspPolicy::Cedirnet6dof | GraspPolicy::Cedirnet3dofBaseline => GraspSource::Model(load_detector(loaded, None)?),
        })
    }

    pub fn detect(&mut self, frame: &CameraFrame<'_>) -> anyhow::Result<Found<'_>> {
        Ok(match self {
            GraspSource::Model(detector) => {
                let d = detector.detect(frame)?;
                Found { crop: d.crop, candidates: d.candidates, dropped: d.dropped.len(), total_ms: d.timings.total().as_secs_f64() * 1e3, nothing_because: None }
            }
            GraspSource::PointCloud(policy) => {
                let (crop, start) = (frame.crop(), std::time::Instant::now());
                match policy.detect_in(frame, crop) {
                    Ok(d) => Found { crop, candidates: d.candidates, dropped: 0, total_ms: d.elapsed.as_secs_f64() * 1e3, nothing_because: None },
                    Err(reason) => Found { crop, candidates: &[], dropped: 0, total_ms: start.elapsed().as_secs_f64() * 1e3, nothing_because: Some(reason) },
                }
            }
        })
    }
}

/// The grasp model `[inference]` describes (with another dense model when given),
/// with the 3-DoF baseline applied when `inference.policy` asks for it; every error
/// names the file or key.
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
        yaw_only: i.policy == GraspPolicy::Cedirnet3dofBaseline,
    };
    GraspDetector::load(&runtime, &dense, &locnet, &options).with_context(|| format!("loading the grasp model of [inference] in {}", loaded.source))
}
