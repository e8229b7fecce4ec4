//! The unfolding task's trial (SPEC §1, steps i-iv) as the supervisor runs it for
//! `cell demo`: a transport-free state machine over arm states, the planner's grasp
//! status, camera frames and the runner's answers to its requests (a grasp found in
//! a frame, an arm motion: [`arm_requests`]), with a timeout and a defined failure
//! for every step; the stretch set-up it shares with `cell arm stretch`; and the
//! run's append-only record.

pub mod arm_requests;
mod run_log;
pub mod stretch_setup;
mod trial;

pub use arm_requests::{LocateTarget, Located, LocatedGrasp, MotionReport, MotionState, MoveGoal};
pub use run_log::RunLog;
pub use trial::{Action, FrameSeen, Observations, Step, StepReport, StepTimeouts, Trial, TrialState};
