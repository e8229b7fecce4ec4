//! The real FR3 and Franka Hand over the Franka Control Interface, through the
//! pure-Rust client `franka-rs` 0.4.0 (lib name `franka`, FCI v10 for FR3; SPEC §4
//! "Torque control over FCI"). Only built with the `fci` feature; needs the robot PC
//! set up as in `docs/robot_pc.md` (PREEMPT_RT, memlock, direct cable, FCI enabled).
//!
//! franka-rs depends on nalgebra 0.35 while this workspace uses 0.33: nothing of
//! franka-rs's nalgebra crosses this module, every value is converted as `[f64; N]`.

mod arm;
mod gripper;

pub use arm::{FciArm, FciOptions};
pub use gripper::FciGripper;
