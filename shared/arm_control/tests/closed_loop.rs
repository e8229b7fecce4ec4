//! The controller against the simulated FR3 (free-running, seeded): tracking of the
//! standard test trajectory, controlled stops within limits, rejection → hold.

// Per-joint checks index several arrays with the same joint number.
#![allow(clippy::needless_range_loop)]

use arm_control::point_to_point::standard_test_trajectory;
use arm_control::{ArmController, ControllerConfig, ForceEstimatorConfig, JointImpedance, StretchConfig};
use arm_safety::{TrackingGuard, TrajectoryCheck};
use cell_contract::{arm_faults, ArmCommand, ArmCommandKind, ArmMode, CommandSource, JointTrajectory, MessageHeader};
use fr3_hardware::sim::{SimFr3, SimFr3Config};
use fr3_hardware::{ArmInterface, Pacing};
use fr3_model::limits::{DDQ_MAX, DTAU_MAX};
use fr3_model::Fr3Model;

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

fn config() -> ControllerConfig {
    ControllerConfig {
        impedance: JointImpedance {
            stiffness: [600.0, 600.0, 600.0, 600.0, 300.0, 250.0, 150.0],
            damping: [50.0, 50.0, 50.0, 50.0, 20.0, 20.0, 10.0],
            armature: fr3_model::FR3_ARMATURE,
        },
        command_timeout_ns: 200_000_000,
        stale_trajectory_ns: 200_000_000,
        trajectory_check: TrajectoryCheck::default(),
        tracking_guard: TrackingGuard { max_position_error_rad: 0.1 },
        stop_limit_fraction: 0.5,
        torque_limit_fraction: 0.95,
        force: ForceEstimatorConfig::default(),
        stretch: StretchConfig::default(),
    }
}

/// Simulated time: 1 ms per tick, starting at 1 s so stamps are never 0.
struct Rig {
    arm: SimFr3,
    controller: ArmController,
    now_ns: u64,
    previous_tau: [f64; 7],
    max_tau_rate: f64,
}

impl Rig {
    fn new() -> Self {
        let sim = SimFr3Config { q_initial: READY, pacing: Pacing::FreeRunning, ..SimFr3Config::default() };
        let mut arm = SimFr3::new(sim, Fr3Model::with_franka_hand());
        let first = arm.read().unwrap();
        let controller = ArmController::new(config(), Fr3Model::with_franka_hand(), first.q);
        Self { arm, controller, now_ns: 1_000_000_000, previous_tau: [0.0; 7], max_tau_rate: 0.0 }
    }

    fn keepalive(&mut self, source: CommandSource) {
        let c = ArmCommand::new(MessageHeader::new(0, self.now_ns), ArmCommandKind::Keepalive, source);
        self.controller.on_command(&c, self.now_ns).unwrap();
    }

    fn trajectory(&self, points: &[cell_contract::TrajectoryPoint]) -> Box<JointTrajectory> {
        let mut t = JointTrajectory::new_boxed();
        t.header = MessageHeader::new(0, self.now_ns);
        t.trajectory_id = 7;
        t.count = points.len() as u32;
        t.points[..points.len()].copy_from_slice(points);
        t
    }

    /// One tick; returns (measured q, reference q, mode).
    fn tick(&mut self) -> ([f64; 7], [f64; 7], ArmMode, u32) {
        let state = self.arm.read().unwrap();
        self.now_ns += 1_000_000;
        let out = self.controller.update(&state, self.now_ns);
        for j in 0..7 {
            self.max_tau_rate = self.max_tau_rate.max((out.tau[j] - self.previous_tau[j]).abs() / 1e-3);
        }
        self.previous_tau = out.tau;
        self.arm.write(&out.tau).unwrap();
        (state.q, out.reference.q, out.mode, state.reflexes)
    }
}

