//! [`FciArm`]: the real FR3 in external torque control, driven with franka-rs's
//! `ActiveTorqueControl::read_once` / `write_once` (libfranka `startTorqueControl`).
//!
//! Behaviour worth knowing before running it:
//! - **Threads.** The torque-control handle is `!Send` (it holds franka-rs's control
//!   lock guard), so [`FciArm`] is `!Send`: construct it on the real-time thread that
//!   will call `read`/`write`. `Robot::new` raises the *calling* thread to the maximum
//!   SCHED_FIFO priority (libfranka's rule); [`FciArm::connect`] keeps its check
//!   (`realtime = true` fails without the right to do so or without PREEMPT_RT) but
//!   puts the thread's policy and priority back as they were, so the cell's own
//!   real-time set-up (systemd `CPUSchedulingPriority=`, `cell_process::realtime`;
//!   SPEC §6: above 89 only for very short paths) decides, and threads spawned after
//!   `connect` do not inherit priority 99.
//! - **Torque shaping.** `ActiveTorqueControl` applies neither libfranka's rate limiter
//!   nor its low-pass filter (as in libfranka). [`FciArm::write`] re-applies them the
//!   way libfranka's `control()` loop does (`convertTorques`): optional first-order
//!   low-pass against `tau_J_d`, then the 1 Nm-per-tick rate limit (`kMaxTorqueRate`,
//!   less the float32 margin of FCI v10) against the `tau_J_d` of the last state. Our
//!   safety layer limits the rate already; the limiter stays on by default as defence
//!   in depth (it never changes a command that respects 1000 Nm/s), the filter is off
//!   by default (a 100 Hz filter would add lag the simulated FR3 does not model).
//!   See [`FciOptions`].
//! - **Reflexes.** When the robot aborts the motion (a reflex, the user stop, a
//!   `communication_constraints_violation`), `read` does not fail: it cancels the
//!   motion, keeps streaming states with `reflexes != 0` (the errors mapped to
//!   `cell_contract::arm_faults`, at least `BACKEND`), and `write` is ignored until
//!   [`ArmInterface::recover`] (automatic error recovery + a new torque-control
//!   motion). Only a lost connection or a protocol error is an `Err`.
//! - **Allocation.** franka-rs's state receive and command send paths use stack
//!   buffers and an uncontended `Mutex` each (its bookkeeping), plus one non-blocking
//!   `poll`/`recv(MSG_PEEK)` per write to detect a closed TCP connection (libfranka
//!   does the same). They allocate only when building an error (`String`s), and the
//!   abort path allocates the `ControlException` (message + log) and blocks on the TCP
//!   `StopMove` reply; that happens once per fault, not per tick.

use std::ptr::NonNull;

use cell_contract::arm_faults;
use franka::{ActiveTorqueControl, FciVersion, FrankaError, RealtimeConfig, Robot, Torques};

use crate::arm_interface::{ArmError, ArmInterface, RobotState};

/// Client-side torque shaping applied by [`FciArm::write`] (libfranka's
/// `limit_rate` / `cutoff_frequency` arguments of `Robot::control`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FciOptions {
    /// Limit the torque rate to 1 Nm per tick against the robot's last `tau_J_d`.
    /// Default `true`.
    pub limit_rate: bool,
    /// First-order low-pass cutoff, Hz; `>= 1000` ([`franka::MAX_CUTOFF_FREQUENCY`])
    /// disables the filter. Default: disabled. libfranka's own default is
    /// [`franka::DEFAULT_CUTOFF_FREQUENCY`] (100 Hz).
    pub cutoff_frequency_hz: f64,
}

impl Default for FciOptions {
    fn default() -> Self {
        Self { limit_rate: true, cutoff_frequency_hz: franka::MAX_CUTOFF_FREQUENCY }
    }
}

/// The real FR3 in external torque control.
pub struct FciArm {
    // Field order matters: `control` borrows the robot behind `robot` and must be
    // dropped first (Rust drops fields in declaration order; `Drop` also takes it).
    control: Option<ActiveTorqueControl<'static>>,
    robot: OwnedRobot,
    options: FciOptions,
    /// The float32 `tau_J_d` margin of the rate limiter applies (FCI v10).
    torque_f32_margin: bool,
    /// Robot time of the first state ever read, ms (robot_tick = 0 there).
    first_time_ms: Option<u64>,
    /// `tau_J_d` of the last state: the reference of the filter and the rate limiter.
    last_tau_j_d: [f64; 7],
    /// Reflex bits raised since the last recovery.
    reflexes: u32,
    /// Why the motion ended, kept until the next recovery (fault path only).
    fault_message: Option<String>,
    last_success_rate: f64,
    lateness: LatenessEstimator,
    losses: LossCounter,
}

