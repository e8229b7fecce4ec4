//! One trial's grasp attempt as the planner runs it for the trial sequencer: the
//! [`GraspTask`] of that trial, the candidate it chose (rank, frame, confidence,
//! pose, holding configuration, IK solution, the motion's duration), what the
//! selections judged and dropped, and the status it reports on `planner/grasp_status`.

use cell_config::{HoldingConfig, PlannerConfig};
use cell_contract::{FixedString, GraspAttemptState, GraspAttemptStatus, GraspCandidate, GraspCandidates, HoldingPose, MessageHeader};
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
    /// The motion's last point: the IK solution of the grasp.
    pub q_grasp: [f64; 7],
    pub trajectory_duration_s: f64,
    pub trajectory_points: u32,
}

/// Room in the status for drop reasons (its `drop_reasons` field).
const DROP_REASONS_BYTES: usize = 480;

pub struct TrialAttempt {
    trial_id: u64,
    task: GraspTask,
    chosen: Option<ChosenGrasp>,
    judged: u32,
    dropped: u32,
    /// `q_default #0: reason; ...`, as much as the status holds.
    drop_reasons: String,
}

impl TrialAttempt {
    /// `requested_ns`: CLOCK_MONOTONIC stamp of the supervisor's grasp command. Only
    /// frames taken after it are grasped from: one taken before may show the cloth
    /// still swinging from the regrasp, and the record keeps only the lists the step saw.
    pub fn new(trial_id: u64, settings: PlannerConfig, holding: &HoldingConfig, first_trajectory_id: u64, requested_ns: u64) -> Self {
        let task = GraspTask::new(settings, holding, first_trajectory_id).with_frames_after(requested_ns);
        TrialAttempt { trial_id, task, chosen: None, judged: 0, dropped: 0, drop_reasons: String::new() }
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
        let before = self.task.state().clone();
        let out = self.task.on_candidates(world, list, now_ns);
        if *self.task.state() != before {
            // A selection ran (ignored lists leave the state as it was).
            self.judged += list.as_slice().len() as u32;
        }
        for o in &out {
            if let TaskOutput::Dropped { step, index, reason, .. } = o {
                self.dropped += 1;
                let entry = format!("{}{} #{index}: {reason}", if self.drop_reasons.is_empty() { "" } else { "; " }, step.name());
                if self.drop_reasons.len() + entry.len() <= DROP_REASONS_BYTES {
                    self.drop_reasons.push_str(&entry);
                }
            }
        }
        if let TaskState::ExecutingGrasp { candidate, id } = *self.task.state() {
            let motion = out.iter().find_map(|o| match o {
                TaskOutput::Trajectory { points, .. } => points.last().map(|p| (p.q, p.time_from_start_s, points.len() as u32)),
                _ => None,
            });
            if let (Some(c), Some((q_grasp, duration, count))) = (list.as_slice().get(candidate), motion) {
                self.chosen = Some(ChosenGrasp {
                    candidate: *c,
                    rank: candidate as u32,
                    frame_sequence: list.frame_sequence,
                    holding_pose: step,
                    trajectory_id: id,
                    q_grasp,
                    trajectory_duration_s: duration,
                    trajectory_points: count,
                });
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
            status.q_grasp = c.q_grasp;
            status.trajectory_duration_s = c.trajectory_duration_s;
            status.trajectory_points = c.trajectory_points;
        }
        status.candidates_judged = self.judged;
        status.candidates_dropped = self.dropped;
        status.drop_reasons = FixedString::new(&self.drop_reasons);
        status
    }
}