#[test]
fn standard_trajectory_is_tracked_within_a_milliradian_rms() {
    let mut rig = Rig::new();
    for _ in 0..200 {
        rig.tick();
    }
    rig.keepalive(CommandSource::Supervisor);
    let (q, _, _, _) = rig.tick();
    let points = standard_test_trajectory(&q);
    let message = rig.trajectory(&points);
    rig.controller.on_trajectory(&message, rig.now_ns).unwrap();
    let (mut sum_sq, mut n, mut max_err) = (0.0, 0, 0.0f64);
    loop {
        if n % 50 == 0 {
            rig.keepalive(CommandSource::Supervisor);
            rig.keepalive(CommandSource::Planner);
        }
        let (q, q_ref, mode, reflexes) = rig.tick();
        assert_eq!(reflexes, 0, "robot reflex during tracking");
        if mode != ArmMode::Tracking {
            break;
        }
        for j in 0..7 {
            let e = q[j] - q_ref[j];
            sum_sq += e * e;
            max_err = max_err.max(e.abs());
        }
        n += 1;
    }
    let rms = (sum_sq / (n as f64 * 7.0)).sqrt();
    eprintln!("standard trajectory: {n} ticks, RMS joint error {rms:.2e} rad, max {max_err:.2e} rad, max torque rate {:.0} Nm/s", rig.max_tau_rate);
    assert!(n as f64 > points.last().unwrap().time_from_start_s * 1000.0 - 5.0);
    assert!(rms <= 1e-3, "RMS tracking error {rms} rad");
    assert!(rig.max_tau_rate <= DTAU_MAX[0], "torque rate {}", rig.max_tau_rate);
}

#[test]
fn a_silent_planner_stops_the_arm_within_limits_and_it_holds() {
    let mut rig = Rig::new();
    rig.tick();
    rig.keepalive(CommandSource::Supervisor);
    let (q, _, _, _) = rig.tick();
    let message = rig.trajectory(&standard_test_trajectory(&q));
    rig.controller.on_trajectory(&message, rig.now_ns).unwrap();
    // Commanders feed for 1 s, then the planner dies; the supervisor keeps going.
    let mut refs = Vec::new();
    for k in 0..4000 {
        rig.keepalive(CommandSource::Supervisor);
        if k < 1000 {
            rig.keepalive(CommandSource::Planner);
        }
        let (_, q_ref, mode, reflexes) = rig.tick();
        assert_eq!(reflexes, 0);
        refs.push((q_ref, mode));
    }
    let stop_at = refs.iter().position(|(_, m)| *m == ArmMode::Stopping).expect("never stopped");
    assert!((1190..=1210).contains(&stop_at), "stopped at tick {stop_at}, timeout is 200 ms after tick 1000");
    let (_, last_mode) = refs.last().unwrap();
    assert_eq!(*last_mode, ArmMode::Faulted);
    assert_ne!(rig.controller.faults() & arm_faults::COMMAND_TIMEOUT, 0);
    // Reference acceleration during the stop stays within the stop's limits.
    for w in refs[stop_at..].windows(3) {
        for j in 0..7 {
            let acc = (w[2].0[j] - 2.0 * w[1].0[j] + w[0].0[j]) / 1e-6;
            assert!(acc.abs() <= DDQ_MAX[j] * 0.5 * 1.05 + 1e-6, "joint {j}: {acc} rad/s^2 during the stop");
        }
    }
    let held = refs.last().unwrap().0;
    let (q_end, _) = rig.arm.true_state();
    for j in 0..7 {
        assert!((q_end[j] - held[j]).abs() < 5e-3, "not holding: joint {j} {} vs {}", q_end[j], held[j]);
    }
    assert!(rig.max_tau_rate <= DTAU_MAX[0]);
}

#[test]
fn a_jumping_trajectory_is_rejected_latched_and_the_arm_holds() {
    let mut rig = Rig::new();
    rig.tick();
    rig.keepalive(CommandSource::Supervisor);
    let (q, _, _, _) = rig.tick();
    let mut points = standard_test_trajectory(&q);
    points[40].q[2] += 0.2;
    let message = rig.trajectory(&points);
    assert!(rig.controller.on_trajectory(&message, rig.now_ns).is_err());
    assert_ne!(rig.controller.faults() & arm_faults::TRAJECTORY_REJECTED, 0);
    let (q0, _) = rig.arm.true_state();
    for _ in 0..500 {
        rig.tick();
    }
    let (q1, _) = rig.arm.true_state();
    for j in 0..7 {
        assert!((q1[j] - q0[j]).abs() < 2e-3, "arm moved after a rejection");
    }
    // Faults stay until cleared, and a valid trajectory is refused meanwhile.
    let valid = rig.trajectory(&standard_test_trajectory(&q1));
    assert!(rig.controller.on_trajectory(&valid, rig.now_ns).is_err());
    let clear = ArmCommand::new(MessageHeader::new(0, rig.now_ns), ArmCommandKind::ClearFaults, CommandSource::Supervisor);
    rig.controller.on_command(&clear, rig.now_ns).unwrap();
    assert_eq!(rig.controller.faults(), 0);
}
