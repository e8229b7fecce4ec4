//! The controller of one FR3 torque loop, free of transport and hardware details: a
//! robot state goes in, a safe torque comes out. The process wires it to iceoryx2 and
//! to an arm backend.

pub mod arm_controller;
pub mod force_estimator;
pub mod joint_impedance;
pub mod loop_statistics;
pub mod point_to_point;
pub mod stretch_primitive;

pub use arm_controller::{ArmController, ControllerConfig, Rejection, TickOutput, PERIOD_S};
pub use force_estimator::{ForceEstimator, ForceEstimatorConfig};
pub use joint_impedance::{JointImpedance, ModelTerms};
pub use loop_statistics::{LatencyHistogram, LoopStatistics, WindowSummary};
pub use stretch_primitive::{StretchConfig, StretchOutcome, StretchPrimitive};
