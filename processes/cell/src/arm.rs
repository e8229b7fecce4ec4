//! `cell arm ...`: operator tools for the torque loops of a running cell — read the
//! state, move (acting as the planner: trajectory plus keepalives), stop, clear
//! faults, drive the gripper, stretch the cloth between both grippers.

use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use arm_control::point_to_point::{append_quintic, standard_test_trajectory};
use cell_contract::{
    arm_faults, commander_flags, ArmCommand, ArmCommandKind, ArmId, ArmMode, ArmState, CommandSource, GripperCommand, JointTrajectory, MessageHeader,
    StretchParams, MAX_TRAJECTORY_POINTS,
};
use cell_ipc::{ArmCommandPublisher, ArmStateSubscriber, CellNode};
use trial_sequencer::stretch_setup::{stretch_params, tcp_distance};
use serde_json::json;

const KEEPALIVE_PERIOD: Duration = Duration::from_millis(50);
const POLL: Duration = Duration::from_millis(5);

/// A cell's arm as the operator sees it: its state and command ports.
struct ArmPorts {
    arm: ArmId,
    states: ArmStateSubscriber,
    commands: ArmCommandPublisher,
    latest: Option<ArmState>,
    sequence: u64,
}

impl ArmPorts {
    fn open(node: &CellNode, arm: ArmId) -> anyhow::Result<Self> {
        Ok(Self { arm, states: node.arm_state_subscriber(arm)?, commands: node.arm_command_publisher(arm)?, latest: None, sequence: 0 })
    }

    /// Drains the state buffer; returns every new state (oldest first).
    fn drain(&mut self) -> anyhow::Result<Vec<ArmState>> {
        let mut out = Vec::new();
        while let Some(sample) = self.states.receive().map_err(|e| anyhow::anyhow!("{e:?}"))? {
            out.push(*sample.payload());
        }
        if let Some(last) = out.last() {
            self.latest = Some(*last);
        }
        Ok(out)
    }

    fn wait_state(&mut self) -> anyhow::Result<ArmState> {
        let start = Instant::now();
        loop {
            self.drain()?;
            if let Some(s) = self.latest {
                return Ok(s);
            }
            anyhow::ensure!(start.elapsed() < Duration::from_secs(3), "no state from the {} arm's torque loop (is the cell up?)", self.arm.name());
            std::thread::sleep(POLL);
        }
    }

    /// A motion starts only while the supervisor's keepalives arrive (a torque loop
    /// that just started may not have one yet).
    fn wait_supervisor(&mut self) -> anyhow::Result<ArmState> {
        let start = Instant::now();
        loop {
            self.drain()?;
            if let Some(s) = self.latest.filter(|s| s.commanders & commander_flags::SUPERVISOR != 0) {
                return Ok(s);
            }
            anyhow::ensure!(
                start.elapsed() < Duration::from_secs(3),
                "the {} arm hears no supervisor keepalives: is `cell up` running for this cell?",
                self.arm.name()
            );
            std::thread::sleep(POLL);
        }
    }

    fn send(&mut self, kind: ArmCommandKind, stretch: StretchParams) -> anyhow::Result<()> {
        let mut command = ArmCommand::new(MessageHeader::now(self.sequence), kind, CommandSource::Planner);
        command.stretch = stretch;
        self.sequence += 1;
        self.commands.send_copy(command).map_err(|e| anyhow::anyhow!("sending to {}: {e:?}", self.arm.name()))?;
        Ok(())
    }
}

fn state_json(s: &ArmState) -> serde_json::Value {
    json!({
        "tick": s.tick,
        "mode": s.mode().map_or("unknown", ArmMode::name),
        "faults": arm_faults::names(s.fault_flags).collect::<Vec<_>>(),
        "q": s.q,
        "dq": s.dq,
        "q_desired": s.q_desired,
        "tcp": s.base_from_tcp.translation(),
        "force_tcp_n": s.force_tcp_n,
        "gripper_width_m": s.gripper_width_m,
        "gripper_grasped": s.gripper_grasped != 0,
        "trajectory_id": s.trajectory_id,
        "completed_trajectory_id": s.completed_trajectory_id,
    })
}

