//! One trial's grasp attempt as the planner runs it for the trial sequencer: the
//! [`GraspTask`] of that trial, the candidate it chose (rank, frame, confidence,
//! pose, holding configuration) and the status it reports on `planner/grasp_status`.

use cell_config::{HoldingConfig, PlannerConfig};
use cell_contract::{GraspAttemptState, GraspAttemptStatus, GraspCandidate, GraspCandidates, HoldingPose, MessageHeader};
use collision_world::CollisionWorld;

use crate::grasp_task::{GraspTask, TaskOutput, TaskState};

/// The candidate an attempt executes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChosenGrasp {
    pub candidate: GraspCandidate,
    pub rank: u32,
    pub frame_sequence: u64,
    pub holding_pose: HoldingPose,
    pub trajectory_id: u64,
}

pub struct TrialAttempt {
    trial_id: u64,
    task: GraspTask,
    chosen: Option<ChosenGrasp>,
}

impl TrialAttempt {
    pub fn new(trial_id: u64, settings: PlannerConfig, holding: &HoldingConfig, first_trajectory_id: u64) -> Self {
        TrialAttempt { trial_id, task: GraspTask::new(settings, holding, first_trajectory_id), chosen: None }
    }

    pub fn trial_id(&self) -> u64 {
        self.trial_id
    }

    pub fn task(&mut self) -> &mut GraspTask {
        &mut self.task
    }

    pub fn state(&self) -> &TaskState {
        self.task.state()
    }

    pub fn chosen(&self) -> Option<&ChosenGrasp> {
        self.chosen.as_ref()
    }

    /// [`GraspTask::on_candidates`], remembering the candidate it chooses.
    pub fn on_candidates(&mut self, world: &CollisionWorld, list: &GraspCandidates, now_ns: u64) -> Vec<TaskOutput> {
        let step = match self.task.state() {
            TaskState::AwaitingCandidates { step, .. } => *step,
            _ => return Vec::new(),
        };
        let out = self.task.on_candidates(world, list, now_ns);
        if let TaskState::ExecutingGrasp { candidate, id } = *self.task.state() {
            if let Some(c) = list.as_slice().get(candidate) {
                self.chosen = Some(ChosenGrasp { candidate: *c, rank: candidate as u32, frame_sequence: list.frame_sequence, holding_pose: step, trajectory_id: id });
            }
        }
        out
    }

    /// The attempt's status for `planner/grasp_status`.
    pub fn status(&self, header: MessageHeader) -> GraspAttemptStatus {
        let (state, detail) = match self.task.state() {
            TaskState::Finished(Ok(_)) => (GraspAttemptState::Succeeded, "grasp motion completed".to_owned()),
            TaskState::Finished(Err(reason)) => (GraspAttemptState::Failed, reason.clone()),
            TaskState::AwaitingCandidates { step, .. } => (GraspAttemptState::Running, format!("awaiting candidates at {}", step.name())),
            TaskState::MovingHoldingArm { step, .. } => (GraspAttemptState::Running, format!("holding arm moving to {}", step.name())),
            TaskState::ExecutingGrasp { .. } => (GraspAttemptState::Running, "executing the grasp".to_owned()),
        };
        let mut status = GraspAttemptStatus::new(header, self.trial_id, state, &detail);
        if let Some(c) = &self.chosen {
            status.holding_pose = c.holding_pose as u32;
            status.frame_sequence = c.frame_sequence;
            status.candidate_rank = c.rank;
            status.confidence = c.candidate.confidence;
            status.world_from_grasp = c.candidate.world_from_grasp;
            status.trajectory_id = c.trajectory_id;
        }
        status
    }
}
