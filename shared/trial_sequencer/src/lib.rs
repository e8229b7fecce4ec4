//! The unfolding task's trial (SPEC §1, steps i-iv) as the supervisor runs it for
//! `cell demo`: a transport-free state machine over arm states, the planner's grasp
//! status, camera frames and the runner's answers to its requests (a grasp found in
//! a frame, an arm motion: [`arm_requests`]), with a timeout and a defined failure
//! for every step; bringing the arms to rest when a trial ends mid-motion
//! ([`ArmsToRest`]); the stretch set-up it shares with `cell arm stretch`; and the
//! run's append-only record.

pub mod arm_requests;
mod arms_to_rest;
mod run_log;
pub mod stretch_setup;
mod trial;

pub use arm_requests::{LocateTarget, Located, LocatedGrasp, MotionReport, MotionState, MoveGoal};
pub use arms_to_rest::{ArmsToRest, RestCommand};
pub use run_log::{RecordObserver, RunLog};
pub use trial::{Action, FrameSeen, Observations, Step, StepReport, StepTimeouts, Trial, TrialState};
