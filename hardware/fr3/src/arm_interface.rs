//! The arm behind the same two calls as libfranka's `read_once` / `write_once`.

/// One robot state sample (plain data, a subset of libfranka's `RobotState`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    /// Robot ticks since the backend started (1 per millisecond of robot time).
    pub robot_tick: u64,
    pub q: [f64; 7],
    pub dq: [f64; 7],
    /// Measured link-side joint torque (libfranka `tau_J`), gravity included.
    pub tau_measured: [f64; 7],
    /// Robot reflexes raised since the last recovery, bits of
    /// `cell_contract::arm_faults::ROBOT_REFLEXES`. While non-zero the robot ignores
    /// torque commands and holds on its brakes.
    pub reflexes: u32,
    /// How late this state reached the controller relative to when the robot sent
    /// it, nanoseconds (the wake-up lateness of the loop).
    pub lateness_ns: u64,
    /// Commands the robot had to replace with the previous torque because they
    /// arrived too late, cumulative.
    pub lost_commands: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum ArmError {
    #[error("arm backend: {0}")]
    Backend(String),
    #[error("arm connection lost: {0}")]
    Connection(String),
}

/// read → compute → write, once per robot tick. Implementations never allocate in
/// `read`/`write` after construction.
pub trait ArmInterface {
    /// Blocks until the robot's next state is due and returns it.
    fn read(&mut self) -> Result<RobotState, ArmError>;
    /// Commands the joint torque for this tick, gravity excluded (the robot adds its
    /// own gravity compensation, FCI semantics).
    fn write(&mut self, tau: &[f64; 7]) -> Result<(), ArmError>;
    /// Clears the robot's reflexes (libfranka `automaticErrorRecovery`); the next
    /// torque command must start at zero.
    fn recover(&mut self) -> Result<(), ArmError>;
}
