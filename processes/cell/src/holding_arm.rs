//! The supervisor's holding-arm service: moves the holding (left) arm when the
//! planner asks on `planner/holding_request` ([`motion_planner::HoldingArmMover`]),
//! answers on `supervisor/holding_status`, and feeds the move's trajectory
//! keepalives. It runs in its own thread of `cell up`, with its own iceoryx2 node,
//! so planning a move never delays the supervisor's keepalives and health checks;
//! a hung or dead supervisor still stops the arm (its keepalives stop).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::thread::JoinHandle;
use std::time::Duration;

use anyhow::Context;
use cell_config::CellConfig;
use cell_contract::{clock, ArmCommand, ArmCommandKind, ArmId, ArmState, CommandSource, HoldingMoveState, HoldingMoveStatus, JointTrajectory, MessageHeader};
use cell_ipc::{
    ArmCommandPublisher, ArmStateSubscriber, CellNode, HoldingRequestSubscriber, HoldingStatusPublisher, TrajectoryPublisher,
};
use collision_world::CollisionWorld;
use motion_planner::holding_move::STATE_MAX_AGE_NS;
use motion_planner::{HoldingArmMover, MoverOutput};

/// Period of the service's loop: requests, arm states, keepalives (well inside the
/// torque loop's command timeout).
const TICK: Duration = Duration::from_millis(10);

