//! The inference process alone (`cell-inference`, no supervisor), fed frames by the
//! test on `camera/frame`: a frame of the wrong size is rejected with the reason and
//! the next good frame still gets its candidates; a model whose output is NaN
//! everywhere fails each frame with the reason, and the process keeps running; a
//! corrupt model file stops the start with an error naming it; the model-free
//! point-cloud policy (`--grasp-policy point_cloud_heuristic`, no model files at
//! all) grasps the lowest edge of a hanging sheet seen in measured depth, and says
//! why it finds nothing in a replay's synthetic depth.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use cell_contract::{qos::ServiceQos, ArmId, FrameLayout, GraspCandidates, HealthEvent, HealthMessage};
use cell_contract::transform_conversion::isometry_to_transform;
use cell_ipc::{publish_frame, CellNode};
use cell_system_tests::{bin, unique_cell};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

/// The shipped description with `[inference]`'s models replaced.
fn config_with_models(dir: &Path, dense: &Path, locnet: &Path) -> PathBuf {
    cell_system_tests::shipped_config(dir, |text| {
        let line = |key: &str, p: &Path| format!("{key} = {:?}", p.display().to_string());
        let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
        for l in lines.iter_mut() {
            if l.starts_with("dense_model = ") {
                *l = line("dense_model", dense);
            } else if l.starts_with("locnet_model = ") {
                *l = line("locnet_model", locnet);
            }
        }
        lines.join("\n") + "\n"
    })
}

struct Inference(Child);

impl Drop for Inference {
    fn drop(&mut self) {
        unsafe { libc::kill(self.0.id() as i32, libc::SIGTERM) };
        let _ = self.0.wait();
    }
}

fn start(cell: &str, config: &Path, extra: &[&str]) -> Inference {
    let child = Command::new(bin("cell-inference"))
        .args(["--name", cell, "--config", &config.display().to_string()])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    Inference(child)
}

/// Publishes a `width x height` grey frame with a flat measured depth at 1.2 m and
/// the shipped cell's geometry.
fn publish(publisher: &cell_ipc::FramePublisher, sequence: u64, width: u32, height: u32) {
    let c = cell_config::load_embedded_default().unwrap().config;
    let layout = FrameLayout::new(width, height);
    publish_frame(publisher, layout, sequence, |header, payload| {
        let k = &c.camera.intrinsics;
        header.intrinsics = cell_contract::CameraIntrinsics { fx: k.fx, fy: k.fy, cx: k.cx, cy: k.cy };
        header.world_from_camera = isometry_to_transform(&c.camera.pose_in_world.to_isometry());
        let left = c.arms.left.base.to_isometry();
        header.world_from_arm_base = [isometry_to_transform(&left), isometry_to_transform(&c.arms.right.base.to_isometry())];
        header.world_from_tcp[ArmId::Left.index()] = isometry_to_transform(&(left * fr3_model::kinematics::tcp_pose(&c.holding.q_default)));
        let (rgb, depth) = cell_contract::split_payload_mut(&layout, payload);
        rgb.fill(128);
        depth.fill(1.2);
        payload[layout.rgb_len..layout.depth_offset].fill(0);
    })
    .unwrap();
}

