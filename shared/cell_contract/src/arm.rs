//! `<cell>/arm/<arm>/state`, `<cell>/arm/<arm>/command`, `<cell>/arm/<arm>/gripper`.

use iceoryx2::prelude::ZeroCopySend;

use crate::error::{check_finite, ContractError};
use crate::{MessageHeader, Transform};

/// The two arms of the cell. Left holds the cloth, right grasps (SPEC §1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum ArmId {
    Left = 0,
    Right = 1,
}

impl ArmId {
    pub const ALL: [ArmId; 2] = [ArmId::Left, ArmId::Right];

    pub fn name(self) -> &'static str {
        match self {
            ArmId::Left => "left",
            ArmId::Right => "right",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }

    /// The other arm of the cell.
    pub fn other(self) -> Self {
        match self {
            ArmId::Left => ArmId::Right,
            ArmId::Right => ArmId::Left,
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }
}

/// What the torque loop is doing (stored as u32 in [`ArmState::mode`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ArmMode {
    /// Holding the last reference still (no trajectory, or one just finished).
    Holding = 1,
    /// Following an accepted trajectory.
    Tracking = 2,
    /// Decelerating within limits after a stop request or a silent commander.
    Stopping = 3,
    /// Running the stretch primitive.
    Stretching = 4,
    /// A fault is latched; the arm holds until the faults are cleared.
    Faulted = 5,
}

impl ArmMode {
    pub fn from_raw(raw: u32) -> Option<Self> {
        use ArmMode::*;
        [Holding, Tracking, Stopping, Stretching, Faulted].into_iter().find(|m| *m as u32 == raw)
    }

    pub fn name(self) -> &'static str {
        match self {
            ArmMode::Holding => "holding",
            ArmMode::Tracking => "tracking",
            ArmMode::Stopping => "stopping",
            ArmMode::Stretching => "stretching",
            ArmMode::Faulted => "faulted",
        }
    }
}

/// Loop timing over the last full one-second window, so a reader at any rate sees
/// the same statistics.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
pub struct LoopTiming {
    /// Control ticks in the window, divided by its length: the loop's real rate.
    pub rate_hz: f64,
    /// Wake-up lateness (state received minus when it was due), nanoseconds.
    pub lateness_p99_ns: u64,
    pub lateness_max_ns: u64,
    /// Time from state received to torque written, nanoseconds.
    pub compute_p999_ns: u64,
    pub compute_max_ns: u64,
    /// Cumulative periods in which no torque reached the robot in time.
    pub missed_deadlines: u64,
}

/// Real-time setup the torque loop obtained (bits of [`ArmState::realtime_flags`]).
pub mod realtime_flags {
    pub const FIFO: u32 = 1;
    pub const MLOCKED: u32 = 2;
    pub const PINNED: u32 = 4;
}

/// What the torque loop measured and did in one 1 kHz tick (plain data, like
/// libfranka's RobotState).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ArmState {
    pub header: MessageHeader,
    /// Control ticks since the torque loop started; continuous unless ticks were lost.
    pub tick: u64,
    pub q: [f64; 7],
    pub dq: [f64; 7],
    /// Reference the controller tracks this tick.
    pub q_desired: [f64; 7],
    pub tau_measured: [f64; 7],
    /// Torque commanded this tick, without gravity (FCI semantics).
    pub tau_commanded: [f64; 7],
    /// Estimated external joint torque (measured minus model).
    pub tau_external: [f64; 7],
    /// Estimated external force at the TCP, base frame, newtons (filtered).
    pub force_tcp_n: [f64; 3],
    /// Robot periods (1 ms) since the backend started: `tick` plus the periods the
    /// robot ran on a previous command.
    pub robot_tick: u64,
    /// Franka Hand TCP in the arm base frame.
    pub base_from_tcp: Transform,
    pub gripper_width_m: f64,
    /// 1 when the gripper holds an object (grasp succeeded and not released).
    pub gripper_grasped: u32,
    /// An [`ArmMode`] value.
    pub mode: u32,
    /// Active trajectory id, 0 when none.
    pub trajectory_id: u64,
    /// Last trajectory id that ran to its end.
    pub completed_trajectory_id: u64,
    /// Bit set of [`crate::arm_faults`] latched faults.
    pub fault_flags: u32,
    /// Bit set of [`realtime_flags`].
    pub realtime_flags: u32,
    /// Bit set of [`commander_flags`]: whose keepalives are fresh. A motion starts
    /// only with both.
    pub commanders: u32,
    _pad2: u32,
    pub timing: LoopTiming,
}