pub struct HoldingArmService {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

struct Ports {
    requests: HoldingRequestSubscriber,
    status: HoldingStatusPublisher,
    trajectory: TrajectoryPublisher,
    command: ArmCommandPublisher,
    states: [ArmStateSubscriber; 2],
    // Keeps the ports' node alive for the thread's lifetime.
    _node: CellNode,
}

impl Ports {
    fn open(cell: &str) -> anyhow::Result<Self> {
        let node = CellNode::create(cell, "supervisor_holding_arm")?;
        Ok(Self {
            requests: node.holding_request_subscriber()?,
            status: node.holding_status_publisher()?,
            trajectory: node.trajectory_publisher(ArmId::Left)?,
            command: node.arm_command_publisher(ArmId::Left)?,
            states: [node.arm_state_subscriber(ArmId::Left)?, node.arm_state_subscriber(ArmId::Right)?],
            _node: node,
        })
    }
}

impl HoldingArmService {
    /// Opens the ports (errors here stop `cell up` before it reports ready) and starts the thread.
    pub fn start(config: &CellConfig, cell: &str) -> anyhow::Result<Self> {
        let stop = Arc::new(AtomicBool::new(false));
        let (opened, result) = mpsc::channel();
        let (config, cell, stop_flag) = (config.clone(), cell.to_owned(), stop.clone());
        let thread = std::thread::Builder::new()
            .name("holding_arm".into())
            .spawn(move || {
                let ports = match Ports::open(&cell) {
                    Ok(p) => {
                        let _ = opened.send(Ok(()));
                        p
                    }
                    Err(e) => {
                        let _ = opened.send(Err(e));
                        return;
                    }
                };
                run(&ports, &config, &stop_flag);
            })
            .context("starting the holding-arm thread")?;
        result.recv().context("the holding-arm thread ended during start-up")?.context("opening the holding-arm service's ports")?;
        Ok(Self { stop, thread: Some(thread) })
    }
}

impl Drop for HoldingArmService {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn run(ports: &Ports, config: &CellConfig, stop: &AtomicBool) {
    let base_world = CollisionWorld::from_config(config);
    let mut mover = HoldingArmMover::new(config.planner.clone(), config.holding.clone());
    let mut trajectory = JointTrajectory::new_boxed();
    let mut latest: [Option<ArmState>; 2] = [None, None];
    let mut sequence = 0u64;
    while !stop.load(Ordering::Relaxed) {
        for (slot, sub) in latest.iter_mut().zip(&ports.states) {
            loop {
                match sub.receive() {
                    Ok(Some(sample)) => match sample.payload().validate() {
                        Ok(()) => *slot = Some(*sample.payload()),
                        Err(e) => tracing::debug!("holding arm: arm state rejected: {e}"),
                    },
                    Ok(None) => break,
                    Err(e) => {
                        tracing::warn!(error = ?e, "holding arm: receiving an arm state failed");
                        break;
                    }
                }
            }
        }
        let now = clock::monotonic_ns();
        let mut outputs = Vec::new();
        loop {
            let request = match ports.requests.receive() {
                Ok(Some(sample)) => *sample.payload(),
                Ok(None) => break,
                Err(e) => {
                    tracing::warn!(error = ?e, "holding arm: receiving a request failed");
                    break;
                }
            };
            let pose = match request.validate() {
                Ok(pose) => pose,
                Err(e) => {
                    tracing::warn!("holding-arm request rejected: {e}");
                    continue;
                }
            };
            tracing::info!(request_id = request.request_id, pose = pose.name(), "holding-arm move requested");
            let fresh = |s: &Option<ArmState>| s.filter(|s| s.header.age_ns(now) <= STATE_MAX_AGE_NS);
            match (fresh(&latest[0]), fresh(&latest[1])) {
                (Some(left), Some(right)) => {
                    outputs.extend(mover.on_request(request.request_id, pose, &base_world.with_arms_at(&left.q, &right.q), &left, now));
                }
                _ => outputs.push(MoverOutput::Status {
                    request_id: request.request_id,
                    pose,
                    state: HoldingMoveState::Failed,
                    duration_s: 0.0,
                    detail: "no fresh state of both arms (a torque loop down?)".into(),
                }),
            }
        }
        if let Some(left) = &latest[0] {
            outputs.extend(mover.on_tick(left, now));
        }
        for output in outputs {
            sequence += 1;
            match output {
                MoverOutput::Trajectory { id, points } => {
                    // The keepalive first, so the torque loop accepts the trajectory at once.
                    keepalive(&ports.command, sequence);
                    trajectory.header = MessageHeader::now(sequence);
                    trajectory.trajectory_id = id;
                    trajectory.count = points.len() as u32;
                    trajectory.points[..points.len()].copy_from_slice(&points);
                    match cell_ipc::send_trajectory(&ports.trajectory, &trajectory) {
                        Ok(()) => tracing::info!(id, points = points.len(), "holding-arm trajectory published"),
                        Err(e) => tracing::warn!("holding arm: publishing the trajectory failed: {e}"),
                    }
                }
                MoverOutput::Status { request_id, pose, state, duration_s, detail } => {
                    match state {
                        HoldingMoveState::Failed => tracing::warn!(request_id, pose = pose.name(), %detail, "holding-arm move failed"),
                        HoldingMoveState::Reached => tracing::info!(request_id, pose = pose.name(), "holding arm reached its pose"),
                        HoldingMoveState::Moving => tracing::debug!(request_id, pose = pose.name(), duration_s, "holding arm moving"),
                    }
                    let status = HoldingMoveStatus::new(MessageHeader::now(sequence), request_id, pose, state, duration_s, &detail);
                    if let Err(e) = ports.status.send_copy(status) {
                        tracing::warn!(error = ?e, "holding arm: publishing the status failed");
                    }
                }
            }
        }
        if mover.is_moving() {
            sequence += 1;
            keepalive(&ports.command, sequence);
        }
        std::thread::sleep(TICK);
    }
}

/// The move's trajectory keepalive (the role `CommandSource::Planner` names:
/// whoever publishes the arm's trajectory).
fn keepalive(publisher: &ArmCommandPublisher, sequence: u64) {
    let keepalive = ArmCommand::new(MessageHeader::now(sequence), ArmCommandKind::Keepalive, CommandSource::Planner);
    if let Err(e) = publisher.send_copy(keepalive) {
        tracing::warn!(error = ?e, "holding arm: keepalive failed");
    }
}