impl std::fmt::Debug for FciArm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FciArm")
            .field("running", &self.control.is_some())
            .field("options", &self.options)
            .field("reflexes", &self.reflexes)
            .field("fault_message", &self.fault_message)
            .field("lost_commands", &self.losses.total)
            .finish_non_exhaustive()
    }
}

impl FciArm {
    /// Connects to the FR3 at `address` (e.g. `"172.16.0.2"`, FCI port 1337) and starts
    /// external torque control with the default [`FciOptions`].
    ///
    /// `realtime = true` is libfranka's `RealtimeConfig::kEnforce` (fails without a
    /// PREEMPT_RT kernel, `/sys/kernel/realtime` = 1, or without the right to set
    /// SCHED_FIFO); `false` is `kIgnore` (runs anyway; for bench tests only).
    /// Blocks until the robot runs the torque controller; the first command should be
    /// zero torque. Call it on the thread that will run the loop; it leaves that
    /// thread's scheduling as it found it (see the module doc).
    pub fn connect(address: &str, realtime: bool) -> Result<Self, ArmError> {
        Self::connect_with(address, realtime, FciOptions::default())
    }

    pub fn connect_with(address: &str, realtime: bool, options: FciOptions) -> Result<Self, ArmError> {
        let config = if realtime { RealtimeConfig::Enforce } else { RealtimeConfig::Ignore };
        let caller_sched = ThreadSched::of_current_thread();
        let robot = Robot::new(address, config).map_err(|e| arm_error(&format!("connect to {address}"), e))?;
        if let Some(sched) = caller_sched {
            sched.restore();
        }
        let torque_f32_margin = robot.fci_version() == FciVersion::V10;
        let mut arm = Self {
            control: None,
            robot: OwnedRobot::new(robot),
            options,
            torque_f32_margin,
            first_time_ms: None,
            last_tau_j_d: [0.0; 7],
            reflexes: 0,
            fault_message: None,
            last_success_rate: 1.0,
            lateness: LatenessEstimator::default(),
            losses: LossCounter::default(),
        };
        arm.start_control()?;
        Ok(arm)
    }

    /// The connected robot (read-only commands: model, versions, `stop` from the
    /// same thread; franka-rs rejects a second control operation while ours runs).
    pub fn robot(&self) -> &Robot {
        self.robot.get()
    }

    /// The robot's `control_command_success_rate` in the last state of a running
    /// motion (fraction of the last 100 commands that arrived in time).
    pub fn control_command_success_rate(&self) -> f64 {
        self.last_success_rate
    }

    /// Why the last motion ended (franka-rs's `ControlException` text with the error
    /// names), until the next recovery.
    pub fn fault_message(&self) -> Option<&str> {
        self.fault_message.as_deref()
    }

    fn start_control(&mut self) -> Result<(), ArmError> {
        // SAFETY: see `OwnedRobot`: the handle is stored in `self.control`, which never
        // leaves `self` and is dropped before `self.robot`.
        let robot: &'static Robot = unsafe { self.robot.get_static() };
        let control = robot.start_torque_control().map_err(|e| arm_error("start torque control", e))?;
        self.control = Some(control);
        self.last_tau_j_d = [0.0; 7];
        self.losses.restart();
        Ok(())
    }

    /// Ends the motion after an abort: drops the handle (franka-rs then sends
    /// `StopMove`, as libfranka's `ActiveControl` destructor does).
    fn enter_fault(&mut self, bits: u32, message: String) {
        self.control = None;
        // An abort without a mapped error (user stop, preempted motion) is still a fault.
        self.reflexes |= if bits == 0 { arm_faults::BACKEND } else { bits };
        self.fault_message = Some(message);
    }

