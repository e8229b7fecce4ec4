//! `arm_safety`: the safety layer between a planned trajectory and the FR3's torque
//! interface.
//!
//! The same code runs in two places: the planner validates what it is about to send
//! with [`TrajectoryCheck`], and the 1 kHz torque loop validates it again on receipt
//! (it must not trust another process), samples it with [`TrajectorySampler`], stops
//! with [`StopRamp`], guards its output with [`TorqueFilter`] and [`TrackingGuard`],
//! watches its commanders with [`CommandWatchdog`] and remembers faults in a
//! [`FaultLatch`].
//!
//! Everything here is real-time safe: no heap allocation, no locks, no system calls,
//! and no panics on any input, NaN and infinities included. Errors are small `Copy`
//! enums whose `Display` names the point, the joint (1-based, as on the robot), the
//! value and the limit, so a log line alone explains a rejection.

#![forbid(unsafe_code)]
#![deny(missing_docs)]
// Safety comparisons are written `!(x <= limit)` on purpose: a NaN fails them and is
// rejected, where `x > limit` would let it pass. That is the clearest form here.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Per-joint loops index several parallel `[f64; 7]` arrays (value, limits, margins) by
// the same `j`, which also names the joint in errors; zipped iterators read worse.
#![allow(clippy::needless_range_loop)]

pub mod command_watchdog;
pub mod fault_latch;
pub mod joint_reference;
mod num_fmt;
pub mod stop_ramp;
pub mod torque_filter;
pub mod tracking_guard;
pub mod trajectory_check;
pub mod trajectory_sampler;

pub use command_watchdog::CommandWatchdog;
pub use fault_latch::FaultLatch;
pub use joint_reference::JointReference;
pub use stop_ramp::StopRamp;
pub use torque_filter::TorqueFilter;
pub use tracking_guard::{TrackingGuard, TrackingViolation};
pub use trajectory_check::{TrajectoryCheck, TrajectoryRejection};
pub use trajectory_sampler::TrajectorySampler;
