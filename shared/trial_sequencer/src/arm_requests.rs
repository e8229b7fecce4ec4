//! What steps i-ii ask the trial's runner for besides grippers: a grasp found in
//! the newest camera frame, and a motion of one arm. The runner answers with the
//! request's id, so an answer to an earlier request never counts for a later one.

use cell_contract::ArmId;
use nalgebra::Isometry3;

/// What to look for in a camera frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LocateTarget {
    /// Step i: the cloth's highest point on the table, grasped from above.
    TableHighest,
    /// Step ii: the lowest point of the cloth hanging from the right gripper, grasped by the left arm.
    HangingLowest,
}

impl LocateTarget {
    pub fn name(self) -> &'static str {
        match self {
            LocateTarget::TableHighest => "table_highest",
            LocateTarget::HangingLowest => "hanging_lowest",
        }
    }
}

/// A grasp the runner found.
#[derive(Debug, Clone, PartialEq)]
pub struct LocatedGrasp {
    pub frame_sequence: u64,
    /// The cloth surface point, in the grasp convention of `cell_contract::GraspCandidate`
    /// (z the approach, x the closing direction).
    pub world_from_grasp: Isometry3<f64>,
    /// How it was found, for the record (points, height, ...).
    pub detail: String,
}

/// The runner's answer to [`crate::Action::Locate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Located {
    pub request: u64,
    pub result: Result<LocatedGrasp, String>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum MoveGoal {
    /// The arm's TCP at this grasp (plus the planner's grasp depth), through its straight approach.
    Grasp(Isometry3<f64>),
    /// A joint configuration.
    Joints([f64; 7]),
}

#[derive(Debug, Clone, PartialEq)]
pub enum MotionState {
    Moving,
    Reached,
    Failed(String),
}

/// The runner's answer to [`crate::Action::MoveArm`].
#[derive(Debug, Clone, PartialEq)]
pub struct MotionReport {
    pub request: u64,
    pub arm: ArmId,
    pub state: MotionState,
    /// The planned motion's duration, 0 until planned.
    pub duration_s: f64,
}
