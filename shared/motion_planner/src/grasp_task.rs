//! Algorithm 1 as the planner process runs it, one event at a time: candidates
//! arrive, arm states arrive, the supervisor reports on the holding arm, and the
//! task answers with the grasping arm's trajectory, requests to move the holding
//! arm and decisions to report. No transport here (the process wires it to
//! iceoryx2), so every transition is unit-tested with plain data.
//!
//! ```text
//! AwaitingCandidates(step) --candidates--> select --chosen--> ExecutingGrasp --done--> Finished(Ok)
//!        ^                                       \--none--> MovingHoldingArm --reached--> AwaitingCandidates(next step)
//!        |                                        \--fail--> Finished(Err)   \--failed / silent--> Finished(Err)
//! ```
//!
//! The holding arm is the supervisor's (it moves it on request, [`crate::holding_move`]);
//! the planner moves only the grasping arm.

use cell_config::{HoldingConfig, PlannerConfig};
use cell_contract::{arm_faults, commander_flags, ArmId, ArmState, GraspCandidates, HoldingMoveState, HoldingMoveStatus, HoldingPose, TrajectoryPoint};
use collision_world::CollisionWorld;

use crate::grasp_selection::select_grasp;
use crate::trajectory_execution::{Execution, TrajectoryExecution};
use crate::holding_sequence::{HoldingAction, HoldingSequence};

/// What the process must do after an event.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskOutput {
    /// Publish this trajectory for the grasping (right) arm, then keep it alive
    /// until it completes.
    Trajectory { id: u64, points: Vec<TrajectoryPoint> },
    /// Ask the supervisor to move the holding arm to `pose`.
    HoldingMove { request_id: u64, pose: HoldingPose },
    /// A decision worth a log line (and an operator's attention when `warning`).
    Report { warning: bool, message: String },
    /// A candidate of the list (its `index`) that Algorithm 1 did not take, at the
    /// holding configuration `step`, and why.
    Dropped { step: HoldingPose, index: usize, confidence: f64, reason: String },
}

