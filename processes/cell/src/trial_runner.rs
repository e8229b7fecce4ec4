//! `cell demo`'s trial runner: a thread of the supervisor, with its own iceoryx2
//! node, that runs the trials one after the other ([`trial_sequencer::Trial`]),
//! carries out what each asks for (steps i-ii's searches in the camera frames
//! ([`crate::trial_locator`]) and arm motions ([`crate::trial_arm_moves`]), the
//! planner's grasp attempt on `supervisor/trial`, the grippers, the stretch and its
//! keepalives), appends every record to the run log (with the candidate lists seen
//! during the grasp step), keeps each trial's result frame as
//! `trial_NNN/observation_result/` in the dataset's format (for `cell coverage`),
//! prints each step as it ends, stops an arm still moving when a trial ends, and
//! after a failed trial sends the right arm home ([`safe_pose`]).
//!
//! Between two trials the simulated cell is reset: the runner restarts both torque
//! loops (SIGTERM; the supervisor starts them again), so each trial begins with the
//! simulated arms at `q_start`, both grippers open (the simulated camera's cloth
//! falls back onto the table).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::Context;
use cell_config::CellConfig;
use cell_contract::{
    clock, ArmCommand, ArmCommandKind, ArmId, ArmState, CommandSource, FrameHeader, GraspAttemptStatus, GripperCommand, MessageHeader, ProcessRunState, TrialCommand, TrialCommandKind,
};
use cell_ipc::{
    receive_newest_frame, ArmCommandPublisher, ArmStateSubscriber, CandidatesSubscriber, CellNode, FrameSubscriber, GraspStatusSubscriber, GripperCommandPublisher, StatusSubscriber,
    TrajectoryPublisher, TrialCommandPublisher,
};
use grasp_detection::CameraFrame;
use cell_contract::transform_conversion::transform_to_isometry;
use cell_ipc::iceoryx2::port::update_connections::UpdateConnections;
use serde_json::{json, Value};
use trial_sequencer::{Action, FrameSeen, LocateTarget, Located, Observations, RunLog, Step, StepTimeouts, Trial, TrialState};

use crate::trial_arm_moves::TrialArmMoves;

mod safe_pose;

const TICK: Duration = Duration::from_millis(10);
const RESET_TIMEOUT: Duration = Duration::from_secs(30);
const SIM_RESET_PROCESSES: [&str; 2] = ["torque_loop_left", "torque_loop_right"];
/// Candidates of each list seen during the grasp step that the record keeps, best first.
const RECORDED_CANDIDATES: usize = 8;
/// Frames whose source the runner remembers: inference answers a frame within a
/// few frame periods.
const FRAME_SOURCES_KEPT: usize = 64;

pub struct TrialRunner {
    thread: Option<JoinHandle<anyhow::Result<Vec<Value>>>>,
    stop: Arc<AtomicBool>,
}

struct Ports {
    trials: TrialCommandPublisher,
    grasp: GraspStatusSubscriber,
    states: [ArmStateSubscriber; 2],
    commands: [ArmCommandPublisher; 2],
    grippers: [GripperCommandPublisher; 2],
    trajectories: [TrajectoryPublisher; 2],
    frames: FrameSubscriber,
    status: StatusSubscriber,
    candidates: CandidatesSubscriber,
    _node: CellNode,
}

impl Ports {
    fn open(cell: &str, config: &CellConfig) -> anyhow::Result<Ports> {
        let node = CellNode::create(cell, "supervisor_trials")?;
        Ok(Ports {
            trials: node.trial_command_publisher()?,
            grasp: node.grasp_status_subscriber()?,
            states: [node.arm_state_subscriber(ArmId::Left)?, node.arm_state_subscriber(ArmId::Right)?],
            commands: [node.arm_command_publisher(ArmId::Left)?, node.arm_command_publisher(ArmId::Right)?],
            grippers: [node.gripper_command_publisher(ArmId::Left)?, node.gripper_command_publisher(ArmId::Right)?],
            trajectories: [node.trajectory_publisher(ArmId::Left)?, node.trajectory_publisher(ArmId::Right)?],
            frames: node.frame_subscriber(&cell_process::frame_qos(config))?,
            status: node.status_subscriber()?,
            candidates: node.candidates_subscriber()?,
            _node: node,
        })
    }
}

