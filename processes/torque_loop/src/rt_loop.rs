//! One tick of the torque loop: read the robot, take new inputs without blocking,
//! control, write, queue the state. Besides the arm's own read/write this touches
//! only [`LoopShared`] (atomics, lock-free queues): nothing allocates, locks, logs or
//! makes a syscall; the I/O thread ([`crate::io_bridge`]) talks to iceoryx2.

use std::sync::atomic::Ordering;
use std::sync::Arc;

use arm_control::{ArmController, LoopStatistics, TickOutput};
use cell_contract::{arm_faults, clock::monotonic_ns, ArmState, LoopTiming, MessageHeader, Transform};
use fr3_hardware::sim::ClothSpring;
use fr3_hardware::{ArmInterface, RobotState};
use nalgebra::{Isometry3, Point3};

use crate::arm_backend::ArmBackend;
use crate::loop_shared::{LoopEvent, LoopShared};

/// Commands taken per tick at most: a flooding publisher costs a bounded slice of
/// the tick.
const MAX_COMMANDS_PER_TICK: usize = 16;
/// Ticks the arm holds still after a shutdown stop before the loop ends.
pub const SETTLE_TICKS: u32 = 500;

/// The simulated cloth between the two grippers, in this arm's base frame.
pub struct ClothLink {
    /// This arm's base from the partner arm's base (both from rt_config).
    pub base_from_partner_base: Isometry3<f64>,
    pub slack_length_m: f64,
    pub stiffness_n_m: f64,
}

pub struct RtLoop {
    arm: ArmBackend,
    controller: ArmController,
    shared: Arc<LoopShared>,
    cloth: Option<ClothLink>,
    stats: LoopStatistics,
    realtime_flags: u32,
    tick: u64,
    /// (wake-up lateness, compute) of the last tick, nanoseconds.
    last_timing: (u64, u64),
}

impl RtLoop {
    pub fn new(arm: ArmBackend, controller: ArmController, shared: Arc<LoopShared>, cloth: Option<ClothLink>, realtime_flags: u32) -> Self {
        Self {
            arm,
            controller,
            shared,
            cloth,
            stats: LoopStatistics::default(),
            realtime_flags,
            tick: 0,
            last_timing: (0, 0),
        }
    }

    pub fn controller(&self) -> &ArmController {
        &self.controller
    }

    /// Wake-up lateness and compute time of the last tick, nanoseconds (benchmarks).
    pub fn last_tick_timing(&self) -> (u64, u64) {
        self.last_timing
    }

    /// Runs until shutdown was requested and the arm has stopped and held still for
    /// [`SETTLE_TICKS`] (so the brakes close on a resting arm), or the backend fails.
    pub fn run(&mut self) {
        let mut stop_sent = false;
        let mut at_rest_ticks = 0;
        loop {
            if self.shared.shutdown_requested.load(Ordering::Relaxed) && !stop_sent {
                self.controller.request_stop();
                stop_sent = true;
            }
            if !self.tick_once() {
                break;
            }
            at_rest_ticks = if stop_sent && self.controller.is_at_rest() { at_rest_ticks + 1 } else { 0 };
            if at_rest_ticks >= SETTLE_TICKS {
                break;
            }
        }
        self.shared.finished.store(true, Ordering::Release);
    }

    /// One tick; false when the backend failed and the loop must end.
    pub fn tick_once(&mut self) -> bool {
        let robot = match self.arm.read() {
            Ok(r) => r,
            Err(_) => {
                self.shared.report(LoopEvent::BackendError);
                return false;
            }
        };
        let woke_ns = monotonic_ns();
        self.take_inputs(woke_ns);
        if self.controller.take_recovery_request() && self.arm.recover().is_err() {
            self.shared.report(LoopEvent::RecoveryFailed);
        }
        let out = self.controller.update(&robot, woke_ns);
        if self.arm.write(&out.tau).is_err() {
            self.shared.report(LoopEvent::BackendError);
            return false;
        }
        let compute_ns = monotonic_ns().saturating_sub(woke_ns);
        self.stats.record(woke_ns, robot.lateness_ns, compute_ns);
        self.last_timing = (robot.lateness_ns, compute_ns);
        // Rejections were reported with their reason already.
        let unexplained = out.new_faults & !(arm_faults::TRAJECTORY_REJECTED | arm_faults::COMMAND_REJECTED);
        if unexplained != 0 {
            self.shared.report(LoopEvent::FaultsRaised(unexplained));
        }
        self.update_cloth();
        self.publish(&robot, &out);
        true
    }

