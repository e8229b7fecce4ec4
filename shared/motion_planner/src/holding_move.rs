//! The supervisor's side of Algorithm 1's retries: it owns the holding (left) arm
//! and moves it to `q_default`, `q_near` or `q_far` when the planner asks, slowly
//! (the cloth hangs from it), around the grasping arm, and reports the move's
//! progress. No transport here: the supervisor wires it to iceoryx2.
//!
//! ```text
//! Idle --request--> plan --ok--> Moving --completed--> Reached (Idle)
//!                        \--err--> Failed     \--fault / stopped / not taken--> Failed (Idle)
//! ```

use std::time::{Duration, Instant};

use cell_config::{HoldingConfig, PlannerConfig};
use cell_contract::{arm_faults, ArmId, ArmState, HoldingMoveState, HoldingPose, TrajectoryPoint};
use collision_world::{ClothObstacle, CollisionWorld};
use fr3_model::Joints;

use crate::plan_through;
use crate::trajectory_execution::{Execution, TrajectoryExecution};

/// How often the status of a running move is re-sent, so the planner can tell a
/// silent supervisor from a long move.
pub const STATUS_RESEND_NS: u64 = 100_000_000;
/// A running move fails when the holding arm's newest state is older than this (its
/// torque loop publishes at 1 kHz).
pub const STATE_MAX_AGE_NS: u64 = 100_000_000;
/// The arm counts as already there within this distance per joint (radians).
const AT_TARGET_RAD: f64 = 1e-3;

/// What the supervisor must do after an event.
#[derive(Debug, Clone, PartialEq)]
pub enum MoverOutput {
    /// Publish this trajectory for the holding arm (its id is the request's).
    Trajectory { id: u64, points: Vec<TrajectoryPoint> },
    /// Publish this status of request `request_id`.
    Status { request_id: u64, pose: HoldingPose, state: HoldingMoveState, duration_s: f64, detail: String },
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct ActiveMove {
    request_id: u64,
    pose: HoldingPose,
    duration_s: f64,
    execution: TrajectoryExecution,
    last_status_ns: u64,
}

pub struct HoldingArmMover {
    settings: PlannerConfig,
    holding: HoldingConfig,
    active: Option<ActiveMove>,
    /// The last finished request and its final status, re-sent when it is asked again.
    finished: Option<MoverOutput>,
}

impl HoldingArmMover {
    /// `settings`: the planner's; the move uses `holding_limit_fraction` of the limits.
    pub fn new(settings: PlannerConfig, holding: HoldingConfig) -> Self {
        Self { settings: PlannerConfig { limit_fraction: settings.holding_limit_fraction, ..settings }, holding, active: None, finished: None }
    }

    /// A move runs: the arm needs the mover's (planner-role) keepalives.
    pub fn is_moving(&self) -> bool {
        self.active.is_some()
    }

    fn target(&self, pose: HoldingPose) -> Joints {
        match pose {
            HoldingPose::Default => self.holding.q_default,
            HoldingPose::Near => self.holding.q_near,
            HoldingPose::Far => self.holding.q_far,
        }
    }

    /// A request from the planner. `world`: both arms at their measured
    /// configurations (the cloth is not an obstacle: it hangs from this arm);
    /// `left`: the holding arm's newest state; `now_ns`: CLOCK_MONOTONIC.
    pub fn on_request(&mut self, request_id: u64, pose: HoldingPose, world: &CollisionWorld, left: &ArmState, now_ns: u64) -> Vec<MoverOutput> {
        if let Some(active) = &self.active {
            if active.request_id == request_id {
                return vec![status(active, HoldingMoveState::Moving, "")];
            }
            let busy = format!("the holding arm is still moving to {} for request {}", active.pose.name(), active.request_id);
            return vec![MoverOutput::Status { request_id, pose, state: HoldingMoveState::Failed, duration_s: 0.0, detail: busy }];
        }
        if let Some(finished @ MoverOutput::Status { request_id: done, .. }) = &self.finished {
            if *done == request_id {
                return vec![finished.clone()];
            }
        }
        let fail = |detail: String| vec![MoverOutput::Status { request_id, pose, state: HoldingMoveState::Failed, duration_s: 0.0, detail }];
        if left.fault_flags != 0 {
            let faults: Vec<_> = arm_faults::names(left.fault_flags).collect();
            return self.finish(fail(format!("the holding arm has latched faults: {}", faults.join(", "))));
        }
        let target = self.target(pose);
        let from = *world.arm_configuration(ArmId::Left);
        if from.iter().zip(&target).all(|(a, b)| (a - b).abs() < AT_TARGET_RAD) {
            let reached = MoverOutput::Status { request_id, pose, state: HoldingMoveState::Reached, duration_s: 0.0, detail: "already there".into() };
            return self.finish(vec![reached]);
        }
        let mut w = world.clone();
        w.set_cloth(ClothObstacle::empty());
        let deadline = Instant::now() + Duration::from_millis(self.settings.selection_budget_ms);
        match plan_through(&w, ArmId::Left, &from, &target, &[], &self.settings, Some(deadline)) {
            Ok(plan) => {
                let active = ActiveMove { request_id, pose, duration_s: plan.duration_s, execution: TrajectoryExecution::new(request_id, now_ns), last_status_ns: now_ns };
                self.active = Some(active);
                vec![MoverOutput::Trajectory { id: request_id, points: plan.points }, status(&active, HoldingMoveState::Moving, "")]
            }
            Err(e) => self.finish(fail(format!("no motion of the holding arm to {}: {e}", pose.name()))),
        }
    }

    /// The holding arm's newest state at `now_ns`: completion, faults, a silent
    /// torque loop, a move it never took or stopped, and the periodic status of a
    /// running move.
    pub fn on_tick(&mut self, left: &ArmState, now_ns: u64) -> Vec<MoverOutput> {
        let Some(mut active) = self.active else { return Vec::new() };
        if left.header.age_ns(now_ns) > STATE_MAX_AGE_NS {
            let detail = format!("no state from the holding arm's torque loop for {} ms", left.header.age_ns(now_ns) / 1_000_000);
            return self.finish(vec![status(&active, HoldingMoveState::Failed, &detail)]);
        }
        let pose = active.pose.name();
        let failed = match active.execution.on_state(left, now_ns) {
            Execution::Running => None,
            Execution::Completed => return self.finish(vec![status(&active, HoldingMoveState::Reached, "")]),
            Execution::Faulted(faults) => Some(format!("the holding arm faulted moving to {pose}: {}", faults.join(", "))),
            Execution::Stopped { mode } => Some(format!("the holding arm stopped before reaching {pose} (now {mode})")),
            Execution::NotStarted => Some(format!("the holding arm's torque loop did not start the move to {pose} (see its health warnings)")),
        };
        if let Some(detail) = failed {
            return self.finish(vec![status(&active, HoldingMoveState::Failed, &detail)]);
        }
        let mut out = Vec::new();
        if now_ns.saturating_sub(active.last_status_ns) >= STATUS_RESEND_NS {
            active.last_status_ns = now_ns;
            out.push(status(&active, HoldingMoveState::Moving, ""));
        }
        self.active = Some(active);
        out
    }

    fn finish(&mut self, out: Vec<MoverOutput>) -> Vec<MoverOutput> {
        self.active = None;
        self.finished = out.last().cloned();
        out
    }
}

fn status(active: &ActiveMove, state: HoldingMoveState, detail: &str) -> MoverOutput {
    MoverOutput::Status { request_id: active.request_id, pose: active.pose, state, duration_s: active.duration_s, detail: detail.into() }
}
