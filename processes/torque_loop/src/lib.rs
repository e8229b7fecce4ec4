//! The 1 kHz torque loop of one FR3 arm as a library, so tests drive the same code
//! the `cell-torque-loop` binary runs. Threads: the real-time loop ([`rt_loop`]) does
//! only read → control → write; the I/O bridge ([`io_bridge`]) moves states, commands
//! and trajectories between iceoryx2 and the loop; the reporter ([`reporter`]) does
//! health, logs and systemd; the gripper worker ([`gripper_worker`]) runs the
//! blocking hand.

pub mod arm_backend;
pub mod gripper_worker;
pub mod io_bridge;
pub mod loop_shared;
pub mod reporter;
pub mod rt_loop;
pub mod settings;
pub mod trajectory_mailbox;

pub use arm_backend::ArmBackend;
pub use loop_shared::{LoopEvent, LoopShared};
pub use io_bridge::{IoBridge, IoPorts};
pub use rt_loop::RtLoop;
pub use settings::TorqueLoopSettings;
