//! The whole detection of one frame: crop, model, depth, poses in the camera and
//! the world. Buffers are allocated at load; a frame allocates only what the grasp
//! model's ONNX Runtime calls do (see `grasp_inference`).

use std::path::Path;
use std::time::{Duration, Instant};

use grasp_inference::{CropRect, DepthChannel, GraspPipeline, InferenceError, PipelineOptions, RgbImage, Runtime, StageTimings, Variant};
use nalgebra::Isometry3;

use crate::camera_frame::CameraFrame;
use crate::depth_encoding::encode_depth;
use crate::depth_lookup::{DepthWindow, NoDepth};
use crate::grasp_pose::{back_project, camera_from_grasp, level_approach};

/// How the detector is built.
#[derive(Clone, Debug)]
pub struct DetectorOptions {
    pub pipeline: PipelineOptions,
    pub depth_window: DepthWindow,
    /// The paper's 3-DoF baseline on any model: only the in-image yaw is used
    /// (roll = pitch = 0) and the approach is levelled, as for a 3-DoF model.
    pub yaw_only: bool,
}

impl Default for DetectorOptions {
    fn default() -> Self {
        DetectorOptions { pipeline: PipelineOptions::default(), depth_window: DepthWindow::new(5, [0.2, 5.0]), yaw_only: false }
    }
}

/// A grasp candidate located in space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldCandidate {
    /// What the model said: pixel, confidence, camera-frame angles.
    pub image: grasp_inference::GraspCandidate,
    /// Depth at the pixel (median of the window), metres.
    pub depth_m: f64,
    /// False when the frame's depth is a synthetic plane.
    pub depth_measured: bool,
    /// Gripper z = approach, x = closing direction; the point on the cloth surface
    /// (the planner moves it `planner.grasp_depth_m` deeper before planning).
    pub camera_from_grasp: Isometry3<f64>,
    pub world_from_grasp: Isometry3<f64>,
}

/// Why a peak of the heat map gave no candidate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DropReason {
    /// The model's orientation at the peak was NaN.
    Model(grasp_inference::DropReason),
    NoDepth(NoDepth),
    /// A 3-DoF grasp whose approach has no horizontal direction.
    NoLevelApproach,
}

impl std::fmt::Display for DropReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DropReason::Model(r) => r.fmt(f),
            DropReason::NoDepth(r) => r.fmt(f),
            DropReason::NoLevelApproach => f.write_str("3-DoF grasp along the vertical: no approach parallel to the table"),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DroppedGrasp {
    /// Full-image pixel, when the model got that far.
    pub pixel: Option<[f64; 2]>,
    pub confidence: f32,
    pub reason: DropReason,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DetectionTimings {
    /// Preprocessing, dense model, LocNet, peaks and decoding.
    pub model: StageTimings,
    /// Depth lookup and poses.
    pub poses: Duration,
}

impl DetectionTimings {
    pub fn total(&self) -> Duration {
        self.model.total() + self.poses
    }
}

/// One frame's result; borrows the detector until the next frame.
#[derive(Clone, Copy, Debug)]
pub struct Detection<'a> {
    pub crop: CropRect,
    /// Best first.
    pub candidates: &'a [WorldCandidate],
    pub dropped: &'a [DroppedGrasp],
    pub peaks_total: usize,
    pub variant: Variant,
    pub depth_measured: bool,
    pub timings: DetectionTimings,
}

pub struct GraspDetector {
    pipeline: GraspPipeline,
    depth_window: DepthWindow,
    yaw_only: bool,
    candidates: Vec<WorldCandidate>,
    dropped: Vec<DroppedGrasp>,
    /// The RGB-D model's depth channel at image size (empty for an RGB model).
    depth_channel: Vec<f32>,
}

impl GraspDetector {
    pub fn load(runtime: &Runtime, dense: &Path, locnet: &Path, options: &DetectorOptions) -> Result<GraspDetector, InferenceError> {
        let pipeline = GraspPipeline::load(runtime, dense, locnet, &options.pipeline)?;
        let n = options.pipeline.max_candidates;
        let depth_channel = match options.pipeline.image_size {
            Some((w, h)) if pipeline.needs_depth() => vec![0.0; w * h],
            _ => Vec::new(),
        };
        Ok(GraspDetector {
            depth_channel,
            pipeline,
            depth_window: options.depth_window,
            yaw_only: options.yaw_only,
            candidates: Vec::with_capacity(n),
            // The model's own drops (up to 2n) and the depth drops (up to n).
            dropped: Vec::with_capacity(3 * n),
        })
    }

