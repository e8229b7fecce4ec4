//! One published trajectory as its torque loop reports it: taken (the arm's active
//! trajectory), completed, or lost (a fault, a stop before the end, or never taken).
//! The holding mover, the grasp task and the trial's own moves (steps i-ii) all
//! watch their motions this way, each wording the outcome for its own log.

use cell_contract::{arm_faults, ArmMode, ArmState};

/// The torque loop must start a trajectory within this long of its publication.
pub const TAKE_OVER_NS: u64 = 1_000_000_000;

#[derive(Debug, Clone, PartialEq)]
pub enum Execution {
    Running,
    Completed,
    /// Latched faults, by name.
    Faulted(Vec<&'static str>),
    /// The arm ran the trajectory and then dropped it; `mode` is what it does now.
    Stopped { mode: &'static str },
    /// Not taken within [`TAKE_OVER_NS`] (a trajectory the torque loop rejected).
    NotStarted,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryExecution {
    id: u64,
    sent_ns: u64,
    taken: bool,
}

impl TrajectoryExecution {
    /// Trajectory `id`, published at `sent_ns` (CLOCK_MONOTONIC).
    pub fn new(id: u64, sent_ns: u64) -> Self {
        Self { id, sent_ns, taken: false }
    }

    pub fn id(&self) -> u64 {
        self.id
    }

    /// The arm's newest state at `now_ns`.
    pub fn on_state(&mut self, state: &ArmState, now_ns: u64) -> Execution {
        if state.fault_flags != 0 {
            return Execution::Faulted(arm_faults::names(state.fault_flags).collect());
        }
        if state.completed_trajectory_id == self.id {
            return Execution::Completed;
        }
        if state.trajectory_id == self.id {
            self.taken = true;
        } else if self.taken {
            return Execution::Stopped { mode: state.mode().map_or("unknown", ArmMode::name) };
        } else if now_ns.saturating_sub(self.sent_ns) > TAKE_OVER_NS {
            return Execution::NotStarted;
        }
        Execution::Running
    }
}