    fn accept_state(&mut self, state: &franka::RobotState, running: bool) -> RobotState {
        let time_ms = state.time.as_millis();
        let first = *self.first_time_ms.get_or_insert(time_ms);
        let robot_tick = time_ms.saturating_sub(first);
        let lateness_ns = self.lateness.update(monotonic_raw_ns(), robot_tick);
        if running {
            self.last_success_rate = state.control_command_success_rate;
            self.losses.update(robot_tick, state.control_command_success_rate);
        }
        self.last_tau_j_d = state.tau_J_d;
        self.reflexes |= reflex_bits(&state.current_errors);
        if !running {
            // `last_motion_errors` names what aborted the previous motion and stays set
            // after recovery, so it only counts while that motion is the current one.
            self.reflexes |= reflex_bits(&state.last_motion_errors);
            // Torque commands are ignored until recover(): never report a clean state.
            if self.reflexes == 0 {
                self.reflexes = arm_faults::BACKEND;
            }
        }
        RobotState {
            robot_tick,
            q: state.q,
            dq: state.dq,
            tau_measured: state.tau_J,
            reflexes: self.reflexes,
            lateness_ns,
            lost_commands: self.losses.total,
        }
    }

    /// libfranka's `convertTorques`: low-pass, then rate limit, against `tau_J_d`.
    fn shape(&self, tau: &[f64; 7]) -> Result<[f64; 7], FrankaError> {
        let mut out = *tau;
        if self.options.cutoff_frequency_hz < franka::MAX_CUTOFF_FREQUENCY {
            for (value, last) in out.iter_mut().zip(self.last_tau_j_d) {
                *value = franka::low_pass_filter(franka::DELTA_T, *value, last, self.options.cutoff_frequency_hz)?;
            }
        }
        if self.options.limit_rate {
            let mut max_rate = franka::MAX_TORQUE_RATE;
            if self.torque_f32_margin {
                for (rate, last) in max_rate.iter_mut().zip(self.last_tau_j_d) {
                    *rate -= f32_margin(last);
                }
            }
            out = franka::limit_rate_torques(&max_rate, &out, &self.last_tau_j_d)?;
        }
        Ok(out)
    }
}

impl ArmInterface for FciArm {
    fn read(&mut self) -> Result<RobotState, ArmError> {
        if let Some(control) = self.control.as_mut() {
            match control.read_once() {
                Ok((state, _period)) => return Ok(self.accept_state(&state, true)),
                Err(FrankaError::Control(abort)) => {
                    let bits = reflex_bits(&abort.last_motion_errors);
                    tracing::error!(reflexes = bits, "FR3 motion aborted: {}", abort.message);
                    self.enter_fault(bits, abort.message);
                }
                Err(e) => return Err(arm_error("read state", e)),
            }
        }
        let state = self.robot.get().read_once().map_err(|e| arm_error("read state", e))?;
        Ok(self.accept_state(&state, false))
    }

    fn write(&mut self, tau: &[f64; 7]) -> Result<(), ArmError> {
        if self.control.is_none() {
            return Ok(()); // faulted: the robot ignores torques until recover()
        }
        let shaped = self.shape(tau).map_err(|e| arm_error("torque command", e))?;
        let Some(control) = self.control.as_mut() else { return Ok(()) };
        match control.write_once(&Torques::new(shaped)) {
            Ok(()) => Ok(()),
            Err(FrankaError::Control(abort)) => {
                let bits = reflex_bits(&abort.last_motion_errors);
                tracing::error!(reflexes = bits, "FR3 torque command refused: {}", abort.message);
                self.enter_fault(bits, abort.message);
                Ok(())
            }
            Err(e) => Err(arm_error("write torque", e)),
        }
    }

    fn recover(&mut self) -> Result<(), ArmError> {
        self.control = None;
        self.robot.get().automatic_error_recovery().map_err(|e| arm_error("automatic error recovery", e))?;
        self.reflexes = 0;
        self.fault_message = None;
        self.start_control()
    }
}

impl Drop for FciArm {
    fn drop(&mut self) {
        // Cancels a running motion (StopMove) while the robot is still alive.
        self.control = None;
    }
}

/// Owns the heap-allocated [`Robot`] that `ActiveTorqueControl<'static>` borrows
/// (franka-rs's handle borrows the robot, so owning both needs a stable address).
///
/// Invariant: every `&'static Robot` handed out by [`OwnedRobot::get_static`] is
/// stored only in the owning [`FciArm::control`], which is dropped before this.
struct OwnedRobot(NonNull<Robot>);