/// Waits until `done` holds for the newest heartbeat/event of the inference process.
fn wait_health(subscriber: &cell_ipc::HealthSubscriber, limit: Duration, mut done: impl FnMut(&HealthMessage) -> bool) -> HealthMessage {
    let start = Instant::now();
    loop {
        while let Some(m) = subscriber.receive().unwrap() {
            if m.process.as_str() == "inference" && done(&m) {
                return *m;
            }
        }
        assert!(start.elapsed() < limit, "inference health condition not met within {limit:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

struct Rig {
    _process: Inference,
    frames: cell_ipc::FramePublisher,
    health: cell_ipc::HealthSubscriber,
    candidates: cell_ipc::CandidatesSubscriber,
    node: CellNode,
}

fn rig(dense: &Path, locnet: &Path) -> (Rig, tempfile::TempDir) {
    rig_with(dense, locnet, &[])
}

fn rig_with(dense: &Path, locnet: &Path, extra: &[&str]) -> (Rig, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let config = config_with_models(dir.path(), dense, locnet);
    let cell = unique_cell("inference");
    let loaded = cell_config::load_file(&config).unwrap().config;
    let node = CellNode::create(&cell, "test-camera").unwrap();
    let frame_qos = ServiceQos::frame(loaded.qos.frame.max_subscribers as usize, loaded.qos.frame.subscriber_buffer as usize);
    let frames = node.frame_publisher(&frame_qos, FrameLayout::new(2208, 1242).payload_len()).unwrap();
    let h = &loaded.qos.health;
    let health = node.health_subscriber(&ServiceQos::health(h.max_publishers as usize, h.max_subscribers as usize, h.subscriber_buffer as usize)).unwrap();
    let candidates = node.candidates_subscriber().unwrap();
    let process = start(&cell, &config, extra);
    let rig = Rig { _process: process, frames, health, candidates, node };
    // Started and waiting for frames (the frame subscriber exists once it heartbeats).
    wait_health(&rig.health, Duration::from_secs(20), |m| m.event == HealthEvent::Heartbeat as u32);
    std::thread::sleep(Duration::from_millis(300));
    (rig, dir)
}

#[test]
fn a_wrong_sized_frame_is_rejected_and_the_next_good_one_detected() {
    let (rig, _dir) = rig(&repo("models/cedirnet_atto_synthetic.onnx"), &repo("models/locnet.onnx"));
    let notifier = rig.node.notifier(&rig.node.names().camera_frame()).unwrap();
    publish(&rig.frames, 1, 640, 480);
    notifier.notify().unwrap();
    let warning = wait_health(&rig.health, Duration::from_secs(10), |m| m.event == HealthEvent::Warning as u32 && m.rejected >= 1);
    assert_eq!(warning.published, 0);
    assert!(warning.detail.as_str().contains("is 640x480: expected 2208x1242"), "{}", warning.detail.as_str());

    publish(&rig.frames, 2, 2208, 1242);
    notifier.notify().unwrap();
    let start = Instant::now();
    let list: GraspCandidates = loop {
        if let Some(list) = rig.candidates.receive().unwrap() {
            break *list;
        }
        assert!(start.elapsed() < Duration::from_secs(10), "no candidates for the good frame");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(list.frame_sequence, 2);
    list.validate().unwrap();
    let m = wait_health(&rig.health, Duration::from_secs(5), |m| m.published >= 1);
    assert_eq!((m.rejected, m.received), (1, 2));
}

#[test]
fn a_model_that_outputs_nan_fails_each_frame_and_the_process_keeps_running() {
    let fixtures = repo("shared/grasp_inference/tests/fixtures");
    let (rig, _dir) = rig(&fixtures.join("dense_all_nan.onnx"), &fixtures.join("locnet.onnx"));
    let notifier = rig.node.notifier(&rig.node.names().camera_frame()).unwrap();
    let mut warning = None;
    for sequence in 1..=2 {
        publish(&rig.frames, sequence, 2208, 1242);
        notifier.notify().unwrap();
        warning = Some(wait_health(&rig.health, Duration::from_secs(10), |m| m.event == HealthEvent::Warning as u32 && m.rejected >= sequence));
    }
    let warning = warning.unwrap();
    assert!(warning.detail.as_str().contains("is NaN every"), "{}", warning.detail.as_str());
    // Still beating after the failures.
    let m = wait_health(&rig.health, Duration::from_secs(5), |m| m.event == HealthEvent::Heartbeat as u32);
    assert_eq!((m.published, m.rejected), (0, 2));
}

#[test]
fn a_corrupt_model_file_stops_the_start_with_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("corrupt.onnx");
    std::fs::write(&model, b"\x08\x07garbage").unwrap();
    std::fs::copy(repo("models/cedirnet_atto_synthetic.card.json"), dir.path().join("corrupt.card.json")).unwrap();
    let config = config_with_models(dir.path(), &model, &repo("models/locnet.onnx"));
    let out = Command::new(bin("cell-inference")).args(["--name", &unique_cell("corrupt"), "--config", &config.display().to_string()]).output().unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("corrupt.onnx") && stderr.contains("[inference]"), "{stderr}");
}

/// A 40 cm wide sheet hanging in the vertical plane x = `plane_x` below the holding
/// TCP, its lower edge slanted from z = 0.45 m (at the sheet's -y side) up by 0.1 m,
/// in front of a far wall; depth along the shipped camera's axis.
fn hanging_sheet(tcp: nalgebra::Vector3<f64>) -> impl Fn(nalgebra::Vector3<f64>) -> bool {
    move |p: nalgebra::Vector3<f64>| {
        let (y0, y1) = (tcp.y - 0.35, tcp.y + 0.05);
        let bottom = 0.45 + 0.25 * (p.y - y0);
        p.y >= y0 && p.y <= y1 && p.z >= bottom && p.z <= tcp.z
    }
}

fn publish_sheet(publisher: &cell_ipc::FramePublisher, sequence: u64, depth_source: cell_contract::DepthSource) -> nalgebra::Vector3<f64> {
    let c = cell_config::load_embedded_default().unwrap().config;
    let layout = FrameLayout::new(2208, 1242);
    let camera = c.camera.pose_in_world.to_isometry();
    let left = c.arms.left.base.to_isometry();
    let tcp = (left * fr3_model::kinematics::tcp_pose(&c.holding.q_default)).translation.vector;
    let on_sheet = hanging_sheet(tcp);
    let k = c.camera.intrinsics;
    publish_frame(publisher, layout, sequence, |header, payload| {
        header.intrinsics = cell_contract::CameraIntrinsics { fx: k.fx, fy: k.fy, cx: k.cx, cy: k.cy };
        header.world_from_camera = isometry_to_transform(&camera);
        header.world_from_arm_base = [isometry_to_transform(&left), isometry_to_transform(&c.arms.right.base.to_isometry())];
        header.world_from_tcp[ArmId::Left.index()] = isometry_to_transform(&(left * fr3_model::kinematics::tcp_pose(&c.holding.q_default)));
        header.depth_source = depth_source as u32;
        let (rgb, depth) = cell_contract::split_payload_mut(&layout, payload);
        rgb.fill(128);
        for (i, d) in depth.iter_mut().enumerate() {
            let (u, v) = ((i % 2208) as f64, (i / 2208) as f64);
            let ray = camera.rotation * nalgebra::Vector3::new((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
            let t = (tcp.x - camera.translation.vector.x) / ray.x;
            let hit = camera.translation.vector + ray * t;
            // Depth is along the camera axis: the ray's camera-frame z is 1 per unit t.
            *d = if on_sheet(hit) { t as f32 } else { 4.5 };
        }
        payload[layout.rgb_len..layout.depth_offset].fill(0);
    })
    .unwrap();
    tcp
}

#[test]
fn the_point_cloud_policy_runs_without_a_model_and_grasps_the_lowest_edge() {
    let missing = Path::new("/nonexistent/no_model.onnx");
    let (rig, _dir) = rig_with(missing, missing, &["--grasp-policy", "point_cloud_heuristic"]);
    let notifier = rig.node.notifier(&rig.node.names().camera_frame()).unwrap();
    let receive = |sequence: u64| -> GraspCandidates {
        let start = Instant::now();
        loop {
            if let Some(list) = rig.candidates.receive().unwrap() {
                if list.frame_sequence == sequence {
                    break *list;
                }
            }
            assert!(start.elapsed() < Duration::from_secs(15), "no candidate list for frame {sequence}");
            std::thread::sleep(Duration::from_millis(20));
        }
    };

    let tcp = publish_sheet(&rig.frames, 1, cell_contract::DepthSource::Measured);
    notifier.notify().unwrap();
    let list = receive(1);
    list.validate().unwrap();
    let candidates = list.as_slice();
    assert!(!candidates.is_empty());
    let on_sheet = hanging_sheet(tcp);
    for c in candidates {
        let pose = cell_contract::transform_conversion::transform_to_isometry(&c.world_from_grasp.column_major);
        let p = pose.translation.vector;
        assert!((p.x - tcp.x).abs() < 0.01, "candidate off the sheet's plane: {p}");
        assert!(on_sheet(nalgebra::Vector3::new(p.x, p.y, p.z + 0.01)) || on_sheet(nalgebra::Vector3::new(p.x, p.y, p.z)), "candidate off the sheet: {p}");
    }
    let best = cell_contract::transform_conversion::transform_to_isometry(&candidates[0].world_from_grasp.column_major);
    // Lowest band (0.05 m, plus the 4-pixel grid's few millimetres) of the edge at z >= 0.45.
    assert!(best.translation.vector.z < 0.45 + 0.05 + 0.01, "best candidate not low: {}", best.translation.vector);
    let approach = best.rotation * nalgebra::Vector3::z();
    assert!(approach.z.abs() < 1e-6 && approach.x > 0.99, "approach {approach}");

    // A replay's synthetic plane: an empty list (the planner fails at once) and the reason.
    publish_sheet(&rig.frames, 2, cell_contract::DepthSource::SyntheticPlaneFixed);
    notifier.notify().unwrap();
    assert!(receive(2).as_slice().is_empty());
    let warning = wait_health(&rig.health, Duration::from_secs(10), |m| m.event == HealthEvent::Warning as u32 && m.detail.as_str().contains("synthetic plane"));
    assert!(warning.detail.as_str().contains("frame 2"), "{}", warning.detail.as_str());
}
