//! Tools for the arm system tests: a recorder of every arm state (on its own
//! thread, iceoryx2 ports are per thread), a stand-in planner that publishes
//! trajectories and keepalives, and a config with only the arms enabled.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use cell_contract::{ArmCommand, ArmCommandKind, ArmId, ArmState, CommandSource, JointTrajectory, MessageHeader, TrajectoryPoint};
use cell_ipc::{ArmCommandPublisher, CellNode, TrajectoryPublisher};

/// Records every state an arm publishes, in order.
pub struct ArmWatch {
    states: Arc<Mutex<Vec<ArmState>>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl ArmWatch {
    pub fn start(cell: &str, arm: ArmId) -> Self {
        let states = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let (cell, s, st) = (cell.to_owned(), states.clone(), stop.clone());
        let thread = std::thread::spawn(move || {
            let node = CellNode::create(&cell, &format!("watch-{}-{}", arm.name(), std::process::id())).expect("watch node");
            let sub = node.arm_state_subscriber(arm).expect("arm state subscriber");
            while !st.load(Ordering::Relaxed) {
                while let Ok(Some(sample)) = sub.receive() {
                    s.lock().unwrap().push(*sample.payload());
                }
                std::thread::sleep(Duration::from_millis(2));
            }
        });
        Self { states, stop, thread: Some(thread) }
    }

    pub fn snapshot(&self) -> Vec<ArmState> {
        self.states.lock().unwrap().clone()
    }

    pub fn latest(&self) -> Option<ArmState> {
        self.states.lock().unwrap().last().copied()
    }

    /// Waits until the newest state satisfies `done`.
    pub fn wait_until(&self, limit: Duration, what: &str, mut done: impl FnMut(&ArmState) -> bool) -> ArmState {
        let start = Instant::now();
        loop {
            if let Some(s) = self.latest() {
                if done(&s) {
                    return s;
                }
            }
            assert!(
                start.elapsed() < limit,
                "{what}: not reached within {limit:?}; last state {:?}",
                self.latest().map(|s| (s.tick, s.mode, cell_contract::arm_faults::names(s.fault_flags).collect::<Vec<_>>()))
            );
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

impl Drop for ArmWatch {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// A stand-in for the planner (and, when asked, the supervisor) of one arm.
pub struct TestPlanner {
    _node: CellNode,
    arm: ArmId,
    trajectories: TrajectoryPublisher,
    commands: ArmCommandPublisher,
    sequence: u64,
}

impl TestPlanner {
    pub fn new(cell: &str, arm: ArmId) -> Self {
        let node = CellNode::create(cell, &format!("test-planner-{}-{}", arm.name(), std::process::id())).expect("planner node");
        let trajectories = node.trajectory_publisher(arm).expect("trajectory publisher");
        let commands = node.arm_command_publisher(arm).expect("command publisher");
        Self { _node: node, arm, trajectories, commands, sequence: 0 }
    }

    pub fn command(&mut self, kind: ArmCommandKind, source: CommandSource) {
        let c = ArmCommand::new(MessageHeader::now(self.sequence), kind, source);
        self.sequence += 1;
        self.commands.send_copy(c).unwrap_or_else(|e| panic!("{} command: {e:?}", self.arm.name()));
    }

    /// Publishes `points` as trajectory `id`, stamped `age` in the past.
    pub fn send(&mut self, id: u64, points: &[TrajectoryPoint], age: Duration) {
        self.command(ArmCommandKind::Keepalive, CommandSource::Planner);
        let mut t = JointTrajectory::new_boxed();
        let now = cell_contract::clock::monotonic_ns();
        t.header = MessageHeader::new(self.sequence, now.saturating_sub(age.as_nanos() as u64));
        t.trajectory_id = id;
        t.count = points.len() as u32;
        t.points[..points.len()].copy_from_slice(points);
        cell_ipc::send_trajectory(&self.trajectories, &t).expect("trajectory send");
    }
}

/// rt_config/cell.toml with camera, inference and planner disabled, written into
/// `dir`: arm tests then share the machine only with the arms.
pub fn arms_only_config(dir: &Path) -> PathBuf {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../rt_config/cell.toml");
    let text = std::fs::read_to_string(&shipped).expect("rt_config/cell.toml");
    let text = text
        .replacen("binary = \"cell-camera\"\nargs = []\nenabled = true", "binary = \"cell-camera\"\nargs = []\nenabled = false", 1)
        .replace("name = \"inference\"\n", "name = \"inference\"\nenabled = false\n")
        .replace("name = \"planner\"\n", "name = \"planner\"\nenabled = false\n");
    // The reflex itself is tested on the simulated arm (fr3_hardware), not here.
    // No camera, so no steps i-ii: the cloth starts held (`cell up` asks for one grasp).
    let text = crate::replay_camera(crate::tolerate_vm_stalls(text));
    let path = dir.join("cell.toml");
    std::fs::write(&path, text).expect("writing the test config");
    path
}
