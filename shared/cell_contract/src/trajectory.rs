//! `<cell>/planner/trajectory/<arm>`: a time-parameterised joint trajectory.

use iceoryx2::prelude::ZeroCopySend;

use crate::error::{check_finite, ContractError};
use crate::MessageHeader;

/// 20 s at the planner's 10 ms sampling: longer motions are split.
pub const MAX_TRAJECTORY_POINTS: usize = 2048;

#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
pub struct TrajectoryPoint {
    pub time_from_start_s: f64,
    pub q: [f64; 7],
    pub dq: [f64; 7],
    pub ddq: [f64; 7],
}

#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct JointTrajectory {
    pub header: MessageHeader,
    /// Planner-chosen id, echoed in arm state so the sequencer knows what runs.
    pub trajectory_id: u64,
    /// CLOCK_MONOTONIC time at which point 0 is due; 0 = start on receipt.
    pub start_monotonic_ns: u64,
    pub count: u32,
    _reserved: u32,
    pub points: [TrajectoryPoint; MAX_TRAJECTORY_POINTS],
}

impl JointTrajectory {
    /// No points, on the heap and never on the stack (370 KB; a debug build would
    /// copy a stack value several times). Fill `points[..count]` and set `count`.
    pub fn new_boxed() -> Box<Self> {
        // SAFETY: every field is an integer or a float, for which all-zero bytes are
        // valid; the header then gets the contract version.
        let mut t: Box<Self> = unsafe { Box::<Self>::new_zeroed().assume_init() };
        t.header = MessageHeader::new(0, 0);
        t
    }

    /// Copies `other` into `self` without a stack temporary.
    pub fn copy_from(&mut self, other: &Self) {
        // SAFETY: plain-data type, distinct references, same size.
        unsafe { std::ptr::copy_nonoverlapping(other as *const Self, self as *mut Self, 1) };
    }

    pub fn as_slice(&self) -> &[TrajectoryPoint] {
        &self.points[..(self.count as usize).min(MAX_TRAJECTORY_POINTS)]
    }

    /// Structural checks only (count, finite values, increasing time); joint, velocity
    /// and jerk limits belong to the arm's safety code, which knows the robot.
    pub fn validate(&self) -> Result<(), ContractError> {
        const MSG: &str = "joint trajectory";
        self.header.validate()?;
        if self.count == 0 || self.count as usize > MAX_TRAJECTORY_POINTS {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "count",
                value: self.count.to_string(),
                expected: format!("1..={MAX_TRAJECTORY_POINTS}"),
            });
        }
        let mut previous = f64::NEG_INFINITY;
        for p in self.as_slice() {
            check_finite(MSG, "time_from_start_s", &[p.time_from_start_s])?;
            check_finite(MSG, "q", &p.q)?;
            check_finite(MSG, "dq", &p.dq)?;
            check_finite(MSG, "ddq", &p.ddq)?;
            if p.time_from_start_s <= previous {
                return Err(ContractError::InvalidField {
                    message: MSG,
                    field: "time_from_start_s",
                    value: p.time_from_start_s.to_string(),
                    expected: format!("strictly increasing (previous {previous})"),
                });
            }
            previous = p.time_from_start_s;
        }
        Ok(())
    }
}