/// What the runner has seen so far.
#[derive(Default)]
struct Seen {
    arms: [Option<ArmState>; 2],
    grasp: Option<GraspAttemptStatus>,
    frame: Option<FrameSeen>,
    sequence: u64,
    /// A search of steps i-ii waiting for a frame taken after `after_ns`, and the newest answer.
    locate: Option<(u64, LocateTarget, u64)>,
    located: Option<Located>,
    /// The newest frame's pixels and geometry, copied only during the capture step.
    result: Option<ResultFrame>,
    /// (sequence, source) of the latest frames: a candidate list names its frame by
    /// sequence, the record by its source too (the replayed sample the grasp was on).
    sources: std::collections::VecDeque<(u64, String)>,
}

/// A copy of one camera frame: the trial's result image.
struct ResultFrame {
    sequence: u64,
    header: FrameHeader,
    rgb: Vec<u8>,
    depth: Vec<f32>,
}

impl TrialRunner {
    /// Opens the ports (an error stops `cell demo` before the cell starts) and
    /// starts the thread; `done` turns true when the trials are over.
    pub fn start(config: &CellConfig, cell: &str, trials: u32, run_dir: PathBuf, log: RunLog, done: Arc<AtomicBool>) -> anyhow::Result<TrialRunner> {
        let stop = Arc::new(AtomicBool::new(false));
        let (opened, result) = mpsc::channel();
        let (config, cell, flag) = (config.clone(), cell.to_owned(), stop.clone());
        let thread = std::thread::Builder::new().name("trials".into()).spawn(move || {
            let ports = match Ports::open(&cell, &config) {
                Ok(p) => {
                    let _ = opened.send(Ok(()));
                    p
                }
                Err(e) => {
                    let _ = opened.send(Err(e));
                    return Ok(Vec::new());
                }
            };
            let reports = run_trials(&config, &ports, trials, &run_dir, log, &flag);
            done.store(true, Ordering::Release);
            reports
        })?;
        result.recv().map_err(|_| anyhow::anyhow!("the trial runner ended before it opened its ports"))??;
        Ok(TrialRunner { thread: Some(thread), stop })
    }

    /// The reports of the trials run (stops the runner first if it still runs).
    pub fn finish(mut self) -> anyhow::Result<Vec<Value>> {
        self.stop.store(true, Ordering::Release);
        let thread = self.thread.take().context("the trial runner was already finished")?;
        thread.join().map_err(|_| anyhow::anyhow!("the trial runner panicked"))?
    }
}

fn run_trials(config: &CellConfig, ports: &Ports, trials: u32, run_dir: &std::path::Path, mut log: RunLog, stop: &AtomicBool) -> anyhow::Result<Vec<Value>> {
    let mut seen = Seen::default();
    let mut moves = TrialArmMoves::new(config);
    let mut reports = Vec::new();
    for k in 1..=trials as u64 {
        if stop.load(Ordering::Acquire) {
            break;
        }
        if k > 1 {
            reset_simulated_arms(ports, &mut seen, stop).with_context(|| format!("resetting the simulated cell before trial {k}"))?;
        }
        let mut trial = Trial::new(k, config, StepTimeouts::from_config(&config.trial), clock::monotonic_ns());
        log.append(&json!({ "event": "trial_start", "trial": k }))?;
        let mut printed = 0;
        while !trial.is_done() && !stop.load(Ordering::Acquire) {
            observe(ports, config, &mut seen, *trial.state() == TrialState::Running(Step::Capture))?;
            record_candidates(ports, &trial, &seen.sources, &mut log)?;
            moves.tick(&seen.arms, &ports.commands);
            let now = clock::monotonic_ns();
            let o = Observations {
                now_ns: now,
                arms: [seen.arms[0].as_ref(), seen.arms[1].as_ref()],
                grasp: seen.grasp.as_ref(),
                frame: seen.frame.as_ref(),
                located: seen.located.as_ref(),
                motion: moves.report(),
            };
            for action in trial.tick(&o) {
                act(ports, &mut seen, &mut moves, action, &mut log)?;
            }
            for s in &trial.steps()[printed..] {
                println!("trial {k}/{trials} {:<13} {:<6} {:>8.1} ms  {}", s.step, if s.ok { "ok" } else { "FAILED" }, s.duration_ms, s.detail);
            }
            printed = trial.steps().len();
            std::thread::sleep(TICK);
        }
        safe_pose::arms_to_rest(ports, &mut seen, &mut moves, k, &mut log)?;
        (seen.locate, seen.located) = (None, None);
        let report = trial.report(clock::monotonic_ns());
        write_grasp_pose(run_dir, k, &report)?;
        if let Some(dir) = write_result_observation(run_dir, k, &report, &seen)? {
            log.append(&json!({ "event": "result_observation", "trial": k, "dir": dir.display().to_string() }))?;
        }
        seen.result = None;
        if report["outcome"] == "failed" {
            safe_pose::right_arm_home(config, ports, &mut seen, &mut moves, k, &mut log, stop)?;
        }
        reports.push(report);
    }
    // Leave the planner idle: a planner restarted later reads this, not a grasp.
    send_trial(ports, &mut seen.sequence, trials as u64, TrialCommandKind::Abort)?;
    Ok(reports)
}

