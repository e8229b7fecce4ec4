//! `motion_planner`: from grasp candidates to a trajectory the right arm can run.
//!
//! * [`motion_check`]: configurations and straight joint-space edges against the
//!   [`collision_world::CollisionWorld`], with a step size that bounds how far any
//!   point of the arm moves between two checks;
//! * [`rrt_connect`] and [`shortcut`]: a collision-free joint path;
//! * [`time_parameterization`]: the path as a trajectory within the FR3 limits,
//!   accepted by the torque loop's own [`arm_safety::TrajectoryCheck`];
//! * [`motion_plan`]: the three together, [`plan_motion`];
//! * [`grasp_selection`]: Algorithm 1's choice among ranked candidates (reach,
//!   IK sweep, joint limits, collision of the grasp and of its approach, plan);
//! * [`holding_sequence`]: Algorithm 1's retries with the holding arm at
//!   `q_default`, `q_near`, `q_far`;
//! * [`arm_move`]: one motion of steps i-ii (a grasp of the cloth on the table
//!   or hanging, or a joint goal), for either arm;
//! * [`holding_move`]: the supervisor's side of those retries: it moves the
//!   holding arm when the planner asks;
//! * [`trajectory_execution`]: one published trajectory as its torque loop reports it;
//! * [`grasp_task`]: all of it as the event-driven state machine the planner
//!   process runs;
//! * [`benchmark_scene`]: the fixed scene the tests, benchmarks and the OMPL
//!   comparison share.

pub mod arm_move;
pub mod benchmark_scene;
pub mod double_s;
pub mod grasp_selection;
pub mod grasp_task;
pub mod holding_move;
pub mod holding_sequence;
pub mod motion_check;
pub mod motion_plan;
pub mod rrt_connect;
pub mod shortcut;
pub mod time_parameterization;
pub mod trajectory_execution;
pub mod trial_attempt;

pub use arm_move::{plan_arm_move, ArmMoveGoal};
pub use grasp_task::{GraspTask, TaskOutput, TaskState};
pub use grasp_selection::{select_grasp, CandidateRejection, CandidateVerdict, GraspGoal, GraspSelection};
pub use holding_sequence::{run_algorithm1, GraspAttempt, GraspFailure, HoldingAction, HoldingSequence};
pub use holding_move::{HoldingArmMover, MoverOutput};
pub use trajectory_execution::{Execution, TrajectoryExecution};
pub use trial_attempt::{ChosenGrasp, TrialAttempt};
pub use motion_check::MotionChecker;
pub use motion_plan::{plan_motion, plan_through, MotionPlan, PlanError};
/// The planner's settings are `[planner]` of the cell description, as validated.
pub use cell_config::PlannerConfig;
