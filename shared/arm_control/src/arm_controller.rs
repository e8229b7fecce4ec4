//! The torque loop's brain, one call per robot tick and no transport: it owns the
//! active trajectory (copied into a buffer sized at start-up), the mode state machine
//! (holding, tracking, stopping, stretching, faulted), the command watchdogs and the
//! latched faults, and turns a robot state into a safe torque command.

use arm_safety::{
    CommandWatchdog, FaultLatch, JointReference, StopRamp, TorqueFilter, TrackingGuard, TrajectoryCheck,
    TrajectoryRejection, TrajectorySampler,
};
use cell_contract::{arm_faults, ArmCommand, ArmCommandKind, ArmMode, CommandSource, JointTrajectory, TrajectoryPoint, MAX_TRAJECTORY_POINTS};
use fr3_hardware::RobotState;
use fr3_model::Fr3Model;

use crate::force_estimator::{ForceEstimator, ForceEstimatorConfig};
use crate::joint_impedance::{JointImpedance, ModelTerms};
use crate::stretch_primitive::{StretchConfig, StretchPrimitive};

pub const PERIOD_S: f64 = 1e-3;
/// Periods one update integrates at most after a stall: beyond this the robot has
/// long raised communication_constraints_violation anyway.
const MAX_CATCH_UP_PERIODS: u64 = 50;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerConfig {
    pub impedance: JointImpedance,
    /// A moving arm stops when the supervisor or the planner is silent this long.
    pub command_timeout_ns: u64,
    /// Trajectories older than this when they arrive are rejected.
    pub stale_trajectory_ns: u64,
    pub trajectory_check: TrajectoryCheck,
    pub tracking_guard: TrackingGuard,
    /// Fraction of the FR3 acceleration and jerk limits a controlled stop uses.
    pub stop_limit_fraction: f64,
    /// Fraction of the FR3 torque and torque-rate limits commands may use.
    pub torque_limit_fraction: f64,
    pub force: ForceEstimatorConfig,
    pub stretch: StretchConfig,
}

/// Why an input was refused. Copy and allocation-free: it travels from the
/// real-time thread to the logger through a fixed queue.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rejection {
    Trajectory(TrajectoryRejection),
    TooManyPoints { count: u32 },
    Stale { age_ns: u64, limit_ns: u64 },
    WrongContractVersion { version: u32 },
    /// The arm is moving or faulted and cannot take this input now.
    NotReady { mode: ArmMode, faults: u32 },
    /// A motion needs both commanders alive.
    CommanderSilent { source: CommandSource },
    InvalidCommand { field: &'static str },
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rejection::Trajectory(r) => write!(f, "trajectory rejected: {r}"),
            Rejection::TooManyPoints { count } => write!(f, "trajectory rejected: count {count} outside 1..={MAX_TRAJECTORY_POINTS}"),
            Rejection::Stale { age_ns, limit_ns } => write!(
                f,
                "trajectory rejected: stale, stamped {} ms ago (limit {} ms)",
                age_ns / 1_000_000,
                limit_ns / 1_000_000
            ),
            Rejection::WrongContractVersion { version } => {
                write!(f, "contract version {version}, expected {}", cell_contract::CONTRACT_VERSION)
            }
            Rejection::NotReady { mode, faults } => {
                write!(f, "arm is {} (faults {faults:#x}): clear faults / wait for it to hold first", mode.name())
            }
            Rejection::CommanderSilent { source } => write!(f, "no recent keepalive from the {source:?}"),
            Rejection::InvalidCommand { field } => write!(f, "invalid arm command: {field}"),
        }
    }
}

/// What one tick decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickOutput {
    /// Torque to write, gravity excluded, already rate limited and saturated.
    pub tau: [f64; 7],
    pub reference: JointReference,
    pub mode: ArmMode,
    pub faults: u32,
    pub trajectory_id: u64,
    pub completed_trajectory_id: u64,
    pub force_tcp_n: [f64; 3],
    pub tau_external: [f64; 7],
    /// Bits of `cell_contract::commander_flags`: whose keepalives are fresh.
    pub commanders: u32,
    /// Faults latched since the previous tick (for the error event).
    pub new_faults: u32,
}

