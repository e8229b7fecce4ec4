//! `<cell>/supervisor/trial` and `<cell>/planner/grasp_status`: the trial sequencer
//! (in the supervisor) asks the planner for one grasp attempt, step iii of the task
//! (SPEC §1), and hears how it went. Both are latest-value services, so a planner
//! that restarts reads the current command at once, and the sequencer the last word.

use iceoryx2::prelude::ZeroCopySend;

use crate::error::{check_finite, ContractError};
use crate::{FixedString, MessageHeader, Transform};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum TrialCommandKind {
    /// Run Algorithm 1 once for this trial: select, plan and execute the grasp.
    Grasp = 1,
    /// Stop the trial's attempt (no new motion; a moving arm stops when the
    /// planner's keepalives end) and stay idle.
    Abort = 2,
}

impl TrialCommandKind {
    pub fn from_raw(raw: u32) -> Option<Self> {
        [TrialCommandKind::Grasp, TrialCommandKind::Abort].into_iter().find(|k| *k as u32 == raw)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct TrialCommand {
    pub header: MessageHeader,
    /// > 0, increasing within a run.
    pub trial_id: u64,
    /// A [`TrialCommandKind`] value.
    pub kind: u32,
    _reserved: u32,
}

impl TrialCommand {
    pub fn new(header: MessageHeader, trial_id: u64, kind: TrialCommandKind) -> Self {
        Self { header, trial_id, kind: kind as u32, _reserved: 0 }
    }

    pub fn validate(&self) -> Result<TrialCommandKind, ContractError> {
        self.header.validate()?;
        if self.trial_id == 0 {
            return Err(ContractError::InvalidField { message: "trial command", field: "trial_id", value: "0".into(), expected: "> 0".into() });
        }
        TrialCommandKind::from_raw(self.kind).ok_or_else(|| ContractError::InvalidField {
            message: "trial command",
            field: "kind",
            value: self.kind.to_string(),
            expected: "1 (grasp) or 2 (abort)".into(),
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum GraspAttemptState {
    /// Selecting, planning, moving the holding arm or executing.
    Running = 1,
    /// The grasp motion completed: the gripper is at the grasp, open.
    Succeeded = 2,
    /// No feasible candidate, a refused or stopped motion, an abort: `detail` says.
    Failed = 3,
}

impl GraspAttemptState {
    pub fn from_raw(raw: u32) -> Option<Self> {
        use GraspAttemptState::*;
        [Running, Succeeded, Failed].into_iter().find(|s| *s as u32 == raw)
    }

    pub fn name(self) -> &'static str {
        match self {
            GraspAttemptState::Running => "running",
            GraspAttemptState::Succeeded => "succeeded",
            GraspAttemptState::Failed => "failed",
        }
    }
}

/// The planner's report on the attempt of `trial_id`.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct GraspAttemptStatus {
    pub header: MessageHeader,
    pub trial_id: u64,
    /// A [`GraspAttemptState`] value.
    pub state: u32,
    /// The holding arm's configuration of the chosen grasp (a `HoldingPose` value), 0 before.
    pub holding_pose: u32,
    /// The chosen candidate: its list's camera frame, its rank in the list and its
    /// confidence; its pose (the cloth surface, before the planner's deepening).
    pub frame_sequence: u64,
    pub candidate_rank: u32,
    _reserved: u32,
    pub confidence: f64,
    pub world_from_grasp: Transform,
    /// The grasp motion's trajectory id, 0 before.
    pub trajectory_id: u64,
    pub detail: FixedString<128>,
    /// The chosen grasp's joint configuration (the IK solution Algorithm 1 kept),
    /// zeros before.
    pub q_grasp: [f64; 7],
    /// The grasp motion's duration and number of trajectory points, 0 before.
    pub trajectory_duration_s: f64,
    pub trajectory_points: u32,
    /// Candidates the selection judged (over every holding configuration tried)
    /// and, of them, dropped.
    pub candidates_judged: u32,
    pub candidates_dropped: u32,
    _reserved_drops: u32,
    /// Why candidates were dropped, the first ones: `q_default #0: reason; ...`.
    pub drop_reasons: FixedString<480>,
}

impl GraspAttemptStatus {
    pub fn new(header: MessageHeader, trial_id: u64, state: GraspAttemptState, detail: &str) -> Self {
        Self {
            header,
            trial_id,
            state: state as u32,
            holding_pose: 0,
            frame_sequence: 0,
            candidate_rank: 0,
            _reserved: 0,
            confidence: 0.0,
            world_from_grasp: Transform::IDENTITY,
            trajectory_id: 0,
            detail: FixedString::new(detail),
            q_grasp: [0.0; 7],
            trajectory_duration_s: 0.0,
            trajectory_points: 0,
            candidates_judged: 0,
            candidates_dropped: 0,
            _reserved_drops: 0,
            drop_reasons: FixedString::empty(),
        }
    }

    pub fn validate(&self) -> Result<GraspAttemptState, ContractError> {
        const MSG: &str = "grasp attempt status";
        self.header.validate()?;
        check_finite(MSG, "confidence", &[self.confidence])?;
        check_finite(MSG, "q_grasp", &self.q_grasp)?;
        check_finite(MSG, "trajectory_duration_s", &[self.trajectory_duration_s])?;
        if !self.world_from_grasp.is_finite() {
            return Err(ContractError::NotFinite { message: MSG, field: "world_from_grasp" });
        }
        GraspAttemptState::from_raw(self.state).ok_or_else(|| ContractError::InvalidField {
            message: MSG,
            field: "state",
            value: self.state.to_string(),
            expected: "1 (running), 2 (succeeded) or 3 (failed)".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_and_statuses_are_validated() {
        let c = TrialCommand::new(MessageHeader::new(1, 5), 3, TrialCommandKind::Abort);
        assert_eq!(c.validate().unwrap(), TrialCommandKind::Abort);
        let mut bad = c;
        bad.kind = 7;
        assert!(bad.validate().unwrap_err().to_string().contains("kind"));
        bad = c;
        bad.trial_id = 0;
        assert!(bad.validate().unwrap_err().to_string().contains("trial_id"));

        let s = GraspAttemptStatus::new(MessageHeader::new(1, 5), 3, GraspAttemptState::Failed, "no candidate");
        assert_eq!(s.validate().unwrap(), GraspAttemptState::Failed);
        let mut bad = s;
        bad.confidence = f64::NAN;
        assert!(bad.validate().is_err());
        bad = s;
        bad.state = 0;
        assert!(bad.validate().unwrap_err().to_string().contains("state"));
    }
}