    fn take_inputs(&mut self, now_ns: u64) {
        let shared = &self.shared;
        for _ in 0..MAX_COMMANDS_PER_TICK {
            let Some(command) = shared.commands.pop() else { break };
            shared.inputs_received.fetch_add(1, Ordering::Relaxed);
            if let Err(r) = self.controller.on_command(&command, now_ns) {
                shared.inputs_rejected.fetch_add(1, Ordering::Relaxed);
                shared.report(LoopEvent::Rejected(r));
            }
        }
        let controller = &mut self.controller;
        if let Some(Err(r)) = shared.trajectory.take(|t| controller.on_trajectory(t, now_ns)) {
            shared.inputs_rejected.fetch_add(1, Ordering::Relaxed);
            shared.report(LoopEvent::Rejected(r));
        }
    }

    fn update_cloth(&mut self) {
        let Some(link) = &self.cloth else { return };
        let grasped = self.shared.gripper_grasped.load(Ordering::Relaxed);
        let spring = match self.shared.partner.load() {
            Some((tcp, partner_grasped)) if grasped && partner_grasped => {
                let p = link.base_from_partner_base * Point3::new(tcp[0], tcp[1], tcp[2]);
                Some(ClothSpring { partner_tcp_base: [p.x, p.y, p.z], slack_length_m: link.slack_length_m, stiffness_n_m: link.stiffness_n_m })
            }
            _ => None,
        };
        self.arm.set_cloth(spring);
    }

    fn publish(&mut self, robot: &RobotState, out: &TickOutput) {
        self.tick += 1;
        let window = self.stats.last_window();
        let missed = robot.lost_commands;
        self.shared.missed_deadlines.store(missed, Ordering::Relaxed);
        let tcp = fr3_model::tcp_pose(&robot.q).to_homogeneous();
        let mut column_major = [0.0; 16];
        column_major.copy_from_slice(tcp.as_slice());
        let mut state = ArmState::zeroed();
        // One state per tick: the tick numbers the messages.
        state.header = MessageHeader::new(self.tick - 1, monotonic_ns());
        state.tick = self.tick;
        state.robot_tick = robot.robot_tick;
        state.q = robot.q;
        state.dq = robot.dq;
        state.q_desired = out.reference.q;
        state.tau_measured = robot.tau_measured;
        state.tau_commanded = out.tau;
        state.tau_external = out.tau_external;
        state.force_tcp_n = out.force_tcp_n;
        state.base_from_tcp = Transform { column_major };
        state.gripper_width_m = self.shared.gripper_width_m();
        state.gripper_grasped = u32::from(self.shared.gripper_grasped.load(Ordering::Relaxed));
        state.mode = out.mode as u32;
        state.trajectory_id = out.trajectory_id;
        state.completed_trajectory_id = out.completed_trajectory_id;
        state.fault_flags = out.faults;
        state.realtime_flags = self.realtime_flags;
        state.commanders = out.commanders;
        state.timing = LoopTiming {
            rate_hz: window.rate_hz,
            lateness_p99_ns: window.lateness_p99_ns,
            lateness_max_ns: window.lateness_max_ns,
            compute_p999_ns: window.compute_p999_ns,
            compute_max_ns: window.compute_max_ns,
            missed_deadlines: missed,
        };
        if self.shared.states.push(state).is_err() {
            self.shared.states_dropped.fetch_add(1, Ordering::Relaxed);
        }
        self.shared.ticks.store(self.tick, Ordering::Relaxed);
    }
}
