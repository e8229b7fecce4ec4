use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::DatasetError;
use crate::intrinsics::{read_intrinsics_json, CameraIntrinsics};
use crate::json::JsonDoc;
use crate::layout;
use crate::pose::{read_pose_json, Pose};

/// The geometry of one `observation_start/` or `observation_result/`
/// directory. Images are not read here; see `image_load` and `depth`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Observation {
    pub dir: PathBuf,
    pub intrinsics: CameraIntrinsics,
    pub camera_pose_in_world: Pose,
    pub arm_left_pose_in_world: Pose,
    pub arm_right_pose_in_world: Pose,
    pub arm_left_tcp_pose_in_world: Pose,
    pub arm_right_tcp_pose_in_world: Pose,
    /// `None` when the joints file is absent; a present but broken file is
    /// an error.
    pub arm_left_joints: Option<Vec<f64>>,
    pub arm_right_joints: Option<Vec<f64>>,
}

impl Observation {
    pub fn intrinsics_path(&self) -> PathBuf {
        self.dir.join(layout::CAMERA_INTRINSICS)
    }
}

pub fn load_observation(dir: &Path) -> Result<Observation, DatasetError> {
    if !dir.is_dir() {
        return Err(DatasetError::MissingFile {
            path: dir.to_path_buf(),
            what: "expected an observation directory".to_owned(),
        });
    }
    Ok(Observation {
        dir: dir.to_path_buf(),
        intrinsics: read_intrinsics_json(&dir.join(layout::CAMERA_INTRINSICS))?,
        camera_pose_in_world: read_pose_json(&dir.join(layout::CAMERA_POSE))?,
        arm_left_pose_in_world: read_pose_json(&dir.join(layout::ARM_LEFT_POSE))?,
        arm_right_pose_in_world: read_pose_json(&dir.join(layout::ARM_RIGHT_POSE))?,
        arm_left_tcp_pose_in_world: read_pose_json(&dir.join(layout::ARM_LEFT_TCP_POSE))?,
        arm_right_tcp_pose_in_world: read_pose_json(&dir.join(layout::ARM_RIGHT_TCP_POSE))?,
        arm_left_joints: read_joints_if_present(&dir.join(layout::ARM_LEFT_JOINTS))?,
        arm_right_joints: read_joints_if_present(&dir.join(layout::ARM_RIGHT_JOINTS))?,
    })
}

/// Reads `{"values": [...]}`.
pub fn read_joints_json(path: &Path) -> Result<Vec<f64>, DatasetError> {
    let doc = JsonDoc::read(path, "a joints JSON")?;
    doc.number_array("values", None)?
        .ok_or_else(|| DatasetError::MissingField {
            path: path.to_path_buf(),
            field: "values".to_owned(),
            expected: "a non-empty array of finite numbers".to_owned(),
        })
}

fn read_joints_if_present(path: &Path) -> Result<Option<Vec<f64>>, DatasetError> {
    if path.exists() {
        read_joints_json(path).map(Some)
    } else {
        Ok(None)
    }
}
