use std::time::Duration;

use serde::{Deserialize, Serialize};

/// `[torque_loop]`: the 1 kHz joint-torque loop of each arm (`cell-torque-loop`), the
/// same settings for both arms. Ranges are checked by [`crate::validate()`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueLoopConfig {
    /// Joint stiffness of the impedance law, Nm/rad, joints 1..=7, each 0..=3000.
    pub stiffness: [f64; 7],
    /// Joint damping of the impedance law, Nm s/rad, joints 1..=7, each 0..=200.
    pub damping: [f64; 7],
    /// Milliseconds, 20..=5000: a moving arm makes a controlled stop when the
    /// supervisor or the planner sent no keepalive for this long.
    pub command_timeout_ms: u64,
    /// Milliseconds, 1..=10000: a trajectory older than this (by its stamp) is rejected.
    pub stale_trajectory_ms: u64,
    /// Radians, 0.001..=0.5: a joint further than this from its commanded position
    /// stops the arm.
    pub max_tracking_error_rad: f64,
    /// 0.05..=1: fraction of the FR3 acceleration and jerk limits a controlled stop uses.
    pub stop_limit_fraction: f64,
    /// 0.1..=1: fraction of the FR3 joint torque limits the commanded torque is clipped to.
    pub torque_limit_fraction: f64,
    /// Hertz, 0.1..=500: cut-off of the low-pass filter on the estimated external force.
    pub force_filter_hz: f64,
    pub realtime: RealtimeConfig,
    pub stretch: StretchConfig,
}

impl TorqueLoopConfig {
    /// [`Self::command_timeout_ms`] as a duration.
    pub fn command_timeout(&self) -> Duration {
        Duration::from_millis(self.command_timeout_ms)
    }
    /// [`Self::command_timeout_ms`] in nanoseconds (the unit of the contract's stamps).
    pub fn command_timeout_ns(&self) -> u64 {
        self.command_timeout_ms.saturating_mul(1_000_000)
    }
    /// [`Self::stale_trajectory_ms`] as a duration.
    pub fn stale_trajectory(&self) -> Duration {
        Duration::from_millis(self.stale_trajectory_ms)
    }
    /// [`Self::stale_trajectory_ms`] in nanoseconds (the unit of the contract's stamps).
    pub fn stale_trajectory_ns(&self) -> u64 {
        self.stale_trajectory_ms.saturating_mul(1_000_000)
    }
}

/// `[torque_loop.realtime]`: how the torque loop's thread asks for real-time treatment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RealtimeConfig {
    /// SCHED_FIFO priority, 0..=99; 0 = do not request SCHED_FIFO.
    pub fifo_priority: u32,
    /// Lock all current and future memory (`mlockall`) to avoid page faults in the loop.
    pub lock_memory: bool,
    /// KiB of stack touched before the loop starts, 0..=65536.
    pub stack_prefault_kb: u32,
}

impl RealtimeConfig {
    /// Whether SCHED_FIFO is requested at all (`fifo_priority > 0`).
    pub fn wants_fifo(&self) -> bool {
        self.fifo_priority > 0
    }
}

/// `[torque_loop.stretch]`: the two-arm stretch that pulls the cloth taut.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StretchConfig {
    /// Metres per second, > 0 and <= 0.25: speed at which the grippers move apart.
    pub speed_m_s: f64,
    /// Newtons, > 0 and <= 50: the stretch ends when the cloth pulls back this hard.
    pub force_threshold_n: f64,
    /// Metres, 0.1..=1.5: the stretch never moves the two TCPs further apart.
    pub max_distance_m: f64,
    /// Metres per second squared, > 0 and <= 5.
    pub acceleration_m_s2: f64,
}