impl TaskOutput {
    /// The log line of a dropped candidate.
    pub fn dropped_line(step: HoldingPose, index: usize, confidence: f64, reason: &str) -> String {
        format!("{}: candidate {index} (confidence {confidence:.3}) dropped: {reason}", step.name())
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum TaskState {
    /// Waiting for candidates from a frame taken after `after_ns` (CLOCK_MONOTONIC):
    /// after the holding arm's last move ended.
    AwaitingCandidates { step: HoldingPose, after_ns: Option<u64> },
    /// Waiting for the supervisor to report the holding arm at `step`; its last
    /// word on the move came at `heard_ns`.
    MovingHoldingArm { step: HoldingPose, request_id: u64, heard_ns: u64 },
    ExecutingGrasp { candidate: usize, id: u64 },
    /// The attempt ended: the chosen candidate's index, or why it failed.
    Finished(Result<usize, String>),
}

pub struct GraspTask {
    settings: PlannerConfig,
    sequence: HoldingSequence,
    state: TaskState,
    next_id: u64,
    /// Latched faults of (left, right) from the newest states: no motion is planned
    /// while either arm has any (the torque loop would reject it until cleared).
    faults: [u32; 2],
    reported_faults: [u32; 2],
    /// The grasping arm hears the supervisor's keepalives: without them its torque
    /// loop rejects a trajectory (a cell still starting, a supervisor gone).
    supervisor_heard: bool,
    reported_no_supervisor: bool,
    /// The grasp trajectory as its torque loop reports it: a rejected one never completes.
    grasp_execution: Option<TrajectoryExecution>,
}

impl GraspTask {
    /// `first_trajectory_id`: ids count up from here (distinct per process start).
    pub fn new(settings: PlannerConfig, holding: &HoldingConfig, first_trajectory_id: u64) -> Self {
        Self {
            settings,
            sequence: HoldingSequence::new(holding),
            state: TaskState::AwaitingCandidates { step: HoldingPose::Default, after_ns: None },
            next_id: first_trajectory_id,
            faults: [0; 2],
            reported_faults: [0; 2],
            supervisor_heard: false,
            reported_no_supervisor: false,
            grasp_execution: None,
        }
    }

    /// Candidates from frames taken at or before CLOCK_MONOTONIC `ns` are passed over.
    pub fn with_frames_after(mut self, ns: u64) -> Self {
        if let TaskState::AwaitingCandidates { after_ns, .. } = &mut self.state {
            *after_ns = Some(ns);
        }
        self
    }

    pub fn state(&self) -> &TaskState {
        &self.state
    }

    /// The grasping arm's trajectory is running (it needs planner keepalives).
    pub fn executing_grasp(&self) -> bool {
        matches!(self.state, TaskState::ExecutingGrasp { .. })
    }

    fn take_id(&mut self) -> u64 {
        let id = self.next_id;
        self.next_id += 1;
        id
    }

    fn finish(&mut self, result: Result<usize, String>, out: &mut Vec<TaskOutput>) {
        let message = match &result {
            Ok(i) => format!("grasp motion of candidate {i} complete"),
            Err(e) => format!("grasp failed: {e}"),
        };
        out.push(TaskOutput::Report { warning: result.is_err(), message });
        self.state = TaskState::Finished(result);
    }

    /// New candidates, received at CLOCK_MONOTONIC `now_ns`. `world` is the cell as
    /// it is now: both arms at their measured configurations, the cloth from the
    /// newest depth image.
    pub fn on_candidates(&mut self, world: &CollisionWorld, candidates: &GraspCandidates, now_ns: u64) -> Vec<TaskOutput> {
        let mut out = Vec::new();
        let TaskState::AwaitingCandidates { step, after_ns } = self.state else { return out };
        if after_ns.is_some_and(|t| candidates.frame_stamp_monotonic_ns <= t) {
            return out;
        }
        if self.faults != [0; 2] {
            if self.faults != self.reported_faults {
                let names = |f: u32| arm_faults::names(f).collect::<Vec<_>>().join(", ");
                out.push(TaskOutput::Report {
                    warning: true,
                    message: format!("candidates ignored until the arms' faults are cleared (left: [{}], right: [{}])", names(self.faults[0]), names(self.faults[1])),
                });
                self.reported_faults = self.faults;
            }
            return out;
        }
        if !self.supervisor_heard {
            if !self.reported_no_supervisor {
                out.push(TaskOutput::Report { warning: true, message: "candidates ignored until the grasping arm hears the supervisor's keepalives".into() });
                self.reported_no_supervisor = true;
            }
            return out;
        }
        let q_right = *world.arm_configuration(ArmId::Right);
        let list = candidates.as_slice();
        let selection = select_grasp(world, &self.settings, list, &q_right);
        for v in &selection.verdicts {
            if let Err(reason) = &v.outcome {
                out.push(TaskOutput::Dropped { step, index: v.index, confidence: v.confidence, reason: reason.to_string() });
            }
        }
        match self.sequence.after_selection(&selection) {
            HoldingAction::Execute => {
                let (index, _, plan) = selection.chosen.expect("Execute follows a chosen candidate");
                let id = self.take_id();
                out.push(TaskOutput::Report {
                    warning: false,
                    message: format!("{}: candidate {index} chosen, {} waypoints, {:.2} s", step.name(), plan.waypoints.len(), plan.duration_s),
                });
                out.push(TaskOutput::Trajectory { id, points: plan.points });
                self.state = TaskState::ExecutingGrasp { candidate: index, id };
                self.grasp_execution = Some(TrajectoryExecution::new(id, now_ns));
            }
            HoldingAction::MoveHoldingArm { step: next, .. } => {
                out.push(TaskOutput::Report {
                    warning: false,
                    message: format!("{}: no feasible candidate of {} ({} in reach); asking the supervisor to move the holding arm to {}", step.name(), list.len(), selection.in_reach, next.name()),
                });
                let request_id = self.take_id();
                out.push(TaskOutput::HoldingMove { request_id, pose: next });
                self.state = TaskState::MovingHoldingArm { step: next, request_id, heard_ns: now_ns };
            }
            HoldingAction::Fail(failure) => self.finish(Err(failure.to_string()), &mut out),
        }
        out
    }

    /// The supervisor's status of a holding-arm move, received at `now_ns`; a
    /// status of another request (an earlier planner's) is ignored.
    pub fn on_holding_status(&mut self, status: &HoldingMoveStatus, now_ns: u64) -> Vec<TaskOutput> {
        let mut out = Vec::new();
        let TaskState::MovingHoldingArm { step, request_id, .. } = self.state else { return out };
        if status.request_id != request_id {
            return out;
        }
        match HoldingMoveState::from_raw(status.state) {
            Some(HoldingMoveState::Moving) => self.state = TaskState::MovingHoldingArm { step, request_id, heard_ns: now_ns },
            Some(HoldingMoveState::Reached) => {
                out.push(TaskOutput::Report { warning: false, message: format!("holding arm at {}; waiting for fresh candidates", step.name()) });
                self.state = TaskState::AwaitingCandidates { step, after_ns: Some(now_ns) };
            }
            Some(HoldingMoveState::Failed) => {
                self.finish(Err(format!("the supervisor could not move the holding arm to {}: {}", step.name(), status.detail.as_str())), &mut out)
            }
            None => {}
        }
        out
    }

    /// The newest state of each arm, at CLOCK_MONOTONIC `now_ns`.
    pub fn on_arm_states(&mut self, left: &ArmState, right: &ArmState, now_ns: u64) -> Vec<TaskOutput> {
        let mut out = Vec::new();
        self.faults = [left.fault_flags, right.fault_flags];
        self.supervisor_heard = right.commanders & commander_flags::SUPERVISOR != 0;
        if self.supervisor_heard {
            self.reported_no_supervisor = false;
        }
        if self.faults == [0; 2] {
            self.reported_faults = [0; 2];
        }
        match self.state {
            TaskState::MovingHoldingArm { step, heard_ns, .. } => {
                let silent_ns = now_ns.saturating_sub(heard_ns);
                if silent_ns > self.settings.holding_status_timeout_ns() {
                    let message = format!("no word from the supervisor on the holding arm's move to {} for {} ms", step.name(), silent_ns / 1_000_000);
                    self.finish(Err(message), &mut out);
                }
            }
            TaskState::ExecutingGrasp { candidate, .. } => {
                let Some(execution) = self.grasp_execution.as_mut() else { return out };
                match execution.on_state(right, now_ns) {
                    Execution::Running => {}
                    Execution::Completed => self.finish(Ok(candidate), &mut out),
                    Execution::Faulted(faults) => self.finish(Err(format!("the grasping arm faulted: {}", faults.join(", "))), &mut out),
                    Execution::Stopped { mode } => self.finish(Err(format!("the grasping arm stopped before the end of the grasp (now {mode})")), &mut out),
                    Execution::NotStarted => {
                        self.finish(Err("the grasping arm's torque loop did not start the grasp trajectory (see its health warnings)".into()), &mut out)
                    }
                }
            }
            _ => {}
        }
        out
    }
}