pub struct ArmController {
    config: ControllerConfig,
    model: Fr3Model,
    mode: ArmMode,
    faults: FaultLatch,
    /// Reflex bits mean the robot stopped on its brakes and needs a recovery.
    recovery_requested: bool,
    hold: JointReference,
    reference: JointReference,
    trajectory: Box<[TrajectoryPoint; MAX_TRAJECTORY_POINTS]>,
    trajectory_len: usize,
    trajectory_id: u64,
    completed_trajectory_id: u64,
    trajectory_start_tick: u64,
    sampler: TrajectorySampler,
    stop: StopRamp,
    stretch: StretchPrimitive,
    filter: TorqueFilter,
    force: ForceEstimator,
    supervisor_watchdog: CommandWatchdog,
    planner_watchdog: CommandWatchdog,
    last_tick: Option<u64>,
    last_q: [f64; 7],
    last_dq: [f64; 7],
    /// Faults already announced in a [`TickOutput::new_faults`].
    faults_reported: u32,
}

impl ArmController {
    /// Allocates the trajectory buffer; nothing allocates after this.
    pub fn new(config: ControllerConfig, model: Fr3Model, q_initial: [f64; 7]) -> Self {
        let hold = JointReference { q: q_initial, dq: [0.0; 7], ddq: [0.0; 7] };
        Self {
            model,
            mode: ArmMode::Holding,
            faults: FaultLatch::default(),
            recovery_requested: false,
            hold,
            reference: hold,
            trajectory: Box::new([TrajectoryPoint::default(); MAX_TRAJECTORY_POINTS]),
            trajectory_len: 0,
            trajectory_id: 0,
            completed_trajectory_id: 0,
            trajectory_start_tick: 0,
            sampler: TrajectorySampler::default(),
            stop: StopRamp::new(config.stop_limit_fraction),
            stretch: StretchPrimitive::new(config.stretch),
            filter: TorqueFilter::new(PERIOD_S, config.torque_limit_fraction),
            force: ForceEstimator::new(config.force, PERIOD_S),
            supervisor_watchdog: CommandWatchdog::new(config.command_timeout_ns),
            planner_watchdog: CommandWatchdog::new(config.command_timeout_ns),
            last_tick: None,
            last_q: q_initial,
            last_dq: [0.0; 7],
            faults_reported: 0,
            config,
        }
    }

    pub fn mode(&self) -> ArmMode {
        self.mode
    }

    /// Joint positions of the last robot state.
    pub fn measured_q(&self) -> [f64; 7] {
        self.last_q
    }

    pub fn faults(&self) -> u32 {
        self.faults.active()
    }

    /// True once after a clear-faults command that needs the robot's own recovery.
    pub fn take_recovery_request(&mut self) -> bool {
        std::mem::take(&mut self.recovery_requested)
    }

    fn is_moving(&self) -> bool {
        matches!(self.mode, ArmMode::Tracking | ArmMode::Stretching)
    }

    fn reject(&mut self, bit: u32, rejection: Rejection) -> Result<(), Rejection> {
        self.faults.raise(bit);
        if self.is_moving() {
            self.begin_stop();
        }
        Err(rejection)
    }

    fn commanders_alive(&self, now_ns: u64) -> Result<(), Rejection> {
        if self.supervisor_watchdog.expired_or_never_fed(now_ns) {
            return Err(Rejection::CommanderSilent { source: CommandSource::Supervisor });
        }
        if self.planner_watchdog.expired_or_never_fed(now_ns) {
            return Err(Rejection::CommanderSilent { source: CommandSource::Planner });
        }
        Ok(())
    }