fn observe_arms(ports: &Ports, seen: &mut Seen) -> anyhow::Result<()> {
    for (slot, sub) in seen.arms.iter_mut().zip(&ports.states) {
        while let Some(sample) = sub.receive().context("receiving arm state")? {
            match sample.payload().validate() {
                Ok(()) => *slot = Some(*sample.payload()),
                Err(e) => tracing::debug!("arm state rejected: {e}"),
            }
        }
    }
    Ok(())
}

fn observe(ports: &Ports, config: &CellConfig, seen: &mut Seen, keep_pixels: bool) -> anyhow::Result<()> {
    // A restarted planner gets the current trial command from the history, which
    // iceoryx2 delivers when the publisher updates its connections.
    ports.trials.update_connections().map_err(|e| anyhow::anyhow!("trial command connections: {e:?}"))?;
    observe_arms(ports, seen)?;
    while let Some(sample) = ports.grasp.receive().context("receiving grasp status")? {
        match sample.payload().validate() {
            Ok(_) => seen.grasp = Some(*sample.payload()),
            Err(e) => tracing::warn!("grasp status rejected: {e}"),
        }
    }
    if let Some(newest) = receive_newest_frame(&ports.frames)? {
        if let Ok(view) = newest.view() {
            let h = view.header;
            seen.frame = Some(FrameSeen { sequence: h.header.sequence, stamp_monotonic_ns: h.header.stamp_monotonic_ns, source: h.source.as_str().to_owned() });
            if seen.sources.back().is_none_or(|(sequence, _)| *sequence != h.header.sequence) {
                if seen.sources.len() == FRAME_SOURCES_KEPT {
                    seen.sources.pop_front();
                }
                seen.sources.push_back((h.header.sequence, h.source.as_str().to_owned()));
            }
            if let Some((request, target, _)) = seen.locate.filter(|(_, _, after_ns)| h.header.stamp_monotonic_ns > *after_ns) {
                let result = match &seen.arms[ArmId::Right.index()] {
                    Some(right) => {
                        let base = config.arms.right.base.to_isometry();
                        let tcp = base * nalgebra::Point3::from(right.base_from_tcp.translation());
                        crate::trial_locator::locate(target, &CameraFrame::from_view(&view), h.header.sequence, config, &tcp)
                    }
                    None => Err("no state of the right arm to look from".into()),
                };
                seen.located = Some(Located { request, result });
                seen.locate = None;
            }
            if keep_pixels {
                let kept = seen.result.get_or_insert_with(|| ResultFrame { sequence: 0, header: *h, rgb: Vec::new(), depth: Vec::new() });
                (kept.sequence, kept.header) = (h.header.sequence, *h);
                kept.rgb.clear();
                kept.rgb.extend_from_slice(view.rgb);
                kept.depth.clear();
                kept.depth.extend_from_slice(view.depth);
            }
        }
    }
    Ok(())
}