/// Bits of [`ArmState::commanders`].
pub mod commander_flags {
    pub const SUPERVISOR: u32 = 1;
    pub const PLANNER: u32 = 2;
}

impl ArmState {
    /// What a reader of `arm/<side>/state` checks before using a state: the header
    /// (contract version, stamp) and finite joints, torques, force, TCP and gripper.
    pub fn validate(&self) -> Result<(), ContractError> {
        const MSG: &str = "arm state";
        self.header.validate()?;
        check_finite(MSG, "q", &self.q)?;
        check_finite(MSG, "dq", &self.dq)?;
        check_finite(MSG, "tau_measured", &self.tau_measured)?;
        check_finite(MSG, "tau_commanded", &self.tau_commanded)?;
        check_finite(MSG, "force_tcp_n", &self.force_tcp_n)?;
        check_finite(MSG, "gripper_width_m", &[self.gripper_width_m])?;
        if !self.base_from_tcp.is_finite() {
            return Err(ContractError::NotFinite { message: MSG, field: "base_from_tcp" });
        }
        Ok(())
    }

    pub fn zeroed() -> Self {
        Self {
            header: MessageHeader::new(0, 0),
            tick: 0,
            q: [0.0; 7],
            dq: [0.0; 7],
            q_desired: [0.0; 7],
            tau_measured: [0.0; 7],
            tau_commanded: [0.0; 7],
            tau_external: [0.0; 7],
            force_tcp_n: [0.0; 3],
            robot_tick: 0,
            base_from_tcp: Transform::IDENTITY,
            gripper_width_m: 0.0,
            gripper_grasped: 0,
            mode: ArmMode::Holding as u32,
            trajectory_id: 0,
            completed_trajectory_id: 0,
            fault_flags: 0,
            realtime_flags: 0,
            commanders: 0,
            _pad2: 0,
            timing: LoopTiming::default(),
        }
    }

    pub fn mode(&self) -> Option<ArmMode> {
        ArmMode::from_raw(self.mode)
    }
}

/// What an [`ArmCommand`] asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ArmCommandKind {
    /// "I am alive": feeds the command watchdog of a moving arm.
    Keepalive = 1,
    /// Controlled stop (decelerate within limits) and hold.
    Stop = 2,
    /// Clear latched faults (only this clears them) and hold where the arm is.
    ClearFaults = 3,
    /// Start the stretch primitive with [`ArmCommand::stretch`].
    Stretch = 4,
}

impl ArmCommandKind {
    pub fn from_raw(raw: u32) -> Option<Self> {
        use ArmCommandKind::*;
        [Keepalive, Stop, ClearFaults, Stretch].into_iter().find(|k| *k as u32 == raw)
    }
}

/// Who sent an [`ArmCommand`]; the torque loop watches each commander separately.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum CommandSource {
    Supervisor = 1,
    /// Whoever publishes trajectories (the planner, or `cell arm move`).
    Planner = 2,
}

impl CommandSource {
    pub fn from_raw(raw: u32) -> Option<Self> {
        use CommandSource::*;
        [Supervisor, Planner].into_iter().find(|k| *k as u32 == raw)
    }
}

/// Parameters of the stretch primitive: move the TCP along `direction_base` at
/// `speed_m_s` until the estimated pulling force along the line exceeds
/// `force_threshold_n` or the TCP has travelled `max_travel_m`.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
pub struct StretchParams {
    /// Unit vector in the arm base frame.
    pub direction_base: [f64; 3],
    pub speed_m_s: f64,
    pub force_threshold_n: f64,
    pub max_travel_m: f64,
}

