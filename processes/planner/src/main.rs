//! `cell-planner`: Algorithm 1 (SPEC §1) as a process. Wiring only: ports, the
//! world as measured (both arms, the cloth from the newest depth image), the
//! [`motion_planner::TrialAttempt`] of the trial the supervisor asked for on
//! `supervisor/trial` (one grasp attempt each; `cell up` asks for one at start, the
//! trial sequencer of `cell demo` one per trial), its status on
//! `planner/grasp_status`, planner keepalives while the grasping arm moves,
//! requests to the supervisor to move the holding arm, heartbeats.

use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use cell_contract::{
    clock, ArmCommand, ArmCommandKind, ArmId, ArmState, CommandSource, DepthSource, GraspAttemptState, GraspAttemptStatus, GraspCandidates, HealthEvent,
    HoldingMoveRequest, JointTrajectory, MessageHeader, TrialCommandKind,
};
use cell_ipc::{drain_frames, ArmCommandPublisher, CellNode, HealthCounters, HealthReporter};
use cell_process::{systemd, ProcessArgs};
use clap::Parser;
use collision_world::{cloth_from_depth, CollisionWorld, DepthSnapshot};
use iceoryx2_bb_posix::signal::SignalHandler;
use cell_contract::transform_conversion::transform_to_isometry;
use motion_planner::{TaskOutput, TaskState, TrialAttempt};

/// Period of the planner's loop: arm states, candidates, keepalives (well inside
/// the torque loop's command timeout).
const TICK: Duration = Duration::from_millis(10);
/// Arm states older than this are no basis for a plan (the torque loops publish at 1 kHz).
const ARM_STATE_MAX_AGE_NS: u64 = 100_000_000;
/// The attempt's status is re-sent this often while it runs (and on every change).
const STATUS_PERIOD: Duration = Duration::from_millis(500);

#[derive(Parser)]
#[command(about = "Turns grasp candidates into the grasping arm's motion (Algorithm 1)")]
struct Args {
    #[command(flatten)]
    process: ProcessArgs,
}

fn main() -> ExitCode {
    cell_process::run_main("planner", || run(Args::parse()).map_err(|e| format!("{e:#}")))
}