/// The candidate lists published while the trial's grasp step runs, into the record
/// (the planner chooses from these); lists at other times are passed over.
fn record_candidates(ports: &Ports, trial: &Trial, sources: &std::collections::VecDeque<(u64, String)>, log: &mut RunLog) -> anyhow::Result<()> {
    let grasping = *trial.state() == TrialState::Running(Step::Grasp);
    while let Some(sample) = ports.candidates.receive().context("receiving grasp candidates")? {
        if !grasping {
            continue;
        }
        let list = sample.payload();
        if let Err(e) = list.validate() {
            log.append(&json!({ "event": "candidates_rejected", "trial": trial.trial_id(), "reason": e.to_string() }))?;
            continue;
        }
        let best: Vec<Value> = list
            .as_slice()
            .iter()
            .take(RECORDED_CANDIDATES)
            .enumerate()
            .map(|(rank, c)| {
                let pose = transform_to_isometry(&c.world_from_grasp.column_major);
                let (roll, pitch, yaw) = pose.rotation.euler_angles();
                json!({
                    "rank": rank,
                    "pixel": c.pixel,
                    "confidence": c.confidence,
                    "position_world": [pose.translation.x, pose.translation.y, pose.translation.z],
                    "euler_xyz_world": [roll, pitch, yaw],
                })
            })
            .collect();
        log.append(&json!({
            "event": "candidates",
            "trial": trial.trial_id(),
            "frame_sequence": list.frame_sequence,
            "frame_source": sources.iter().find(|(sequence, _)| *sequence == list.frame_sequence).map(|(_, source)| source.as_str()),
            "count": list.as_slice().len(),
            "best": best,
        }))?;
    }
    Ok(())
}

fn act(ports: &Ports, seen: &mut Seen, moves: &mut TrialArmMoves, action: Action, log: &mut RunLog) -> anyhow::Result<()> {
    seen.sequence += 1;
    let sequence = &mut seen.sequence;
    let header = MessageHeader::now(*sequence);
    match action {
        Action::StartGrasp { trial_id } => send_trial(ports, sequence, trial_id, TrialCommandKind::Grasp)?,
        Action::AbortGrasp { trial_id } => send_trial(ports, sequence, trial_id, TrialCommandKind::Abort)?,
        Action::Locate { request, target, after_ns } => seen.locate = Some((request, target, after_ns)),
        Action::MoveArm { request, arm, goal } => {
            // A search in this tick may have taken a while: plan from the arms' newest states.
            observe_arms(ports, seen)?;
            moves.start(request, arm, &goal, &seen.arms, &ports.trajectories, &ports.commands);
        }
        Action::Gripper { arm, close } => {
            let command = if close {
                GripperCommand::new(header, GripperCommand::GRASP, 0.0, 0.05, 20.0)
            } else {
                GripperCommand::new(header, GripperCommand::MOVE, 0.08, 0.1, 0.0)
            };
            ports.grippers[arm.index()].send_copy(command).map_err(|e| anyhow::anyhow!("sending the {} gripper command: {e:?}", arm.name()))?;
        }
        Action::Stretch { params } => {
            for (publisher, p) in ports.commands.iter().zip(params) {
                let mut command = ArmCommand::new(header, ArmCommandKind::Stretch, CommandSource::Planner);
                command.stretch = p;
                publisher.send_copy(command).map_err(|e| anyhow::anyhow!("sending the stretch: {e:?}"))?;
            }
        }
        Action::Keepalive => {
            for publisher in &ports.commands {
                publisher
                    .send_copy(ArmCommand::new(header, ArmCommandKind::Keepalive, CommandSource::Planner))
                    .map_err(|e| anyhow::anyhow!("sending a keepalive: {e:?}"))?;
            }
        }
        Action::Record(record) => log.append(&record)?,
    }
    Ok(())
}

fn send_trial(ports: &Ports, sequence: &mut u64, trial_id: u64, kind: TrialCommandKind) -> anyhow::Result<()> {
    *sequence += 1;
    ports
        .trials
        .send_copy(TrialCommand::new(MessageHeader::now(*sequence), trial_id, kind))
        .map_err(|e| anyhow::anyhow!("sending the trial command: {e:?}"))?;
    Ok(())
}