impl OwnedRobot {
    fn new(robot: Robot) -> Self {
        Self(NonNull::from(Box::leak(Box::new(robot))))
    }

    fn get(&self) -> &Robot {
        // SAFETY: the pointer comes from a leaked Box and stays valid until `drop`.
        unsafe { self.0.as_ref() }
    }

    /// # Safety
    /// The reference must not outlive `self` (see the type's invariant).
    unsafe fn get_static(&self) -> &'static Robot {
        // SAFETY: valid until `drop`; the caller upholds the lifetime.
        unsafe { &*self.0.as_ptr() }
    }
}

impl Drop for OwnedRobot {
    fn drop(&mut self) {
        // SAFETY: created by Box::leak in `new`, freed exactly once, and no borrow
        // survives (FciArm drops `control` first).
        drop(unsafe { Box::from_raw(self.0.as_ptr()) });
    }
}

/// The calling thread's scheduling policy and priority, saved around `Robot::new`,
/// which raises the thread to the maximum SCHED_FIFO priority.
struct ThreadSched {
    policy: libc::c_int,
    param: libc::sched_param,
}

impl ThreadSched {
    fn of_current_thread() -> Option<Self> {
        let mut policy: libc::c_int = 0;
        // SAFETY: plain C struct, all-zero is valid.
        let mut param: libc::sched_param = unsafe { std::mem::zeroed() };
        // SAFETY: valid pointers; pthread_self() is always a valid thread.
        let rc = unsafe { libc::pthread_getschedparam(libc::pthread_self(), &mut policy, &mut param) };
        (rc == 0).then_some(Self { policy, param })
    }

    fn restore(&self) {
        // SAFETY: valid pointer; a policy/priority the thread already had.
        let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), self.policy, &self.param) };
        if rc != 0 {
            tracing::warn!(rc, "could not restore the thread's scheduling after connecting to the FR3");
        }
    }
}

fn arm_error(context: &str, e: FrankaError) -> ArmError {
    match e {
        FrankaError::Network(message) => ArmError::Connection(format!("{context}: {message}")),
        other => ArmError::Backend(format!("{context}: {other}")),
    }
}

/// franka-rs's `torque_rate_margin`: half a float32 ULP of `|tau_J_d|` per tick, which
/// the FR3's float32 `tau_J_d` can hide from the rate limiter.
fn f32_margin(tau_j_d: f64) -> f64 {
    f64::from(f32::EPSILON) * tau_j_d.abs() / 2.0 / franka::DELTA_T
}

// Indices into `franka::Errors` (libfranka's `research_interface::robot::Error` order,
// checked against `franka::ERROR_NAMES` in the tests).
const JOINT_POSITION_LIMITS_VIOLATION: usize = 0;
const JOINT_VELOCITY_VIOLATION: usize = 3;
const JOINT_REFLEX: usize = 6;
const COMMUNICATION_CONSTRAINTS_VIOLATION: usize = 25;
const CONTROLLER_TORQUE_DISCONTINUITY: usize = 32;
const TAU_J_RANGE_VIOLATION: usize = 34;

/// The robot's 41 error flags as `cell_contract::arm_faults` bits: the joint limits,
/// joint velocity, joint torque (joint_reflex, tau_J_range_violation), torque
/// discontinuity and communication bits; every other flag (cartesian_reflex,
/// self-collision, power limit, ...) is `BACKEND` — the names are in the abort message.
pub(crate) fn reflex_bits(errors: &franka::Errors) -> u32 {
    let mut bits = 0;
    for (index, &set) in errors.0.iter().enumerate() {
        if set {
            bits |= match index {
                JOINT_POSITION_LIMITS_VIOLATION => arm_faults::JOINT_POSITION_LIMITS,
                JOINT_VELOCITY_VIOLATION => arm_faults::JOINT_VELOCITY,
                JOINT_REFLEX | TAU_J_RANGE_VIOLATION => arm_faults::JOINT_TORQUE,
                CONTROLLER_TORQUE_DISCONTINUITY => arm_faults::TORQUE_DISCONTINUITY,
                COMMUNICATION_CONSTRAINTS_VIOLATION => arm_faults::COMMUNICATION_CONSTRAINTS,
                _ => arm_faults::BACKEND,
            };
        }
    }
    bits
}