    pub fn pipeline(&self) -> &GraspPipeline {
        &self.pipeline
    }

    pub fn depth_window(&self) -> DepthWindow {
        self.depth_window
    }

    /// Detects the grasps of `frame` inside its robot-aware crop.
    pub fn detect(&mut self, frame: &CameraFrame<'_>) -> Result<Detection<'_>, InferenceError> {
        let crop = frame.crop();
        self.detect_in(frame, crop)
    }

    /// Detects the grasps of `frame` inside `crop`.
    pub fn detect_in(&mut self, frame: &CameraFrame<'_>, crop: CropRect) -> Result<Detection<'_>, InferenceError> {
        if frame.depth.len() != frame.width * frame.height {
            return Err(InferenceError::argument(
                "depth image",
                format!("{} values ({}x{}, aligned to the RGB image)", frame.width * frame.height, frame.width, frame.height),
                frame.depth.len().to_string(),
            ));
        }
        let image = RgbImage::new(frame.width, frame.height, frame.rgb)?;
        let found = if self.pipeline.needs_depth() {
            crop.check(frame.width, frame.height)?;
            // Sized at load for the camera; another image size costs one allocation.
            self.depth_channel.resize(frame.width * frame.height, 0.0);
            encode_depth(frame.depth, frame.width, crop, &frame.intrinsics, &frame.world_from_camera, &frame.left_tcp, &mut self.depth_channel);
            let channel = DepthChannel::new(frame.width, frame.height, &self.depth_channel)?;
            self.pipeline.run_with_depth(&image, Some(&channel), crop)?
        } else {
            self.pipeline.run(&image, crop)?
        };
        let t = Instant::now();
        self.candidates.clear();
        self.dropped.clear();
        for d in found.dropped {
            push_bounded(&mut self.dropped, DroppedGrasp { pixel: None, confidence: d.confidence, reason: DropReason::Model(d.reason) });
        }
        for c in found.candidates {
            let depth = match self.depth_window.depth_at(frame.depth, frame.width, frame.height, c.pixel) {
                Ok(d) => d as f64,
                Err(reason) => {
                    push_bounded(&mut self.dropped, DroppedGrasp { pixel: Some(c.pixel), confidence: c.confidence, reason: DropReason::NoDepth(reason) });
                    continue;
                }
            };
            let point = back_project(&frame.intrinsics, c.pixel, depth);
            let yaw_only = c.yaw_only || self.yaw_only;
            let euler = if yaw_only { [0.0, 0.0, c.euler[2]] } else { c.euler };
            let mut in_camera = camera_from_grasp(point, euler);
            let mut in_world = frame.world_from_camera * in_camera;
            if yaw_only {
                let Some(level) = level_approach(&in_world) else {
                    push_bounded(&mut self.dropped, DroppedGrasp { pixel: Some(c.pixel), confidence: c.confidence, reason: DropReason::NoLevelApproach });
                    continue;
                };
                in_world = level;
                in_camera = frame.world_from_camera.inverse() * level;
            }
            self.candidates.push(WorldCandidate {
                image: *c,
                depth_m: depth,
                depth_measured: frame.depth_measured,
                camera_from_grasp: in_camera,
                world_from_grasp: in_world,
            });
        }
        let (peaks_total, variant, model) = (found.peaks_total, found.variant, found.timings);
        if let Some(first) = self.dropped.iter().find(|d| matches!(d.reason, DropReason::NoDepth(_) | DropReason::NoLevelApproach)) {
            // Per frame, and common on frames of the table or with holes in the depth: the
            // drops travel with the detection (`cell detect`, the planner's record).
            tracing::debug!(dropped = self.dropped.len(), first = %first.reason, "grasp candidates without a pose");
        }
        Ok(Detection {
            crop,
            candidates: &self.candidates,
            dropped: &self.dropped,
            peaks_total,
            variant,
            depth_measured: frame.depth_measured,
            timings: DetectionTimings { model, poses: t.elapsed() },
        })
    }
}

/// Pushes while capacity lasts: the drop list never reallocates in the frame loop.
fn push_bounded(list: &mut Vec<DroppedGrasp>, item: DroppedGrasp) {
    if list.len() < list.capacity() {
        list.push(item);
    }
}