    /// Offers a trajectory; on success it starts at the next tick. A rejected one
    /// latches TRAJECTORY_REJECTED and the arm holds.
    pub fn on_trajectory(&mut self, message: &JointTrajectory, now_ns: u64) -> Result<(), Rejection> {
        let bit = arm_faults::TRAJECTORY_REJECTED;
        if message.header.contract_version != cell_contract::CONTRACT_VERSION {
            return self.reject(bit, Rejection::WrongContractVersion { version: message.header.contract_version });
        }
        let age_ns = message.header.age_ns(now_ns);
        if age_ns > self.config.stale_trajectory_ns {
            return self.reject(bit, Rejection::Stale { age_ns, limit_ns: self.config.stale_trajectory_ns });
        }
        if message.count == 0 || message.count as usize > MAX_TRAJECTORY_POINTS {
            return self.reject(bit, Rejection::TooManyPoints { count: message.count });
        }
        if self.mode != ArmMode::Holding || self.faults.is_faulted() {
            // Not latched: a busy arm is not a fault, the sender is told why.
            return Err(Rejection::NotReady { mode: self.mode, faults: self.faults.active() });
        }
        // The planner feeds its watchdog with the trajectory itself.
        self.planner_watchdog.feed(now_ns);
        self.commanders_alive(now_ns)?;
        let points = message.as_slice();
        if let Err(r) = self.config.trajectory_check.check(points, &self.last_q, &self.last_dq) {
            return self.reject(bit, Rejection::Trajectory(r));
        }
        self.trajectory[..points.len()].copy_from_slice(points);
        self.trajectory_len = points.len();
        self.trajectory_id = message.trajectory_id;
        self.trajectory_start_tick = self.last_tick.unwrap_or(0);
        self.sampler = TrajectorySampler::default();
        self.mode = ArmMode::Tracking;
        Ok(())
    }

    pub fn on_command(&mut self, command: &ArmCommand, now_ns: u64) -> Result<(), Rejection> {
        let bit = arm_faults::COMMAND_REJECTED;
        if command.header.contract_version != cell_contract::CONTRACT_VERSION {
            return self.reject(bit, Rejection::WrongContractVersion { version: command.header.contract_version });
        }
        let Some(source) = CommandSource::from_raw(command.source) else {
            return self.reject(bit, Rejection::InvalidCommand { field: "source" });
        };
        let Some(kind) = ArmCommandKind::from_raw(command.kind) else {
            return self.reject(bit, Rejection::InvalidCommand { field: "kind" });
        };
        match source {
            CommandSource::Supervisor => self.supervisor_watchdog.feed(now_ns),
            CommandSource::Planner => self.planner_watchdog.feed(now_ns),
        }
        match kind {
            ArmCommandKind::Keepalive => Ok(()),
            ArmCommandKind::Stop => {
                self.request_stop();
                Ok(())
            }
            ArmCommandKind::ClearFaults => {
                if matches!(self.mode, ArmMode::Stopping) {
                    return Err(Rejection::NotReady { mode: self.mode, faults: self.faults.active() });
                }
                if self.faults.active() & arm_faults::ROBOT_REFLEXES != 0 {
                    self.recovery_requested = true;
                    self.filter.reset();
                    self.hold = JointReference { q: self.last_q, dq: [0.0; 7], ddq: [0.0; 7] };
                }
                self.faults.clear();
                self.mode = ArmMode::Holding;
                Ok(())
            }
            ArmCommandKind::Stretch => {
                if let Err((field, _, _)) = command.stretch.check() {
                    return self.reject(bit, Rejection::InvalidCommand { field });
                }
                if self.mode != ArmMode::Holding || self.faults.is_faulted() {
                    return Err(Rejection::NotReady { mode: self.mode, faults: self.faults.active() });
                }
                self.commanders_alive(now_ns)?;
                self.stretch.start(command.stretch, self.hold);
                self.force.reset();
                self.mode = ArmMode::Stretching;
                Ok(())
            }
        }
    }

    /// Controlled stop and hold; latched until faults are cleared.
    pub fn request_stop(&mut self) {
        self.faults.raise(arm_faults::STOP_REQUESTED);
        if self.is_moving() {
            self.begin_stop();
        } else if self.mode == ArmMode::Holding {
            self.mode = ArmMode::Faulted;
        }
    }

    /// Holding still (with or without latched faults): nothing is moving the arm.
    pub fn is_at_rest(&self) -> bool {
        matches!(self.mode, ArmMode::Holding | ArmMode::Faulted)
    }

    fn begin_stop(&mut self) {
        self.stop.start(self.reference);
        self.mode = ArmMode::Stopping;
    }

