//! `<cell>/planner/holding_request` and `<cell>/supervisor/holding_status`: the
//! planner asks the supervisor to move the holding (left) arm to one of its
//! configured configurations (Algorithm 1's retries, SPEC §1); the supervisor owns
//! that arm's motion and answers with the move's progress.

use iceoryx2::prelude::ZeroCopySend;

use crate::error::ContractError;
use crate::{FixedString, MessageHeader};

/// The holding arm's configurations of `[holding]` in the cell description.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum HoldingPose {
    Default = 1,
    Near = 2,
    Far = 3,
}

impl HoldingPose {
    pub const ALL: [HoldingPose; 3] = [HoldingPose::Default, HoldingPose::Near, HoldingPose::Far];

    pub fn from_raw(raw: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|p| *p as u32 == raw)
    }

    /// The key of `[holding]` it names.
    pub const fn name(self) -> &'static str {
        match self {
            HoldingPose::Default => "q_default",
            HoldingPose::Near => "q_near",
            HoldingPose::Far => "q_far",
        }
    }
}

/// Move the holding arm to `pose`. `request_id` is unique per planner start (it
/// also becomes the move's trajectory id).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct HoldingMoveRequest {
    pub header: MessageHeader,
    pub request_id: u64,
    /// A [`HoldingPose`] value.
    pub pose: u32,
    _reserved: u32,
}

impl HoldingMoveRequest {
    pub fn new(header: MessageHeader, request_id: u64, pose: HoldingPose) -> Self {
        Self { header, request_id, pose: pose as u32, _reserved: 0 }
    }

    /// The request's pose; an error naming the raw value when it is none.
    pub fn validate(&self) -> Result<HoldingPose, ContractError> {
        self.header.validate()?;
        if self.request_id == 0 {
            return Err(ContractError::InvalidField {
                message: "holding move request",
                field: "request_id",
                value: "0".into(),
                expected: "> 0".into(),
            });
        }
        pose_field(self.pose, "holding move request")
    }
}

fn pose_field(raw: u32, message: &'static str) -> Result<HoldingPose, ContractError> {
    HoldingPose::from_raw(raw).ok_or_else(|| ContractError::InvalidField {
        message,
        field: "pose",
        value: raw.to_string(),
        expected: "1 (q_default), 2 (q_near) or 3 (q_far)".into(),
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum HoldingMoveState {
    /// Planned and sent to the arm; re-sent while the arm moves.
    Moving = 1,
    /// The arm completed the move.
    Reached = 2,
    /// Refused or aborted; `detail` says why.
    Failed = 3,
}

impl HoldingMoveState {
    pub fn from_raw(raw: u32) -> Option<Self> {
        use HoldingMoveState::*;
        [Moving, Reached, Failed].into_iter().find(|s| *s as u32 == raw)
    }
}

/// The supervisor's answer to the [`HoldingMoveRequest`] with `request_id`.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct HoldingMoveStatus {
    pub header: MessageHeader,
    pub request_id: u64,
    /// A [`HoldingPose`] value.
    pub pose: u32,
    /// A [`HoldingMoveState`] value.
    pub state: u32,
    /// Planned duration of the move, seconds (0 when refused).
    pub duration_s: f64,
    pub detail: FixedString<128>,
}

impl HoldingMoveStatus {
    pub fn new(header: MessageHeader, request_id: u64, pose: HoldingPose, state: HoldingMoveState, duration_s: f64, detail: &str) -> Self {
        Self { header, request_id, pose: pose as u32, state: state as u32, duration_s, detail: FixedString::new(detail) }
    }

    pub fn validate(&self) -> Result<HoldingMoveState, ContractError> {
        self.header.validate()?;
        pose_field(self.pose, "holding move status")?;
        HoldingMoveState::from_raw(self.state).ok_or_else(|| ContractError::InvalidField {
            message: "holding move status",
            field: "state",
            value: self.state.to_string(),
            expected: "1 (moving), 2 (reached) or 3 (failed)".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_name_a_configured_pose() {
        let ok = HoldingMoveRequest::new(MessageHeader::new(1, 5), 7, HoldingPose::Near);
        assert_eq!(ok.validate().unwrap(), HoldingPose::Near);
        let mut bad = ok;
        bad.pose = 9;
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("pose") && e.contains('9') && e.contains("q_near"), "{e}");
        let mut zero = ok;
        zero.request_id = 0;
        assert!(zero.validate().unwrap_err().to_string().contains("request_id"));
    }

    #[test]
    fn status_states_round_trip_and_unknown_ones_are_rejected() {
        for state in [HoldingMoveState::Moving, HoldingMoveState::Reached, HoldingMoveState::Failed] {
            let s = HoldingMoveStatus::new(MessageHeader::new(1, 5), 7, HoldingPose::Far, state, 3.5, "x");
            assert_eq!(s.validate().unwrap(), state);
        }
        let mut s = HoldingMoveStatus::new(MessageHeader::new(1, 5), 7, HoldingPose::Far, HoldingMoveState::Moving, 3.5, "");
        s.state = 0;
        assert!(s.validate().unwrap_err().to_string().contains("state"));
    }
}
