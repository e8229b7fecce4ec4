//! Every entity path of a cell recording, in one place (docs/recording.md lists them).
//!
//! The 3D scene lives under [`WORLD`] (the cell's world frame, Z up), so the viewer
//! makes one 3D view of it: the camera with its pinhole (its images, crop and
//! candidate pixels are 2D children of it, and the depth image shows as a point
//! cloud), the candidates and the chosen grasp, and each arm under its base pose.
//! Time series (joints, forces, gripper) and logs sit outside it, in their own views.

use cell_contract::{ArmId, FieldChannel};

/// The one timeline: CLOCK_MONOTONIC of each message's header stamp (a run record's
/// append time), relative to the recording's start.
pub const TIMELINE: &str = "time";

pub const WORLD: &str = "world";
/// The camera's pose in the world and its pinhole (intrinsics at the logged size).
pub const CAMERA: &str = "world/camera";
pub const CAMERA_RGB: &str = "world/camera/rgb";
pub const CAMERA_DEPTH: &str = "world/camera/depth";
/// Inference's robot-aware crop on the image.
pub const CAMERA_CROP: &str = "world/camera/crop";
/// The candidates' pixels on the image.
pub const CAMERA_CANDIDATES: &str = "world/camera/candidates";
/// The candidates' grasp points in the world, labelled with rank and confidence.
pub const CANDIDATES: &str = "world/grasp/candidates";
/// Each candidate's approach (gripper z, blue) and closing direction (gripper x, red).
pub const CANDIDATE_AXES: &str = "world/grasp/candidates/axes";
/// The planner's chosen grasp: its pose (with axes).
pub const CHOSEN_GRASP: &str = "world/grasp/chosen";
/// The planner's grasp attempt, as text when its state or detail changes.
pub const GRASP_STATUS: &str = "planner/grasp_status";
/// Step starts and ends, trial starts and outcomes, the chosen or failed grasp.
pub const TRIAL_STEPS: &str = "trial/steps";
/// The stretch as the trial sampled it: gripper distance, and the pull on each arm.
pub const STRETCH_DISTANCE: &str = "trial/stretch/distance_m";
pub const STRETCH_FORCE: &str = "trial/stretch/force_n";

/// The arm's base pose in the world (static, from the cell description).
pub fn arm_base(arm: ArmId) -> String {
    format!("world/arms/{}", arm.name())
}

/// The kinematic chain through the joint frames (FR3 forward kinematics), base frame.
pub fn arm_links(arm: ArmId) -> String {
    format!("world/arms/{}/links", arm.name())
}

/// The FR3 + Franka Hand collision capsules at the measured joints, base frame.
pub fn arm_capsules(arm: ArmId) -> String {
    format!("world/arms/{}/capsules", arm.name())
}

/// The Franka Hand TCP as measured by the torque loop, base frame.
pub fn arm_tcp(arm: ArmId) -> String {
    format!("world/arms/{}/tcp", arm.name())
}

/// Joint angles q1..q7 (radians), one series each.
pub fn arm_joints(arm: ArmId) -> String {
    format!("arms/{}/joints", arm.name())
}

/// The estimated TCP force's magnitude (N) while the arm runs the stretch.
pub fn arm_force(arm: ArmId) -> String {
    format!("arms/{}/force", arm.name())
}

pub fn arm_gripper(arm: ArmId) -> String {
    format!("arms/{}/gripper_width_m", arm.name())
}

/// One dense output channel of the grasp model, as an image.
pub fn field(channel: FieldChannel) -> String {
    format!("inference/fields/{}", field_name(channel))
}

pub fn field_name(channel: FieldChannel) -> &'static str {
    match channel {
        FieldChannel::CenterSin => "center_sin",
        FieldChannel::CenterCos => "center_cos",
        FieldChannel::LogDistance => "log_distance",
        FieldChannel::Segmentation => "segmentation",
        FieldChannel::RollSin => "roll_sin",
        FieldChannel::RollCos => "roll_cos",
        FieldChannel::PitchSin => "pitch_sin",
        FieldChannel::PitchCos => "pitch_cos",
        FieldChannel::YawSin => "yaw_sin",
        FieldChannel::YawCos => "yaw_cos",
        FieldChannel::Localization => "localization",
    }
}
