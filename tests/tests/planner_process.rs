//! The planner process in a running cell: candidates published on
//! inference/candidates (by the test, a replay tool, or the inference process),
//! the planner runs Algorithm 1, the simulated arms move. Where camera and
//! inference are off, the planner plans without the cloth.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use cell_contract::{ArmId, ArmMode, ArmState, GraspAttemptState, GraspCandidates, HoldingMoveState, HoldingPose, MessageHeader};
use cell_system_tests::{arms_only_config, unique_cell, ArmWatch, RunningCell};
use motion_planner::benchmark_scene::{candidate, sheet_grasp, standard_grasps};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Arms and planner only; the planner without camera/frame.
fn planner_config(dir: &Path) -> PathBuf {
    let path = arms_only_config(dir);
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replacen("name = \"planner\"\nenabled = false\n", "name = \"planner\"\n", 1);
    let text = text.replacen(
        "subscribes = [\"supervisor/trial\", \"inference/candidates\", \"arm/left/state\", \"arm/right/state\", \"camera/frame\", \"supervisor/holding_status\"]",
        "subscribes = [\"supervisor/trial\", \"inference/candidates\", \"arm/left/state\", \"arm/right/state\", \"supervisor/holding_status\"]",
        1,
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// Publishes `poses` as a fresh candidate list every 200 ms until `done`.
fn publish_until(cell: &str, poses: &[Isometry3<f64>], limit: Duration, mut done: impl FnMut() -> bool) {
    let node = cell_ipc::CellNode::create(cell, &format!("test-inference-{}", std::process::id())).unwrap();
    let publisher = node.candidates_publisher().unwrap();
    let start = Instant::now();
    let mut frame = 1;
    while !done() {
        let header = MessageHeader::now(frame);
        let mut list = GraspCandidates::new(header, frame, header.stamp_monotonic_ns);
        for (i, p) in poses.iter().enumerate() {
            list.push(candidate(p, 0.9 - 0.1 * i as f64));
        }
        publisher.send_copy(list).unwrap();
        frame += 1;
        assert!(start.elapsed() < limit, "not done within {limit:?}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// One cell at a time: two cells' four 1 kHz loops would share the two cores.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn start_cell(tag: &str) -> (RunningCell, cell_config::CellConfig, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let config = planner_config(dir.path());
    let cfg = cell_config::load_file(&config).unwrap().config;
    let mut cell = RunningCell::start(&unique_cell(tag), &["--config", &config.display().to_string()]);
    cell.wait_all_running(Duration::from_secs(20));
    (cell, cfg, dir)
}

#[test]
fn the_planner_executes_the_best_feasible_candidate() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (cell, cfg, _dir) = start_cell("planner-grasp");
    let right = ArmWatch::start(&cell.name, ArmId::Right);
    let out_of_reach = Isometry3::from_parts(Translation3::new(0.0, 0.9, 0.3), UnitQuaternion::identity());
    let grasp = standard_grasps()[7];
    publish_until(&cell.name, &[out_of_reach, grasp], Duration::from_secs(40), || {
        right.latest().is_some_and(|s| s.completed_trajectory_id != 0 && s.mode == ArmMode::Holding as u32)
    });
    let end = right.latest().unwrap();
    assert_eq!(end.fault_flags, 0);
    // The TCP is at the grasp, moved grasp_depth_m along the grasp z-axis.
    let tcp = cfg.arms.right.base.to_isometry() * cell_contract::transform_conversion::transform_to_isometry(&end.base_from_tcp.column_major);
    let target = grasp.translation.vector + grasp.rotation * Vector3::new(0.0, 0.0, cfg.planner.grasp_depth_m);
    let miss = (tcp.translation.vector - target).norm();
    assert!(miss < 0.005, "TCP {miss:.4} m from the grasp");
}

/// (pose, state) of the holding-arm statuses the supervisor published since the last call.
fn holding_statuses(subscriber: &cell_ipc::HoldingStatusSubscriber) -> Vec<(HoldingPose, HoldingMoveState)> {
    let mut out = Vec::new();
    while let Some(sample) = subscriber.receive().unwrap() {
        let s = sample.payload();
        out.push((HoldingPose::from_raw(s.pose).unwrap(), s.validate().unwrap()));
    }
    out
}

#[test]
fn with_nothing_feasible_the_supervisor_moves_the_holding_arm_to_q_near_and_q_far_then_the_planner_reports_failure() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (mut cell, cfg, _dir) = start_cell("planner-retry");
    let left = ArmWatch::start(&cell.name, ArmId::Left);
    let right = ArmWatch::start(&cell.name, ArmId::Right);
    let node = cell_ipc::CellNode::create(&cell.name, "test-holding-status").unwrap();
    let statuses = node.holding_status_subscriber().unwrap();
    let in_table = sheet_grasp(-0.1, 0.0, -std::f64::consts::FRAC_PI_2);
    let name = cell.name.clone();
    let failure = |s: &cell_contract::SupervisorStatus| {
        s.as_slice().iter().find(|p| p.name.as_str() == "planner" && p.detail.as_str().contains("grasp failed")).map(|p| p.detail.as_str().to_owned())
    };
    let mut reported = None;
    let mut seen = Vec::new();
    publish_until(&name, &[in_table], Duration::from_secs(60), || {
        seen.extend(holding_statuses(&statuses));
        reported = reported.take().or_else(|| cell.status().and_then(|s| failure(&s)));
        reported.is_some()
    });
    let reported = reported.unwrap();
    assert!(reported.contains("no feasible candidate at q_default, q_near or q_far"), "{reported}");
    // The holding arm visited q_near, then stopped at q_far.
    let states = left.snapshot();
    let near = |q: &[f64; 7], target: &[f64; 7]| (0..7).all(|j| (q[j] - target[j]).abs() < 5e-3);
    let at_near = states.iter().position(|s| near(&s.q, &cfg.holding.q_near)).expect("the holding arm never reached q_near");
    assert!(states[at_near..].iter().any(|s| near(&s.q, &cfg.holding.q_far)), "the holding arm never reached q_far after q_near");
    let end = left.latest().unwrap();
    assert!(near(&end.q, &cfg.holding.q_far) && end.fault_flags == 0);
    // The grasping arm never moved.
    assert!(right.snapshot().iter().all(|s| s.trajectory_id == 0));
    // Both moves were the supervisor's, asked for by the planner.
    for pose in [HoldingPose::Near, HoldingPose::Far] {
        assert!(seen.contains(&(pose, HoldingMoveState::Moving)) && seen.contains(&(pose, HoldingMoveState::Reached)), "{pose:?}: {seen:?}");
    }
}

#[test]
fn killing_the_planner_mid_holding_move_leaves_the_move_to_the_supervisor() {
    use cell_contract::ProcessRunState;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (mut cell, cfg, _dir) = start_cell("planner-kill-holding");
    let left = ArmWatch::start(&cell.name, ArmId::Left);
    let in_table = sheet_grasp(-0.1, 0.0, -std::f64::consts::FRAC_PI_2);
    let name = cell.name.clone();
    let planner = cell.process("planner").filter(|p| p.state == ProcessRunState::Running as u32).expect("planner running").pid;
    // Nothing feasible at q_default: the planner asks for q_near; kill it once the arm moves.
    publish_until(&name, &[in_table], Duration::from_secs(20), || left.latest().is_some_and(|s| s.mode == ArmMode::Tracking as u32));
    unsafe { libc::kill(planner as i32, libc::SIGKILL) };
    // The move goes on without the planner and ends at q_near, fault-free.
    let end = left.wait_until(Duration::from_secs(30), "holding arm at q_near", |s| {
        s.mode == ArmMode::Holding as u32 && (0..7).all(|j| (s.q[j] - cfg.holding.q_near[j]).abs() < 5e-3)
    });
    assert_eq!(end.fault_flags, 0);
    assert_ne!(end.completed_trajectory_id, 0);
}

#[test]
fn the_shipped_cell_executes_a_grasp_the_model_detected() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // The whole shipped graph: replay camera (synthetic depth: the planner plans
    // without the cloth), inference with the shipped models, planner, both arms.
    let dir = tempfile::tempdir().unwrap();
    let config = cell_system_tests::shipped_config(dir.path(), |t| cell_system_tests::replay_camera(cell_system_tests::tolerate_vm_stalls(t)));
    let mut cell = RunningCell::start(&unique_cell("planner-model"), &["--config", &config.display().to_string()]);
    let right = ArmWatch::start(&cell.name, ArmId::Right);
    let node = cell_ipc::CellNode::create(&cell.name, &format!("test-grasp-status-{}", std::process::id())).unwrap();
    let status = node.grasp_status_subscriber().unwrap();
    cell.wait_all_running(Duration::from_secs(30));
    let start = Instant::now();
    let mut last = None;
    let (end, chosen) = loop {
        while let Some(s) = status.receive().unwrap() {
            s.validate().unwrap();
            last = Some(*s);
        }
        let done = last.filter(|s| s.state == GraspAttemptState::Succeeded as u32);
        // At rest: the impedance controller's last settling, slower on a loaded machine, is not a placement error.
        let settled = |s: &ArmState| s.completed_trajectory_id != 0 && s.mode == ArmMode::Holding as u32 && s.dq.iter().all(|v| v.abs() < 0.01);
        if let (Some(chosen), Some(end)) = (done, right.latest().filter(settled)) {
            break (end, chosen);
        }
        assert!(start.elapsed() < Duration::from_secs(40), "no grasp motion completed; planner status {:?}", last.map(|s| s.detail));
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(end.fault_flags, 0);
    assert_eq!((chosen.trial_id, end.completed_trajectory_id), (1, chosen.trajectory_id), "`cell up` asks for trial 1");
    assert!(chosen.frame_sequence > 0 && chosen.confidence > 0.0);
    // At the detected grasp the planner reports, deepened by planner.grasp_depth_m.
    let cfg = cell_config::load_embedded_default().unwrap().config;
    let tcp = cfg.arms.right.base.to_isometry() * cell_contract::transform_conversion::transform_to_isometry(&end.base_from_tcp.column_major);
    let g = cell_contract::transform_conversion::transform_to_isometry(&chosen.world_from_grasp.column_major);
    let target = g.translation.vector + g.rotation * Vector3::new(0.0, 0.0, cfg.planner.grasp_depth_m);
    let error = (tcp.translation.vector - target).norm();
    let reference = cfg.arms.right.base.to_isometry() * fr3_model::tcp_pose(&end.q_desired);
    let lag = (0..7).map(|j| (end.q[j] - end.q_desired[j]).abs()).fold(0.0, f64::max);
    assert!(
        error < 0.005,
        "TCP {error:.4} m from the chosen detected grasp; the reference is {:.4} m from it, the joints at most {lag:.4} rad from the reference; \
         q {:?}, q_desired {:?}, external force {:?} N",
        (reference.translation.vector - target).norm(),
        end.q,
        end.q_desired,
        end.force_tcp_n
    );
}

/// The shipped description with inference off (the replay camera stays on), in `dir`.
/// The shipped cell without the model; a test of the planner, so VM stalls of the
/// torque loops are tolerated (as in the other cells of this file).
fn without_inference(dir: &Path) -> PathBuf {
    cell_system_tests::shipped_config(dir, |text| {
        cell_system_tests::replay_camera(cell_system_tests::tolerate_vm_stalls(text)).replace("name = \"inference\"\n", "name = \"inference\"\nenabled = false\n")
    })
}

#[test]
fn the_cell_executes_a_replayed_annotated_grasp() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // Replay camera (synthetic depth: no cloth), planner, both torque loops; the
    // candidates come from `cell candidates` instead of the model.
    let dir = tempfile::tempdir().unwrap();
    let config = without_inference(dir.path());
    let mut cell = RunningCell::start(&unique_cell("planner-dataset"), &["--config", &config.display().to_string()]);
    cell.wait_all_running(Duration::from_secs(30));
    let right = ArmWatch::start(&cell.name, ArmId::Right);
    let dataset = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/icra2024");
    let mut tool = std::process::Command::new(cell_system_tests::bin("cell"))
        .args(["candidates", "--name", &cell.name, "--dataset", &dataset.display().to_string(), "--count", "100"])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let end = right.wait_until(Duration::from_secs(30), "a grasp motion completed", |s| s.completed_trajectory_id != 0 && s.mode == ArmMode::Holding as u32);
    let _ = tool.kill();
    let _ = tool.wait();
    assert_eq!(end.fault_flags, 0);
    // At one of the samples' annotated grasps (the first feasible one), deepened.
    let cfg = cell_config::load_embedded_default().unwrap().config;
    let tcp = cfg.arms.right.base.to_isometry() * cell_contract::transform_conversion::transform_to_isometry(&end.base_from_tcp.column_major);
    let nearest = (0..10)
        .filter_map(|i| icra_dataset::read_grasp(&dataset.join(format!("sample_{i:06}/grasp"))).ok())
        .map(|g| {
            let pose = g.pose_in_world.to_isometry();
            let target = pose.translation.vector + pose.rotation * Vector3::new(0.0, 0.0, cfg.planner.grasp_depth_m);
            (tcp.translation.vector - target).norm()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(nearest < 0.005, "TCP {nearest:.4} m from the nearest annotated grasp");
}

#[test]
fn killing_the_planner_mid_grasp_stops_the_arm_and_the_restarted_planner_finishes_after_a_clear() {
    use cell_contract::{arm_faults, ProcessRunState};
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (mut cell, _cfg, dir) = start_cell("planner-kill");
    let config = dir.path().join("cell.toml").display().to_string();
    let right = ArmWatch::start(&cell.name, ArmId::Right);
    let grasp = standard_grasps()[7];
    let name = cell.name.clone();
    let planner_pid = |cell: &mut RunningCell| {
        cell.status().and_then(|s| s.as_slice().iter().find(|p| p.name.as_str() == "planner" && p.state == ProcessRunState::Running as u32).map(|p| p.pid))
    };
    let first = planner_pid(&mut cell).expect("planner running");
    // Start the grasp, then kill -9 the planner once the arm is under way.
    publish_until(&name, &[grasp], Duration::from_secs(20), || right.latest().is_some_and(|s| s.mode == ArmMode::Tracking as u32));
    std::thread::sleep(Duration::from_millis(300));
    unsafe { libc::kill(first as i32, libc::SIGKILL) };
    // No more planner keepalives: the arm stops within the command timeout and holds.
    let stopped = right.wait_until(Duration::from_secs(3), "controlled stop", |s| s.fault_flags & arm_faults::COMMAND_TIMEOUT != 0 && s.dq.iter().all(|v| v.abs() < 0.01));
    assert_eq!(stopped.completed_trajectory_id, 0, "the grasp must not have finished");
    // The supervisor restarts the planner; with the fault latched it plans nothing.
    let (_, restarted_after) = cell.wait_for(Duration::from_secs(10), |s| {
        s.as_slice().iter().any(|p| p.name.as_str() == "planner" && p.pid != first && p.pid != 0 && p.state == ProcessRunState::Running as u32)
    });
    println!("planner restarted after {restarted_after:?}");
    let mut reported = None;
    publish_until(&name, &[grasp], Duration::from_secs(10), || {
        reported = reported.take().or_else(|| {
            cell.status().and_then(|s| s.as_slice().iter().find(|p| p.name.as_str() == "planner" && p.detail.as_str().contains("faults are cleared")).map(|p| p.detail.as_str().to_owned()))
        });
        reported.is_some()
    });
    assert!(reported.unwrap().contains("command_timeout"));
    assert!(right.latest().unwrap().trajectory_id == 0, "nothing runs while the fault is latched");
    // Cleared by the operator: the next candidates are planned from where the arm stopped.
    let clear = std::process::Command::new(cell_system_tests::bin("cell")).args(["arm", "--name", &name, "--config", &config, "clear", "--arm", "right"]).output().unwrap();
    assert!(clear.status.success(), "{}", String::from_utf8_lossy(&clear.stderr));
    publish_until(&name, &[grasp], Duration::from_secs(30), || {
        right.latest().is_some_and(|s| s.completed_trajectory_id != 0 && s.mode == ArmMode::Holding as u32)
    });
    assert_eq!(right.latest().unwrap().fault_flags, 0);
}