/// CLOCK_MONOTONIC_RAW, ns: the crystal without NTP slewing (which can reach 500 ppm
/// on CLOCK_MONOTONIC), so the drift against the robot's clock stays within the
/// estimator's allowance. A vDSO call, no syscall.
fn monotonic_raw_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: valid pointer to a timespec; CLOCK_MONOTONIC_RAW exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC_RAW, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// How late a state reached the controller relative to when the robot sent it.
///
/// The robot stamps each state with its own clock (1 ms ticks) and sends one per
/// period; the host cannot see the send instant, so the estimate is the receive time
/// (host clock, after the blocking receive returns) minus the robot time, relative to
/// the smallest such offset seen: the fastest arrival counts as on time (it absorbs
/// the constant network delay and the unknown clock offset). The baseline creeps up
/// by [`LatenessEstimator::DRIFT_NS_PER_MS`] (100 ppm) per robot millisecond so clock
/// drift between host and robot never reads as lateness; the price is that a
/// *sustained* lateness fades from the estimate (100 µs after ~1 s). It measures
/// jitter: network + robot send jitter + this thread's wake-up latency.
#[derive(Debug, Default, Clone, Copy)]
struct LatenessEstimator {
    /// (baseline offset host_ns - robot_ns, robot tick it was set at)
    baseline: Option<(i64, u64)>,
}

impl LatenessEstimator {
    const DRIFT_NS_PER_MS: i64 = 100;

    fn update(&mut self, host_ns: u64, robot_tick: u64) -> u64 {
        let offset = host_ns as i64 - (robot_tick as i64).saturating_mul(1_000_000);
        let baseline = match self.baseline {
            None => offset,
            Some((base, at_tick)) => {
                let crept = base.saturating_add((robot_tick.saturating_sub(at_tick) as i64).saturating_mul(Self::DRIFT_NS_PER_MS));
                crept.min(offset)
            }
        };
        self.baseline = Some((baseline, robot_tick));
        (offset - baseline) as u64
    }
}

/// Commands the robot had to replace with the previous torque, cumulative.
///
/// Two signals, both from the robot: a gap of `k` robot ticks between two states we
/// read means `k - 1` ticks for which we sent nothing (franka-rs returns the newest
/// state and drops older queued ones); a drop of `control_command_success_rate`
/// (fraction of the last 100 commands received in time) by `n / 100` means `n` more
/// commands arrived too late although every state was read. Per state the larger
/// of the two is counted, since a gap also lowers the rate a tick later. It is an
/// estimate: a loss that enters the 100-command window while an old one leaves it is
/// not seen, and a gap whose rate drop lands one state later can count twice (the
/// safe direction for a monitor).
#[derive(Debug, Default, Clone, Copy)]
struct LossCounter {
    last: Option<(u64, f64)>,
    total: u64,
}

impl LossCounter {
    /// A new motion: no reference tick or rate yet (the total stays).
    fn restart(&mut self) {
        self.last = None;
    }