pub fn state(cell: &str, arm: ArmId) -> anyhow::Result<ExitCode> {
    let node = CellNode::create(cell, &format!("arm-tool-{}", std::process::id()))?;
    let mut ports = ArmPorts::open(&node, arm)?;
    println!("{}", state_json(&ports.wait_state()?));
    Ok(ExitCode::SUCCESS)
}

pub fn command(cell: &str, arm: ArmId, kind: ArmCommandKind) -> anyhow::Result<ExitCode> {
    let node = CellNode::create(cell, &format!("arm-tool-{}", std::process::id()))?;
    let mut ports = ArmPorts::open(&node, arm)?;
    ports.wait_state()?;
    ports.send(kind, StretchParams::default())?;
    std::thread::sleep(Duration::from_millis(100));
    ports.drain()?;
    println!("{}", state_json(&ports.latest.context("no state")?));
    Ok(ExitCode::SUCCESS)
}

/// Moves to `goal` (or runs the standard test trajectory when `goal` is None),
/// feeding the planner keepalive until the arm reports completion.
pub fn move_arm(cell: &str, arm: ArmId, goal: Option<[f64; 7]>, limit_fraction: f64) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(limit_fraction > 0.0 && limit_fraction <= 1.0, "--limit-fraction {limit_fraction}: expected 0 < f <= 1");
    let node = CellNode::create(cell, &format!("arm-tool-{}", std::process::id()))?;
    let mut ports = ArmPorts::open(&node, arm)?;
    let trajectories = node.trajectory_publisher(arm)?;
    let start = ports.wait_supervisor()?;
    let points = match goal {
        Some(goal) => {
            let mut p = Vec::new();
            append_quintic(&mut p, &start.q, &goal, limit_fraction, 0.01);
            p
        }
        None => standard_test_trajectory(&start.q),
    };
    anyhow::ensure!(points.len() <= MAX_TRAJECTORY_POINTS, "move too long: {} points (max {MAX_TRAJECTORY_POINTS})", points.len());
    let id = (cell_contract::clock::unix_ns() / 1000) ^ u64::from(std::process::id());
    let mut message = JointTrajectory::new_boxed();
    message.trajectory_id = id;
    message.count = points.len() as u32;
    message.points[..points.len()].copy_from_slice(&points);
    ports.send(ArmCommandKind::Keepalive, StretchParams::default())?;
    message.header = MessageHeader::now(0);
    cell_ipc::send_trajectory(&trajectories, &message)?;

    let duration = points.last().map_or(0.0, |p| p.time_from_start_s);
    let began = Instant::now();
    let mut last_keepalive = Instant::now();
    let (mut sum_sq, mut n, mut max_err, mut accepted) = (0.0, 0u64, 0.0f64, false);
    let outcome = loop {
        for s in ports.drain()? {
            if s.trajectory_id == id {
                accepted = true;
                for j in 0..7 {
                    let e = s.q[j] - s.q_desired[j];
                    sum_sq += e * e;
                    max_err = max_err.max(e.abs());
                }
                n += 1;
            }
            if s.completed_trajectory_id == id {
                break;
            }
            if accepted && s.trajectory_id != id {
                break;
            }
        }
        let s = ports.latest.context("no state")?;
        if s.completed_trajectory_id == id {
            break "completed";
        }
        if accepted && s.trajectory_id != id {
            break "stopped";
        }
        if !accepted && began.elapsed() > Duration::from_secs(1) {
            break "rejected";
        }
        anyhow::ensure!(began.elapsed().as_secs_f64() < duration + 10.0, "the arm neither finished nor stopped");
        if last_keepalive.elapsed() >= KEEPALIVE_PERIOD {
            ports.send(ArmCommandKind::Keepalive, StretchParams::default())?;
            last_keepalive = Instant::now();
        }
        std::thread::sleep(POLL);
    };
    let s = ports.latest.context("no state")?;
    let rms = if n > 0 { (sum_sq / (n as f64 * 7.0)).sqrt() } else { f64::NAN };
    println!(
        "{}",
        json!({
            "arm": arm.name(),
            "trajectory_id": id,
            "result": outcome,
            "points": points.len(),
            "duration_s": duration,
            "ticks_tracked": n,
            "rms_error_rad": rms,
            "max_error_rad": max_err,
            "final": state_json(&s),
        })
    );
    Ok(if outcome == "completed" { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

pub fn gripper(cell: &str, arm: ArmId, grasp: bool) -> anyhow::Result<ExitCode> {
    let node = CellNode::create(cell, &format!("arm-tool-{}", std::process::id()))?;
    let publisher = node.gripper_command_publisher(arm)?;
    let mut ports = ArmPorts::open(&node, arm)?;
    ports.wait_state()?;
    let command = if grasp {
        GripperCommand::new(MessageHeader::now(0), GripperCommand::GRASP, 0.0, 0.05, 20.0)
    } else {
        GripperCommand::new(MessageHeader::now(0), GripperCommand::MOVE, 0.08, 0.1, 0.0)
    };
    publisher.send_copy(command).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let start = Instant::now();
    loop {
        ports.drain()?;
        let s = ports.latest.context("no state")?;
        let done = if grasp { s.gripper_grasped != 0 } else { s.gripper_width_m >= 0.079 };
        if done || start.elapsed() > Duration::from_secs(3) {
            println!("{}", state_json(&s));
            return Ok(if done { ExitCode::SUCCESS } else { ExitCode::FAILURE });
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Both arms pull their TCPs apart along the line between them until the cloth's
/// pull reaches the threshold or their distance the limit (rt_config defaults).
pub fn stretch(cell: &str, config: &cell_config::CellConfig) -> anyhow::Result<ExitCode> {
    let node = CellNode::create(cell, &format!("arm-tool-{}", std::process::id()))?;
    let mut arms = [ArmPorts::open(&node, ArmId::Left)?, ArmPorts::open(&node, ArmId::Right)?];
    let states = [arms[0].wait_supervisor()?, arms[1].wait_supervisor()?];
    let distance = tcp_distance(config, &states[0], &states[1]);
    let params = stretch_params(config, &states[0], &states[1]).map_err(anyhow::Error::msg)?;
    for (ports, params) in arms.iter_mut().zip(params) {
        ports.send(ArmCommandKind::Keepalive, StretchParams::default())?;
        ports.send(ArmCommandKind::Stretch, params)?;
    }
    let began = Instant::now();
    let mut last_keepalive = Instant::now();
    let mut started = [false; 2];
    loop {
        for (i, ports) in arms.iter_mut().enumerate() {
            if ports.drain()?.iter().any(|s| s.mode == ArmMode::Stretching as u32) {
                started[i] = true;
            }
        }
        let done = arms.iter().zip(started).all(|(p, st)| st && p.latest.is_some_and(|s| s.mode != ArmMode::Stretching as u32));
        if done || began.elapsed() > Duration::from_secs(60) || (began.elapsed() > Duration::from_secs(1) && !started.iter().all(|s| *s)) {
            break;
        }
        if last_keepalive.elapsed() >= KEEPALIVE_PERIOD {
            for ports in arms.iter_mut() {
                ports.send(ArmCommandKind::Keepalive, StretchParams::default())?;
            }
            last_keepalive = Instant::now();
        }
        std::thread::sleep(POLL);
    }
    let finals = [arms[0].latest.context("no state")?, arms[1].latest.context("no state")?];
    let final_distance = tcp_distance(config, &finals[0], &finals[1]);
    let ok = started.iter().all(|s| *s) && finals.iter().all(|s| s.fault_flags == 0);
    println!(
        "{}",
        json!({
            "result": if ok { "stretched" } else { "failed" },
            "start_distance_m": distance,
            "final_distance_m": final_distance,
            "left": state_json(&finals[0]),
            "right": state_json(&finals[1]),
        })
    );
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}