    /// One robot tick: reference for this period and the torque that tracks it.
    pub fn update(&mut self, robot: &RobotState, now_ns: u64) -> TickOutput {
        let elapsed = match self.last_tick {
            Some(t) => robot.robot_tick.saturating_sub(t).clamp(1, MAX_CATCH_UP_PERIODS),
            None => 1,
        };
        self.last_tick = Some(robot.robot_tick);
        self.last_q = robot.q;
        self.last_dq = robot.dq;

        if robot.reflexes != 0 {
            // The robot stopped itself: follow where it is, command nothing.
            self.faults.raise(robot.reflexes);
            self.mode = ArmMode::Faulted;
            self.hold = JointReference { q: robot.q, dq: [0.0; 7], ddq: [0.0; 7] };
            self.reference = self.hold;
            self.filter.reset();
            return self.output([0.0; 7], now_ns);
        }

        if self.is_moving() && self.commanders_alive(now_ns).is_err() {
            self.faults.raise(arm_faults::COMMAND_TIMEOUT);
            self.begin_stop();
        }

        self.reference = match self.mode {
            ArmMode::Holding | ArmMode::Faulted => self.hold,
            ArmMode::Tracking => self.track(robot.robot_tick),
            ArmMode::Stopping => {
                let mut r = self.reference;
                for _ in 0..elapsed {
                    r = self.stop.step(PERIOD_S);
                }
                if self.stop.is_at_rest() {
                    self.hold = JointReference { q: r.q, dq: [0.0; 7], ddq: [0.0; 7] };
                    self.mode = if self.faults.is_faulted() { ArmMode::Faulted } else { ArmMode::Holding };
                }
                r
            }
            ArmMode::Stretching => {
                let force = self.force.force();
                let mut r = self.reference;
                for _ in 0..elapsed {
                    r = self.stretch.step(&force, PERIOD_S);
                }
                if self.stretch.is_finished() {
                    self.hold = r;
                    self.mode = ArmMode::Holding;
                }
                r
            }
        };

        if self.is_moving() {
            if let Err(_violation) = self.config.tracking_guard.check(&robot.q, &self.reference.q) {
                self.faults.raise(arm_faults::TRACKING_ERROR);
                self.begin_stop();
            }
        }

        let terms = ModelTerms::at(&self.model, &robot.q, &robot.dq, &self.reference.ddq);
        let desired = self.config.impedance.torque(&robot.q, &robot.dq, &self.reference, &terms);
        let tau = self.filter.apply(&desired, &terms.gravity);
        self.force.update(&robot.q, &terms.inverse_dynamics, &robot.tau_measured);
        self.output(tau, now_ns)
    }

    fn track(&mut self, tick: u64) -> JointReference {
        let points = &self.trajectory[..self.trajectory_len];
        let t = tick.saturating_sub(self.trajectory_start_tick) as f64 * PERIOD_S;
        let r = self.sampler.sample(points, t);
        if t >= TrajectorySampler::duration_s(points) {
            self.hold = JointReference { q: r.q, dq: [0.0; 7], ddq: [0.0; 7] };
            self.completed_trajectory_id = self.trajectory_id;
            self.trajectory_id = 0;
            self.mode = ArmMode::Holding;
        }
        r
    }

    fn output(&mut self, tau: [f64; 7], now_ns: u64) -> TickOutput {
        use cell_contract::commander_flags::{PLANNER, SUPERVISOR};
        let fresh = |w: &CommandWatchdog, bit: u32| if w.expired_or_never_fed(now_ns) { 0 } else { bit };
        let commanders = fresh(&self.supervisor_watchdog, SUPERVISOR) | fresh(&self.planner_watchdog, PLANNER);
        let faults = self.faults.active();
        let new_faults = faults & !self.faults_reported;
        self.faults_reported = faults;
        TickOutput {
            tau,
            reference: self.reference,
            mode: self.mode,
            faults,
            trajectory_id: if self.mode == ArmMode::Tracking { self.trajectory_id } else { 0 },
            completed_trajectory_id: self.completed_trajectory_id,
            force_tcp_n: self.force.force(),
            tau_external: self.force.tau_external(),
            commanders,
            new_faults,
        }
    }
}
