//! The cell's messages as a Rerun recording (`cell up` / `cell demo --record
//! FILE.rrd`): camera frames (downscaled), inference's crop and dense fields, the
//! grasp candidates and the planner's chosen grasp, both arms (joints, TCP, the FR3
//! drawn from forward kinematics, the gripper, the force while stretching) and the
//! trial's steps, on one timeline. Pure mapping from the contract's plain-data
//! messages to Rerun log calls; the recorder thread that feeds it lives in `cell`.
//! Entity paths: [`entity_paths`] (docs/recording.md); how much is kept: [`limits`].

pub mod arms;
pub mod camera;
pub mod entity_paths;
mod error;
pub mod fields;
pub mod grasps;
pub mod limits;
mod poses;
mod recording;
pub mod trial_records;

pub use error::RecordingError;
pub use limits::RecordingLimits;
pub use recording::{CellGeometry, RunRecording, APPLICATION_ID};
pub use rerun::sink::MemorySinkStorage;
