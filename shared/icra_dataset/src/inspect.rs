use std::path::Path;

use serde::Serialize;

use crate::error::DatasetError;
use crate::pose::Pose;
use crate::crop::observation_crop;
use crate::sample::load_sample;

/// What `cell dataset inspect <dir> --json` prints for one sample.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InspectReport {
    pub sample: String,
    /// [width, height] from the intrinsics; no image is decoded.
    pub image_size: [u32; 2],
    pub grasp_pixel: Option<[f64; 2]>,
    pub grasp_pose_camera: Option<CameraPoseReport>,
    /// The robot-aware crop of the grasp model's input, [x0, y0, x1, y1) pixels.
    pub crop: [u32; 4],
    pub missing_files: Vec<String>,
}

/// A pose in the left camera frame (metres; roll, pitch, yaw in radians,
/// extrinsic XYZ like the dataset).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CameraPoseReport {
    pub position: [f64; 3],
    pub euler_xyz: [f64; 3],
}

impl From<Pose> for CameraPoseReport {
    fn from(p: Pose) -> Self {
        CameraPoseReport {
            position: p.position,
            euler_xyz: p.euler_xyz,
        }
    }
}

pub fn inspect(dir: &Path) -> Result<InspectReport, DatasetError> {
    let sample = load_sample(dir)?;
    let k = &sample.observation_start.intrinsics;
    Ok(InspectReport {
        sample: sample.name.clone(),
        image_size: [k.width, k.height],
        grasp_pixel: sample.grasp_pixel(),
        grasp_pose_camera: sample.grasp_pose_in_camera().map(CameraPoseReport::from),
        crop: observation_crop(&sample.observation_start).as_array(),
        missing_files: sample.missing_files(),
    })
}
