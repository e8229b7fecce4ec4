//! Algorithm 1 as the planner process runs it, one event at a time: candidates
//! arrive, arm states arrive, and the task answers with trajectories to publish and
//! decisions to report. No transport here (the process wires it to iceoryx2), so
//! every transition is unit-tested with plain data.
//!
//! ```text
//! AwaitingCandidates(step) --candidates--> select --chosen--> ExecutingGrasp --done--> Finished(Ok)
//!        ^                                       \--none--> MovingHoldingArm --done--> AwaitingCandidates(next step)
//!        |                                        \--fail--> Finished(Err)
//! ```

use std::time::{Duration, Instant};

use cell_config::{HoldingConfig, PlannerConfig};
use cell_contract::{arm_faults, ArmId, ArmState, GraspCandidates, TrajectoryPoint};
use collision_world::{ClothObstacle, CollisionWorld};

use crate::grasp_selection::select_grasp;
use crate::holding_sequence::{HoldingAction, HoldingSequence, HoldingStep};
use crate::plan_through;

/// What the process must do after an event.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskOutput {
    /// Publish this trajectory for `arm`, then keep it alive until it completes.
    Trajectory { arm: ArmId, id: u64, points: Vec<TrajectoryPoint> },
    /// A decision worth a log line (and an operator's attention when `warning`).
    Report { warning: bool, message: String },
}

#[derive(Debug, Clone, PartialEq)]
pub enum TaskState {
    /// Waiting for candidates from a frame taken after `after_ns` (CLOCK_MONOTONIC):
    /// after the holding arm's last move ended.
    AwaitingCandidates { step: HoldingStep, after_ns: Option<u64> },
    MovingHoldingArm { step: HoldingStep, id: u64 },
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
}

impl GraspTask {
    /// `first_trajectory_id`: ids count up from here (distinct per process start).
    pub fn new(settings: PlannerConfig, holding: &HoldingConfig, first_trajectory_id: u64) -> Self {
        Self {
            settings,
            sequence: HoldingSequence::new(holding),
            state: TaskState::AwaitingCandidates { step: HoldingStep::Default, after_ns: None },
            next_id: first_trajectory_id,
            faults: [0; 2],
            reported_faults: [0; 2],
        }
    }

    pub fn state(&self) -> &TaskState {
        &self.state
    }

    /// The arm whose trajectory is running (it needs planner keepalives).
    pub fn moving_arm(&self) -> Option<ArmId> {
        match self.state {
            TaskState::MovingHoldingArm { .. } => Some(ArmId::Left),
            TaskState::ExecutingGrasp { .. } => Some(ArmId::Right),
            _ => None,
        }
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

    /// New candidates. `world` is the cell as it is now: both arms at their
    /// measured configurations, the cloth from the newest depth image.
    pub fn on_candidates(&mut self, world: &CollisionWorld, candidates: &GraspCandidates) -> Vec<TaskOutput> {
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
        let q_right = *world.arm_configuration(ArmId::Right);
        let list = candidates.as_slice();
        let selection = select_grasp(world, &self.settings, list, &q_right);
        for v in &selection.verdicts {
            if let Err(reason) = &v.outcome {
                out.push(TaskOutput::Report { warning: false, message: format!("{}: candidate {} (confidence {:.3}) dropped: {reason}", step.name(), v.index, v.confidence) });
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
                out.push(TaskOutput::Trajectory { arm: ArmId::Right, id, points: plan.points });
                self.state = TaskState::ExecutingGrasp { candidate: index, id };
            }
            HoldingAction::MoveHoldingArm { step: next, q } => {
                out.push(TaskOutput::Report {
                    warning: false,
                    message: format!("{}: no feasible candidate of {} ({} in reach); moving the holding arm to {}", step.name(), list.len(), selection.in_reach, next.name()),
                });
                // The cloth hangs from the holding arm and moves with it.
                let mut w = world.clone();
                w.set_cloth(ClothObstacle::empty());
                // Slowly: the cloth hangs from it.
                let settings = PlannerConfig { limit_fraction: self.settings.holding_limit_fraction, ..self.settings.clone() };
                let q_left = *world.arm_configuration(ArmId::Left);
                let deadline = Instant::now() + Duration::from_millis(settings.selection_budget_ms);
                match plan_through(&w, ArmId::Left, &q_left, &q, &[], &settings, Some(deadline)) {
                    Ok(plan) => {
                        let id = self.take_id();
                        out.push(TaskOutput::Trajectory { arm: ArmId::Left, id, points: plan.points });
                        self.state = TaskState::MovingHoldingArm { step: next, id };
                    }
                    Err(e) => self.finish(Err(format!("no motion of the holding arm to {}: {e}", next.name())), &mut out),
                }
            }
            HoldingAction::Fail(failure) => self.finish(Err(failure.to_string()), &mut out),
        }
        out
    }

    /// The newest state of each arm, at CLOCK_MONOTONIC `now_ns`.
    pub fn on_arm_states(&mut self, left: &ArmState, right: &ArmState, now_ns: u64) -> Vec<TaskOutput> {
        let mut out = Vec::new();
        self.faults = [left.fault_flags, right.fault_flags];
        if self.faults == [0; 2] {
            self.reported_faults = [0; 2];
        }
        match self.state {
            TaskState::MovingHoldingArm { step, id } => {
                if left.fault_flags != 0 {
                    let faults: Vec<_> = arm_faults::names(left.fault_flags).collect();
                    self.finish(Err(format!("the holding arm faulted moving to {}: {}", step.name(), faults.join(", "))), &mut out);
                } else if left.completed_trajectory_id == id {
                    out.push(TaskOutput::Report { warning: false, message: format!("holding arm at {}; waiting for fresh candidates", step.name()) });
                    self.state = TaskState::AwaitingCandidates { step, after_ns: Some(now_ns) };
                }
            }
            TaskState::ExecutingGrasp { candidate, id } => {
                if right.fault_flags != 0 {
                    let faults: Vec<_> = arm_faults::names(right.fault_flags).collect();
                    self.finish(Err(format!("the grasping arm faulted: {}", faults.join(", "))), &mut out);
                } else if right.completed_trajectory_id == id {
                    self.finish(Ok(candidate), &mut out);
                }
            }
            _ => {}
        }
        out
    }
}
