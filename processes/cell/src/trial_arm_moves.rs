//! The trial runner's own arm motions, steps i-ii ([`trial_sequencer::Action::MoveArm`]):
//! planned here ([`motion_planner::plan_arm_move`]), published on the arm's
//! `planner/trajectory/<arm>` after a planner-role keepalive, kept alive every tick
//! while the arm moves, and watched until the torque loop reports it done or lost.
//! The planner process runs nothing then (its grasp attempt comes after step ii);
//! the holding mover only on the planner's request.

use cell_config::CellConfig;
use cell_contract::{clock, ArmCommand, ArmCommandKind, ArmId, ArmState, CommandSource, JointTrajectory, MessageHeader};
use cell_ipc::{ArmCommandPublisher, TrajectoryPublisher};
use collision_world::CollisionWorld;
use motion_planner::{plan_arm_move, ArmMoveGoal, Execution, TrajectoryExecution};
use trial_sequencer::{MotionReport, MotionState, MoveGoal};

/// A moving arm's state older than this ends the motion: its torque loop publishes
/// at 1 kHz, so this is a dead loop, not a VM stall (seen here up to ~100 ms).
const STATE_MAX_AGE_NS: u64 = 500_000_000;

pub struct TrialArmMoves {
    config: CellConfig,
    world: CollisionWorld,
    trajectory: Box<JointTrajectory>,
    active: Option<(ArmId, TrajectoryExecution)>,
    report: Option<MotionReport>,
}

impl TrialArmMoves {
    pub fn new(config: &CellConfig) -> Self {
        Self { config: config.clone(), world: CollisionWorld::from_config(config), trajectory: JointTrajectory::new_boxed(), active: None, report: None }
    }

    /// The newest motion's progress, for the trial.
    pub fn report(&self) -> Option<&MotionReport> {
        self.report.as_ref()
    }

    /// Plans `goal` for `arm` from both arms' newest states and publishes it; a
    /// motion that cannot be planned is reported failed at once.
    pub fn start(
        &mut self,
        request: u64,
        arm: ArmId,
        goal: &MoveGoal,
        arms: &[Option<ArmState>; 2],
        trajectories: &[TrajectoryPublisher; 2],
        commands: &[ArmCommandPublisher; 2],
    ) {
        self.active = None;
        let fail = |reason: String| MotionReport { request, arm, state: MotionState::Failed(reason), duration_s: 0.0 };
        let now = clock::monotonic_ns();
        let (Some(left), Some(right)) = (arms[0].filter(|s| s.header.age_ns(now) <= STATE_MAX_AGE_NS), arms[1].filter(|s| s.header.age_ns(now) <= STATE_MAX_AGE_NS)) else {
            self.report = Some(fail("no fresh state of both arms (a torque loop down?)".into()));
            return;
        };
        let world = self.world.with_arms_at(&left.q, &right.q);
        // Postures near where each arm works in steps i-ii: the right arm's home
        // (gripper down, over the table), the left arm holding the cloth up.
        // planner.q_desired is step iii's reach into the hanging cloth.
        let desired = match arm {
            ArmId::Left => self.config.holding.q_default,
            ArmId::Right => self.config.arms.right.q_start,
        };
        let goal = match goal {
            MoveGoal::Grasp(pose) => ArmMoveGoal::Grasp(*pose),
            MoveGoal::Joints(q) => ArmMoveGoal::Joints(*q),
        };
        let q_actual = if arm == ArmId::Left { left.q } else { right.q };
        let plan = match plan_arm_move(&world, &self.config.planner, arm, &desired, &goal, &q_actual) {
            Ok(plan) => plan,
            Err(reason) => {
                self.report = Some(fail(reason));
                return;
            }
        };
        // Ids from the clock: distinct from the planner's and across trials.
        let id = clock::monotonic_ns();
        keepalive(&commands[arm.index()], id);
        let t = &mut self.trajectory;
        t.header = MessageHeader::now(id);
        t.trajectory_id = id;
        t.count = plan.points.len() as u32;
        t.points[..plan.points.len()].copy_from_slice(&plan.points);
        if let Err(e) = cell_ipc::send_trajectory(&trajectories[arm.index()], t) {
            self.report = Some(fail(format!("publishing the trajectory failed: {e}")));
            return;
        }
        tracing::info!(arm = arm.name(), id, points = plan.points.len(), duration_s = plan.duration_s, "trial motion published");
        self.active = Some((arm, TrajectoryExecution::new(id, now)));
        self.report = Some(MotionReport { request, arm, state: MotionState::Moving, duration_s: plan.duration_s });
    }

    /// Feeds the moving arm's keepalive and follows its state.
    pub fn tick(&mut self, arms: &[Option<ArmState>; 2], commands: &[ArmCommandPublisher; 2]) {
        let (Some((arm, execution)), Some(report)) = (self.active.as_mut(), self.report.as_mut()) else { return };
        let now = clock::monotonic_ns();
        let state = match arms[arm.index()] {
            Some(s) if s.header.age_ns(now) <= STATE_MAX_AGE_NS => s,
            _ => {
                report.state = MotionState::Failed(format!("no state from the {} arm's torque loop for over {} ms", arm.name(), STATE_MAX_AGE_NS / 1_000_000));
                self.active = None;
                return;
            }
        };
        let outcome = match execution.on_state(&state, now) {
            Execution::Running => {
                keepalive(&commands[arm.index()], now);
                return;
            }
            Execution::Completed => MotionState::Reached,
            Execution::Faulted(faults) => MotionState::Failed(format!("the {} arm faulted: {}", arm.name(), faults.join(", "))),
            Execution::Stopped { mode } => MotionState::Failed(format!("the {} arm stopped before the end (now {mode})", arm.name())),
            Execution::NotStarted => MotionState::Failed(format!("the {} arm's torque loop did not start the motion (see its health warnings)", arm.name())),
        };
        report.state = outcome;
        self.active = None;
    }

    /// Ends the keepalives of a running motion (the trial is over): the arm stops.
    pub fn abandon(&mut self) {
        self.active = None;
    }
}

fn keepalive(publisher: &ArmCommandPublisher, sequence: u64) {
    let keepalive = ArmCommand::new(MessageHeader::now(sequence), ArmCommandKind::Keepalive, CommandSource::Planner);
    if let Err(e) = publisher.send_copy(keepalive) {
        tracing::warn!(error = ?e, "trial motion: keepalive failed");
    }
}
