//! The 1 kHz torque loop of one FR3 arm as a library, so tests drive the same code
//! the `cell-torque-loop` binary runs. Threads: the real-time loop ([`rt_loop`]) does
//! only read → control → write → publish; the reporter ([`reporter`]) does health,
//! logs and systemd; the gripper worker ([`gripper_worker`]) runs the blocking hand.

pub mod arm_backend;
pub mod gripper_worker;
pub mod loop_shared;
pub mod reporter;
pub mod rt_loop;
pub mod settings;

pub use arm_backend::ArmBackend;
pub use loop_shared::{LoopEvent, LoopShared};
pub use rt_loop::{RtLoop, RtPorts};
pub use settings::TorqueLoopSettings;