    fn update(&mut self, robot_tick: u64, success_rate: f64) {
        if let Some((last_tick, last_rate)) = self.last {
            let gap = robot_tick.saturating_sub(last_tick).saturating_sub(1);
            let drop = ((last_rate - success_rate) * 100.0).round();
            let late = if drop > 0.0 { drop as u64 } else { 0 };
            self.total += gap.max(late);
        }
        self.last = Some((robot_tick, success_rate));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_indices_match_libfranka_names() {
        let names = franka::ERROR_NAMES;
        assert_eq!(names[JOINT_POSITION_LIMITS_VIOLATION], "joint_position_limits_violation");
        assert_eq!(names[JOINT_VELOCITY_VIOLATION], "joint_velocity_violation");
        assert_eq!(names[JOINT_REFLEX], "joint_reflex");
        assert_eq!(names[COMMUNICATION_CONSTRAINTS_VIOLATION], "communication_constraints_violation");
        assert_eq!(names[CONTROLLER_TORQUE_DISCONTINUITY], "controller_torque_discontinuity");
        assert_eq!(names[TAU_J_RANGE_VIOLATION], "tau_J_range_violation");
    }

    fn errors(names: &[&str]) -> franka::Errors {
        let mut e = franka::Errors::default();
        for name in names {
            e.0[franka::Errors::index_of(name).unwrap()] = true;
        }
        e
    }

    #[test]
    fn errors_map_to_fault_bits() {
        use arm_faults::*;
        assert_eq!(reflex_bits(&errors(&[])), 0);
        assert_eq!(reflex_bits(&errors(&["joint_position_limits_violation"])), JOINT_POSITION_LIMITS);
        assert_eq!(reflex_bits(&errors(&["joint_velocity_violation"])), JOINT_VELOCITY);
        assert_eq!(reflex_bits(&errors(&["joint_reflex"])), JOINT_TORQUE);
        assert_eq!(reflex_bits(&errors(&["tau_J_range_violation"])), JOINT_TORQUE);
        assert_eq!(reflex_bits(&errors(&["controller_torque_discontinuity"])), TORQUE_DISCONTINUITY);
        assert_eq!(reflex_bits(&errors(&["communication_constraints_violation"])), COMMUNICATION_CONSTRAINTS);
        assert_eq!(reflex_bits(&errors(&["cartesian_reflex", "power_limit_violation"])), BACKEND);
        assert_eq!(
            reflex_bits(&errors(&["joint_reflex", "self_collision_avoidance_violation", "joint_velocity_violation"])),
            JOINT_TORQUE | BACKEND | JOINT_VELOCITY
        );
        // Every mapped bit is a robot reflex (stops the arm, needs recovery).
        assert_eq!(reflex_bits(&franka::Errors([true; franka::errors::ERROR_COUNT])), ROBOT_REFLEXES);
    }

    #[test]
    fn lateness_is_relative_to_the_fastest_arrival() {
        let mut l = LatenessEstimator::default();
        let t0 = 5_000_000_000u64; // host clock at robot tick 0 plus network delay
        assert_eq!(l.update(t0, 0), 0);
        assert_eq!(l.update(t0 + 1_000_000, 1), 0);
        // tick 2 arrives 250 µs late; the baseline crept by 100 ns per ms
        assert_eq!(l.update(t0 + 2_250_000, 2), 250_000 - 100);
        // an earlier-than-ever arrival becomes the new baseline
        assert_eq!(l.update(t0 + 2_990_000, 3), 0);
        assert_eq!(l.update(t0 + 4_000_000, 4), 10_000 - 100);
    }

    #[test]
    fn lateness_ignores_clock_drift_within_100_ppm() {
        let mut l = LatenessEstimator::default();
        // Host clock 50 ppm fast: 50 ns more per robot ms.
        for tick in 0..100_000u64 {
            let host = 1_000 + tick * 1_000_050;
            assert_eq!(l.update(host, tick), 0, "tick {tick}");
        }
        // Host clock 50 ppm slow: offsets shrink, each arrival is the new minimum.
        let mut l = LatenessEstimator::default();
        for tick in 0..100_000u64 {
            assert_eq!(l.update(tick * 999_950, tick), 0);
        }
    }

    #[test]
    fn losses_count_tick_gaps_and_success_rate_drops() {
        let mut c = LossCounter::default();
        c.update(10, 1.0);
        c.update(11, 1.0);
        assert_eq!(c.total, 0);
        // Skipped ticks 12 and 13.
        c.update(14, 1.0);
        assert_eq!(c.total, 2);
        // Every state read but one command arrived late.
        c.update(15, 0.99);
        assert_eq!(c.total, 3);
        // The rate recovering (old loss leaving the window) is not negative loss.
        c.update(16, 1.0);
        assert_eq!(c.total, 3);
        // Gap of 3 and a rate drop of 2 in the same state: the larger counts.
        c.update(20, 0.98);
        assert_eq!(c.total, 6);
        // A new motion starts from a fresh reference; the total stays.
        c.restart();
        c.update(5000, 0.5);
        assert_eq!(c.total, 6);
    }

    #[test]
    fn default_options_keep_the_rate_limiter_and_drop_the_filter() {
        let o = FciOptions::default();
        assert!(o.limit_rate);
        assert!(o.cutoff_frequency_hz >= franka::MAX_CUTOFF_FREQUENCY);
    }

    #[test]
    fn f32_margin_matches_franka_rs() {
        assert_eq!(f32_margin(0.0), 0.0);
        // 87 Nm: a few mNm/s of the 1000 Nm/s budget.
        let m = f32_margin(87.0);
        assert!(m > 0.0 && m < 0.01, "{m}");
    }
}