/// Restarts the simulated arms and waits until both run again under new pids.
fn reset_simulated_arms(ports: &Ports, seen: &mut Seen, stop: &AtomicBool) -> anyhow::Result<()> {
    let deadline = Instant::now() + RESET_TIMEOUT;
    let pids = |ports: &Ports| -> anyhow::Result<Option<[u32; 2]>> {
        let mut latest = None;
        while let Some(sample) = ports.status.receive().context("receiving the supervisor status")? {
            latest = Some(*sample.payload());
        }
        Ok(latest.map(|s| {
            SIM_RESET_PROCESSES.map(|name| {
                s.as_slice().iter().find(|p| p.name.as_str() == name && p.state == ProcessRunState::Running as u32).map_or(0, |p| p.pid)
            })
        }))
    };
    let old = loop {
        if let Some(p) = pids(ports)?.filter(|p| p.iter().all(|&pid| pid != 0)) {
            break p;
        }
        anyhow::ensure!(Instant::now() < deadline && !stop.load(Ordering::Acquire), "the torque loops are not running");
        std::thread::sleep(TICK);
    };
    for pid in old {
        // SAFETY: kill(2) with a pid the supervisor reported as its running child.
        unsafe { libc::kill(pid as i32, libc::SIGTERM) };
    }
    println!("simulated cell reset: torque loops restarting (pids {} {})", old[0], old[1]);
    loop {
        if let Some(p) = pids(ports)?.filter(|p| p.iter().zip(&old).all(|(&new, &was)| new != 0 && new != was)) {
            tracing::info!(left = p[0], right = p[1], "simulated arms restarted");
            break;
        }
        anyhow::ensure!(Instant::now() < deadline && !stop.load(Ordering::Acquire), "the torque loops did not come back within {RESET_TIMEOUT:?}");
        std::thread::sleep(TICK);
    }
    seen.arms = [None, None];
    Ok(())
}

/// The trial's result frame as `trial_NNN/observation_result/` (SPEC §3's layout),
/// when the capture step took the frame the runner kept.
fn write_result_observation(run_dir: &std::path::Path, trial: u64, report: &Value, seen: &Seen) -> anyhow::Result<Option<PathBuf>> {
    let (Some(kept), Some(sequence)) = (&seen.result, report["details"]["result_frame"]["frame_sequence"].as_u64()) else { return Ok(None) };
    if kept.sequence != sequence {
        tracing::warn!(kept = kept.sequence, result = sequence, "the result frame's pixels were not kept; no observation_result written");
        return Ok(None);
    }
    let h = &kept.header;
    let pose = |t: &cell_contract::Transform| icra_dataset::Pose::from_isometry(&transform_to_isometry(&t.column_major));
    let joints = |arm: ArmId| seen.arms[arm.index()].map(|s| s.q.to_vec());
    let dir = run_dir.join(format!("trial_{trial:03}")).join(icra_dataset::layout::OBSERVATION_RESULT);
    let geometry = icra_dataset::Observation {
        dir: dir.clone(),
        intrinsics: icra_dataset::CameraIntrinsics { width: h.width, height: h.height, fx: h.intrinsics.fx, fy: h.intrinsics.fy, cx: h.intrinsics.cx, cy: h.intrinsics.cy },
        camera_pose_in_world: pose(&h.world_from_camera),
        arm_left_pose_in_world: pose(&h.world_from_arm_base[ArmId::Left.index()]),
        arm_right_pose_in_world: pose(&h.world_from_arm_base[ArmId::Right.index()]),
        arm_left_tcp_pose_in_world: pose(&h.world_from_tcp[ArmId::Left.index()]),
        arm_right_tcp_pose_in_world: pose(&h.world_from_tcp[ArmId::Right.index()]),
        arm_left_joints: joints(ArmId::Left),
        arm_right_joints: joints(ArmId::Right),
    };
    icra_dataset::write_observation(&dir, &geometry, &icra_dataset::ObservationImages { rgb: &kept.rgb, depth: &kept.depth })?;
    Ok(Some(dir))
}

/// The chosen grasp in the competition's schema (SPEC §3), beside the run log.
fn write_grasp_pose(run_dir: &std::path::Path, trial: u64, report: &Value) -> anyhow::Result<()> {
    let Some(pose) = report["details"]["grasp"]["pose_world"].as_object() else { return Ok(()) };
    let (p, e) = (&pose["position"], &pose["euler_xyz"]);
    let dir = run_dir.join(format!("trial_{trial:03}"));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let grasp = json!({
        "position_in_meters": { "x": p[0], "y": p[1], "z": p[2] },
        "rotation_euler_xyz_in_radians": { "roll": e[0], "pitch": e[1], "yaw": e[2] },
    });
    let path = dir.join("grasp_pose.json");
    std::fs::write(&path, serde_json::to_string_pretty(&grasp)? + "\n").with_context(|| format!("writing {}", path.display()))
}
