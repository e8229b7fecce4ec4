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

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }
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
    pub tau_measured: [f64; 7],
    /// Torque commanded this tick, without gravity (FCI semantics).
    pub tau_commanded: [f64; 7],
    /// Franka Hand TCP in the arm base frame.
    pub base_from_tcp: Transform,
    pub gripper_width_m: f64,
    /// Active trajectory id, 0 when holding.
    pub trajectory_id: u64,
    /// Bit set of arm faults (the arm issue defines the bits).
    pub fault_flags: u32,
    /// 1 while the arm holds position because its input went bad.
    pub holding: u32,
    /// Worst wake-up lateness over the last second, nanoseconds.
    pub max_lateness_ns: u64,
}

/// A joint-space setpoint stream for direct moves outside a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct ArmCommand {
    pub header: MessageHeader,
    pub q_desired: [f64; 7],
    pub dq_desired: [f64; 7],
}

impl ArmCommand {
    pub fn validate(&self) -> Result<(), ContractError> {
        self.header.validate()?;
        check_finite("arm command", "q_desired", &self.q_desired)?;
        check_finite("arm command", "dq_desired", &self.dq_desired)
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
