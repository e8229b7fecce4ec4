//! File names of a sample directory (SPEC §3), in one place so that loading,
//! `missing_files` and `check_dataset` cannot drift apart.

pub const OBSERVATION_START: &str = "observation_start";
pub const OBSERVATION_RESULT: &str = "observation_result";
pub const GRASP: &str = "grasp";

pub const IMAGE_LEFT: &str = "image_left.png";
pub const IMAGE_RIGHT: &str = "image_right.png";
pub const DEPTH_MAP: &str = "depth_map.tiff";
pub const CONFIDENCE_MAP: &str = "confidence_map.tiff";
pub const POINT_CLOUD: &str = "point_cloud.ply";
pub const CAMERA_INTRINSICS: &str = "camera_intrinsics.json";
pub const CAMERA_POSE: &str = "camera_pose_in_world.json";
pub const ARM_LEFT_POSE: &str = "arm_left_pose_in_world.json";
pub const ARM_RIGHT_POSE: &str = "arm_right_pose_in_world.json";
pub const ARM_LEFT_TCP_POSE: &str = "arm_left_tcp_pose_in_world.json";
pub const ARM_RIGHT_TCP_POSE: &str = "arm_right_tcp_pose_in_world.json";
pub const ARM_LEFT_JOINTS: &str = "arm_left_joints.json";
pub const ARM_RIGHT_JOINTS: &str = "arm_right_joints.json";
pub const RIGHT_CAMERA_POSE: &str = "right_camera_pose_in_left_camera.json";
/// Not in the SPEC's list but present in every real sample: a JPEG
/// visualisation of the depth map.
pub const DEPTH_IMAGE_JPG: &str = "depth_image.jpg";

pub const GRASP_POSE: &str = "grasp_pose.json";
pub const GRASP_ANNOTATION: &str = "grasp_annotation.json";
/// The left image with the annotation overlay drawn on it; the only
/// full-resolution colour image in most of the shipped samples.
pub const FRONTAL_GRASP_JPG: &str = "frontal_image_grasp.jpg";
pub const TOPDOWN_GRASP_JPG: &str = "topdown_image_grasp.jpg";

/// Every file SPEC §3 lists for an observation directory.
pub const OBSERVATION_FILES: [&str; 14] = [
    IMAGE_LEFT,
    IMAGE_RIGHT,
    DEPTH_MAP,
    CONFIDENCE_MAP,
    POINT_CLOUD,
    CAMERA_INTRINSICS,
    CAMERA_POSE,
    ARM_LEFT_POSE,
    ARM_RIGHT_POSE,
    ARM_LEFT_TCP_POSE,
    ARM_RIGHT_TCP_POSE,
    ARM_LEFT_JOINTS,
    ARM_RIGHT_JOINTS,
    RIGHT_CAMERA_POSE,
];

/// Every file SPEC §3 lists for `grasp/`.
pub const GRASP_FILES: [&str; 2] = [GRASP_POSE, GRASP_ANNOTATION];

/// `observation_start/*` and `grasp/*` paths relative to the sample
/// directory, sorted.
pub fn standard_files() -> Vec<String> {
    let mut files: Vec<String> = OBSERVATION_FILES
        .iter()
        .map(|f| format!("{OBSERVATION_START}/{f}"))
        .chain(GRASP_FILES.iter().map(|f| format!("{GRASP}/{f}")))
        .collect();
    files.sort();
    files
}