impl StretchParams {
    /// Range checks without allocation (the torque loop runs them on its real-time
    /// thread): the failing field, its value and what was expected.
    pub fn check(&self) -> Result<(), (&'static str, f64, &'static str)> {
        let d = self.direction_base;
        let norm = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let checks: [(&'static str, f64, bool, &'static str); 4] = [
            ("stretch.direction_base", norm, (norm - 1.0).abs() < 1e-6, "a unit vector"),
            ("stretch.speed_m_s", self.speed_m_s, self.speed_m_s > 0.0 && self.speed_m_s <= 0.25, "0 < speed <= 0.25 m/s"),
            ("stretch.force_threshold_n", self.force_threshold_n, self.force_threshold_n > 0.0 && self.force_threshold_n <= 50.0, "0 < force <= 50 N"),
            ("stretch.max_travel_m", self.max_travel_m, self.max_travel_m > 0.0 && self.max_travel_m <= 1.0, "0 < travel <= 1 m"),
        ];
        // NaN fails every comparison above, so it is caught too.
        match checks.into_iter().find(|(_, _, ok, _)| !ok) {
            Some((field, value, _, expected)) => Err((field, value, expected)),
            None => Ok(()),
        }
    }
}

/// Commands to a torque loop: keepalives, stop, fault reset, stretch.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ArmCommand {
    pub header: MessageHeader,
    /// An [`ArmCommandKind`] value.
    pub kind: u32,
    /// A [`CommandSource`] value.
    pub source: u32,
    pub stretch: StretchParams,
}

impl ArmCommand {
    pub fn new(header: MessageHeader, kind: ArmCommandKind, source: CommandSource) -> Self {
        Self { header, kind: kind as u32, source: source as u32, stretch: StretchParams::default() }
    }

    pub fn validate(&self) -> Result<(), ContractError> {
        const MSG: &str = "arm command";
        self.header.validate()?;
        let kind = ArmCommandKind::from_raw(self.kind).ok_or_else(|| ContractError::InvalidField {
            message: MSG,
            field: "kind",
            value: self.kind.to_string(),
            expected: "1 (keepalive), 2 (stop), 3 (clear faults) or 4 (stretch)".into(),
        })?;
        CommandSource::from_raw(self.source).ok_or_else(|| ContractError::InvalidField {
            message: MSG,
            field: "source",
            value: self.source.to_string(),
            expected: "1 (supervisor) or 2 (planner)".into(),
        })?;
        if kind == ArmCommandKind::Stretch {
            if let Err((field, value, expected)) = self.stretch.check() {
                return Err(ContractError::InvalidField { message: MSG, field, value: value.to_string(), expected: expected.into() });
            }
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct GripperCommand {
    pub header: MessageHeader,
    /// 1 = move to `width_m`, 2 = grasp with `force_n`, 3 = stop, 4 = homing.
    pub action: u32,
    _reserved: u32,
    pub width_m: f64,
    pub speed_m_s: f64,
    pub force_n: f64,
}

impl GripperCommand {
    pub const MOVE: u32 = 1;
    pub const GRASP: u32 = 2;
    pub const STOP: u32 = 3;
    pub const HOMING: u32 = 4;

    pub fn new(header: MessageHeader, action: u32, width_m: f64, speed_m_s: f64, force_n: f64) -> Self {
        Self { header, action, _reserved: 0, width_m, speed_m_s, force_n }
    }

    /// Franka Hand range: width 0..=0.08 m (SPEC §4).
    pub fn validate(&self) -> Result<(), ContractError> {
        const MSG: &str = "gripper command";
        self.header.validate()?;
        if !(Self::MOVE..=Self::HOMING).contains(&self.action) {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "action",
                value: self.action.to_string(),
                expected: "1..=4".into(),
            });
        }
        check_finite(MSG, "width/speed/force", &[self.width_m, self.speed_m_s, self.force_n])?;
        if !(0.0..=0.08).contains(&self.width_m) {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "width_m",
                value: self.width_m.to_string(),
                expected: "0..=0.08 m".into(),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_arm_state_with_nan_or_another_version_is_refused() {
        let mut s = ArmState::zeroed();
        s.header = MessageHeader::now(1);
        assert!(s.validate().is_ok());
        let mut nan = s;
        nan.q[3] = f64::NAN;
        assert!(nan.validate().unwrap_err().to_string().contains("q"));
        let mut tcp = s;
        tcp.base_from_tcp.column_major[13] = f64::INFINITY;
        assert!(tcp.validate().unwrap_err().to_string().contains("base_from_tcp"));
        let mut old = s;
        old.header.contract_version = crate::CONTRACT_VERSION - 1;
        assert!(old.validate().is_err());
    }
}