fn run(args: Args) -> anyhow::Result<()> {
    let (loaded, cell) = args.process.load().map_err(anyhow::Error::msg)?;
    let config = &loaded.config;
    let node = CellNode::create(&cell, "planner")?;
    let mut health = HealthReporter::new(node.health_publisher(&cell_process::health_qos(config))?, "planner");
    let mut counters = HealthCounters::default();
    health.event(HealthEvent::Started, &counters, "")?;

    let with_cloth = config.process("planner").is_some_and(|p| p.subscribes.iter().any(|s| s == "camera/frame"));
    let frames = if with_cloth { Some(node.frame_subscriber(&cell_process::frame_qos(config))?) } else { None };
    let candidates = node.candidates_subscriber()?;
    let states = [node.arm_state_subscriber(ArmId::Left)?, node.arm_state_subscriber(ArmId::Right)?];
    // The grasping arm is the planner's; the holding arm is the supervisor's, moved on request.
    let grasp_trajectory = node.trajectory_publisher(ArmId::Right)?;
    let grasp_command = node.arm_command_publisher(ArmId::Right)?;
    let holding_requests = node.holding_request_publisher()?;
    let holding_status = node.holding_status_subscriber()?;
    let trial_commands = node.trial_command_subscriber()?;
    let grasp_status = node.grasp_status_publisher()?;
    let base_world = CollisionWorld::from_config(config);
    let cloth_config = config.world.cloth.clone();
    let mut attempt: Option<TrialAttempt> = None;
    let (mut last_status, mut last_status_at) = (None::<(u64, u32, String)>, Instant::now());
    let mut trajectory = JointTrajectory::new_boxed();
    let mut latest: [Option<ArmState>; 2] = [None, None];
    let mut depth: Option<DepthSnapshot> = None;
    let mut warned_synthetic = false;
    let mut sequence = 0u64;
    let mut next_heartbeat = Instant::now();
    systemd::ready();
    tracing::info!(cell, with_cloth, "planner waiting for a grasp attempt on supervisor/trial");

    while !SignalHandler::termination_requested() {
        while let Some(sample) = trial_commands.receive().context("receiving trial commands")? {
            let command = *sample.payload();
            match command.validate() {
                Ok(TrialCommandKind::Grasp) if attempt.as_ref().map(TrialAttempt::trial_id) != Some(command.trial_id) => {
                    tracing::info!(trial = command.trial_id, "grasp attempt requested");
                    attempt = Some(TrialAttempt::new(command.trial_id, config.planner.clone(), &config.holding, clock::monotonic_ns(), command.header.stamp_monotonic_ns));
                }
                Ok(TrialCommandKind::Grasp) => {}
                Ok(TrialCommandKind::Abort) => {
                    if attempt.as_ref().is_some_and(|a| a.trial_id() == command.trial_id && !matches!(a.state(), TaskState::Finished(_))) {
                        tracing::warn!(trial = command.trial_id, "grasp attempt aborted by the supervisor");
                        sequence += 1;
                        let status = GraspAttemptStatus::new(MessageHeader::now(sequence), command.trial_id, GraspAttemptState::Failed, "aborted by the supervisor");
                        grasp_status.send_copy(status).map_err(|e| anyhow::anyhow!("sending the grasp status: {e:?}"))?;
                    }
                    attempt = None;
                    last_status = None;
                }
                Err(e) => tracing::warn!("trial command rejected: {e}"),
            }
        }
        for (slot, sub) in latest.iter_mut().zip(&states) {
            while let Some(sample) = sub.receive().context("receiving arm state")? {
                match sample.payload().validate() {
                    Ok(()) => *slot = Some(*sample.payload()),
                    Err(e) => {
                        counters.rejected += 1;
                        tracing::debug!("arm state rejected: {e}");
                    }
                }
            }
        }
        // The cloth matters only when candidates are awaited; other frames are just
        // drained, and a cloth seen before a holding move is forgotten.
        let awaiting = attempt.as_ref().is_some_and(|a| matches!(a.state(), TaskState::AwaitingCandidates { .. }));
        if !awaiting {
            depth = None;
        }
        if let Some(frames) = &frames {
            let drained = drain_frames(
                frames,
                |frame| {
                    if !awaiting {
                        return;
                    }
                    // A synthetic plane (a replayed sample without a depth map) is no
                    // cloth: as an obstacle it would be a wall through the grasp point.
                    if DepthSource::from_raw(frame.header.depth_source) != Some(DepthSource::Measured) {
                        if !warned_synthetic {
                            tracing::warn!(sequence = frame.header.header.sequence, "frame depth is synthetic: planning without the cloth until measured depth arrives");
                            warned_synthetic = true;
                        }
                        depth = None;
                        return;
                    }
                    warned_synthetic = false;
                    let world_from_camera = transform_to_isometry(&frame.header.world_from_camera.column_major);
                    depth = Some(DepthSnapshot::from_frame(frame, world_from_camera, cloth_config.pixel_stride as usize));
                },
                |reason| tracing::warn!(%reason, "frame rejected"),
            );
            if let Err(e) = drained {
                tracing::warn!("{e}");
            }
        }
        let mut outputs = Vec::new();
        // States first: whether the arms are ready decides what candidates may start.
        if let (Some(left), Some(right), Some(a)) = (&latest[0], &latest[1], attempt.as_mut()) {
            outputs.extend(a.task().on_arm_states(left, right, clock::monotonic_ns()));
        }
        while let Some(sample) = holding_status.receive().context("receiving holding-arm status")? {
            match (sample.payload().validate(), attempt.as_mut()) {
                (Ok(_), Some(a)) => outputs.extend(a.task().on_holding_status(sample.payload(), clock::monotonic_ns())),
                (Ok(_), None) => {}
                (Err(e), _) => tracing::warn!("holding-arm status rejected: {e}"),
            }
        }
        // Only the newest valid list counts: a selection takes up to the time budget,
        // and older lists would only delay the heartbeats.
        let mut newest: Option<GraspCandidates> = None;
        while let Some(sample) = candidates.receive().context("receiving candidates")? {
            let list = sample.payload();
            counters.received += 1;
            counters.last_sequence = list.frame_sequence;
            match list.validate() {
                Ok(()) => newest = Some(*list),
                Err(e) => {
                    counters.rejected += 1;
                    tracing::warn!("candidates rejected: {e}");
                }
            }
        }
        if let (Some(list), Some(a)) = (newest, attempt.as_mut()) {
            let now = clock::monotonic_ns();
            let fresh = |s: &Option<ArmState>| s.filter(|s| s.header.age_ns(now) <= ARM_STATE_MAX_AGE_NS);
            match (fresh(&latest[0]), fresh(&latest[1])) {
                (Some(left), Some(right)) => {
                    let mut world = base_world.with_arms_at(&left.q, &right.q);
                    if let Some(d) = &depth {
                        let cloth = cloth_from_depth(&d.image(), &cloth_config, &[world.posed_arm(ArmId::Left), world.posed_arm(ArmId::Right)]);
                        world.set_cloth(cloth);
                    }
                    outputs.extend(a.on_candidates(&world, &list, now));
                }
                _ => tracing::warn!("candidates skipped: no fresh state of both arms (a torque loop down?)"),
            }
        }
        for output in outputs {
            match output {
                TaskOutput::Trajectory { id, points } => {
                    keepalive(&grasp_command, &mut sequence)?;
                    sequence += 1;
                    trajectory.header = MessageHeader::now(sequence);
                    trajectory.trajectory_id = id;
                    trajectory.count = points.len() as u32;
                    trajectory.points[..points.len()].copy_from_slice(&points);
                    cell_ipc::send_trajectory(&grasp_trajectory, &trajectory)?;
                    tracing::info!(id, points = points.len(), "grasp trajectory published");
                }
                TaskOutput::HoldingMove { request_id, pose } => {
                    sequence += 1;
                    holding_requests
                        .send_copy(HoldingMoveRequest::new(MessageHeader::now(sequence), request_id, pose))
                        .map_err(|e| anyhow::anyhow!("sending the holding-arm request: {e:?}"))?;
                    tracing::info!(request_id, pose = pose.name(), "holding-arm move requested from the supervisor");
                }
                TaskOutput::Report { warning: false, message } => tracing::info!("{message}"),
                TaskOutput::Dropped { step, index, confidence, reason } => tracing::info!("{}", TaskOutput::dropped_line(step, index, confidence, &reason)),
                TaskOutput::Report { warning: true, message } => {
                    tracing::warn!("{message}");
                    health.event(HealthEvent::Warning, &counters, &message)?;
                }
            }
        }
        if let Some(a) = attempt.as_mut() {
            if a.task().executing_grasp() {
                keepalive(&grasp_command, &mut sequence)?;
            }
            sequence += 1;
            let status = a.status(MessageHeader::now(sequence));
            let key = (status.trial_id, status.state, status.detail.as_str().to_owned());
            if last_status.as_ref() != Some(&key) || last_status_at.elapsed() >= STATUS_PERIOD {
                grasp_status.send_copy(status).map_err(|e| anyhow::anyhow!("sending the grasp status: {e:?}"))?;
                (last_status, last_status_at) = (Some(key), Instant::now());
            }
        }
        if Instant::now() >= next_heartbeat {
            cell_process::heartbeat(&mut health, &counters);
            next_heartbeat += config.supervisor.heartbeat_period();
        }
        std::thread::sleep(TICK);
    }
    systemd::stopping();
    tracing::info!(state = ?attempt.as_ref().map(|a| a.state().clone()), "planner stopping");
    Ok(())
}

fn keepalive(publisher: &ArmCommandPublisher, sequence: &mut u64) -> anyhow::Result<()> {
    *sequence += 1;
    publisher
        .send_copy(ArmCommand::new(MessageHeader::now(*sequence), ArmCommandKind::Keepalive, CommandSource::Planner))
        .map_err(|e| anyhow::anyhow!("sending a planner keepalive: {e:?}"))?;
    Ok(())
}
