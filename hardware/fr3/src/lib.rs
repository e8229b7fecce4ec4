//! The FR3 arm and the Franka Hand as the torque loop sees them: read the robot
//! state (the robot paces the loop at 1 kHz), write a torque, and a blocking gripper.
//! Backends: [`sim`] (a simulated FR3 integrating the rigid-body dynamics) and, with
//! the `fci` feature, the real robot through franka-rs.

pub mod arm_interface;
pub mod gripper_interface;
pub mod pacing;
pub mod sim;

pub use arm_interface::{ArmError, ArmInterface, RobotState};
pub use gripper_interface::{GripperError, GripperInterface, GripperState};
pub use pacing::Pacing;
pub mod sim_gripper;
pub use sim_gripper::{SimGripper, SimGripperConfig};
#[cfg(feature = "fci")]
pub mod fci;
