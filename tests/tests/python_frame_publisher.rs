//! The ZED2i bridge (`processes/zed_bridge`, Python) against the Rust contract: its
//! ctypes mirror has Rust's layout to the byte, its frames open and validate in the
//! Rust frame subscriber exactly as the inference process opens them (same service,
//! QoS, attribute, types), every header field and pixel arrives as written, its
//! heartbeats carry the pid the supervisor would have started, and its recordings
//! read back through `icra_dataset`. The bridge runs with its synthetic source (the
//! ZED SDK is not here), through the same `cell-zed-bridge` -> `training/run` path
//! a lab's process graph uses, in the project's Python environment.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

use cell_config::CellConfig;
use cell_contract::transform_conversion::isometry_to_transform;
use cell_contract::{
    ArmId, ArmState, CameraIntrinsics, DepthSource, FixedString, FrameHeader, FrameLayout, FrameView, HealthEvent, HealthMessage, LoopTiming,
    MessageHeader, PixelFormat, ServiceQos, Transform, CONTRACT_VERSION, CONTRACT_VERSION_ATTRIBUTE, FRAME_PAYLOAD_ALIGNMENT,
};
use cell_ipc::{receive_newest_frame, CellNode};
use cell_system_tests::{mapping_of, shipped_config, unique_cell};
use serde_json::Value;

const SOURCE: &str = "synthetic:zed_bridge_test";
/// `processes/zed_bridge/source.py`: every this-many-th depth pixel is NaN.
const NAN_EVERY: usize = 997;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The shipped config with camera intrinsics and pose no other file has, so a
/// default slipping in anywhere shows.
fn test_config(dir: &Path) -> (PathBuf, CellConfig) {
    let path = shipped_config(dir, |text| {
        let text = text
            .replacen("fx = 1048.8\nfy = 1048.8\ncx = 1104.6\ncy = 621.7", "fx = 1051.25\nfy = 1049.5\ncx = 1101.375\ncy = 619.125", 1)
            .replacen(
                "position = [-1.3044, 0.0267, 0.9267]\neuler_xyz = [-1.9760, 0.0034, -1.5849]",
                "position = [-1.25, 0.031, 0.95]\neuler_xyz = [-1.95, 0.012, -1.57]",
                1,
            );
        assert!(text.contains("fx = 1051.25") && text.contains("position = [-1.25, 0.031, 0.95]"), "the shipped [camera] values changed: update this test");
        text
    });
    let config = cell_config::load_file(&path).expect("the test config loads").config;
    (path, config)
}

/// `cell-zed-bridge ARGS`, killed (and reaped) on drop. Its stderr is echoed and
/// kept line by line so the test can wait for what it says.
struct Bridge {
    child: Child,
    lines: Receiver<String>,
}

impl Bridge {
    fn start(args: &[&str]) -> Self {
        use std::os::unix::process::CommandExt;
        let mut command = Command::new(repo().join("processes/zed_bridge/cell-zed-bridge"));
        command.args(args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
        // SAFETY: prctl is async-signal-safe. A test that aborts must not leave a
        // publisher behind; the death signal survives the wrappers' execs.
        unsafe {
            command.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                Ok(())
            })
        };
        let mut child = command.spawn().expect("starting processes/zed_bridge/cell-zed-bridge");
        let (tx, lines) = channel();
        let stderr = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                eprintln!("[bridge] {line}");
                let _ = tx.send(line);
            }
        });
        Self { child, lines }
    }

    /// Waits for a stderr line containing `needle` (the first start may create the
    /// Python environment: minutes).
    fn wait_for(&mut self, needle: &str, timeout: Duration) -> String {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) if line.contains(needle) => return line,
                Ok(_) => {}
                Err(_) => {
                    let status = self.child.try_wait().ok().flatten();
                    panic!("the bridge did not say {needle:?} within {timeout:?} (exit status: {status:?})");
                }
            }
        }
    }

    fn wait_exit(&mut self, timeout: Duration) -> std::process::ExitStatus {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return status;
            }
            assert!(Instant::now() < deadline, "the bridge did not exit within {timeout:?}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Bridge {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            // SAFETY: kill(2) on our own, not yet reaped child.
            unsafe { libc::kill(self.child.id() as i32, libc::SIGTERM) };
            let deadline = Instant::now() + Duration::from_secs(5);
            while self.child.try_wait().ok().flatten().is_none() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

fn run_bridge(args: &[&str]) -> std::process::Output {
    Command::new(repo().join("processes/zed_bridge/cell-zed-bridge")).args(args).output().expect("running cell-zed-bridge")
}

fn expected_rgb(i: usize, sequence: u64) -> u8 {
    ((i as u64 + 7 * sequence) % 256) as u8
}

fn expected_depth(p: usize, sequence: u64) -> f32 {
    if p.is_multiple_of(NAN_EVERY) {
        f32::NAN
    } else {
        (((7 * p as u64 + sequence) % 3000 + 500) as f32) * 0.001f32
    }
}

fn close(a: &Transform, b: &Transform, what: &str) {
    let worst = a.column_major.iter().zip(&b.column_major).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-12, "{what}: {:?} vs {:?} (max difference {worst:e})", a.column_major, b.column_major);
}

fn config_transform(pose: &cell_config::Pose) -> Transform {
    isometry_to_transform(&pose.to_isometry())
}

/// Checks every field of one received frame and every byte of its images.
fn check_frame(view: &FrameView<'_>, payload_len: usize, config: &CellConfig, tcp: [Transform; 2]) {
    let h = view.header;
    let layout = FrameLayout::new(config.camera.width, config.camera.height);
    assert_eq!(h.header.contract_version, CONTRACT_VERSION);
    let now = cell_contract::clock::monotonic_ns();
    assert!(h.header.stamp_monotonic_ns <= now && now - h.header.stamp_monotonic_ns < 30_000_000_000, "stamp {} vs now {now}", h.header.stamp_monotonic_ns);
    let unix = cell_contract::clock::unix_ns();
    assert!(h.capture_unix_ns.abs_diff(unix) < 60_000_000_000, "capture time {} vs now {unix}", h.capture_unix_ns);
    assert_eq!((h.width, h.height), (config.camera.width, config.camera.height));
    assert_eq!(h.pixel_format, PixelFormat::Rgb8 as u32);
    assert_eq!(h.depth_source, DepthSource::Measured as u32);
    assert_eq!(h.layout(), layout);
    assert_eq!(
        (h.rgb_offset, h.rgb_len, h.depth_offset, h.depth_len),
        (layout.rgb_offset as u64, layout.rgb_len as u64, layout.depth_offset as u64, layout.depth_len as u64)
    );
    assert_eq!(payload_len, layout.payload_len(), "the bridge loans exactly one frame's payload");
    let k = &config.camera.intrinsics;
    assert_eq!(h.intrinsics, CameraIntrinsics { fx: k.fx, fy: k.fy, cx: k.cx, cy: k.cy }, "intrinsics from [camera.intrinsics]");
    close(&h.world_from_camera, &config_transform(&config.camera.pose_in_world), "world_from_camera");
    close(&h.world_from_arm_base[0], &config_transform(&config.arms.left.base), "world_from_arm_base[left]");
    close(&h.world_from_arm_base[1], &config_transform(&config.arms.right.base), "world_from_arm_base[right]");
    close(&h.world_from_tcp[0], &tcp[0], "world_from_tcp[left]");
    close(&h.world_from_tcp[1], &tcp[1], "world_from_tcp[right]");
    assert_eq!(h.source.as_str(), SOURCE);
    h.validate(payload_len).expect("FrameHeader::validate accepts the bridge's header");

    let sequence = h.header.sequence;
    assert_eq!(view.rgb.len(), layout.rgb_len);
    if let Some(i) = (0..view.rgb.len()).find(|&i| view.rgb[i] != expected_rgb(i, sequence)) {
        panic!("frame {sequence}: rgb byte {i} is {}, expected {}", view.rgb[i], expected_rgb(i, sequence));
    }
    assert_eq!(view.depth.len(), layout.width as usize * layout.height as usize);
    let bad = (0..view.depth.len()).find(|&p| {
        let (got, want) = (view.depth[p], expected_depth(p, sequence));
        !(got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()))
    });
    if let Some(p) = bad {
        panic!("frame {sequence}: depth pixel {p} is {}, expected {}", view.depth[p], expected_depth(p, sequence));
    }
    // Zero-copy: read where the bridge wrote it, in a mapped /dev/shm segment.
    let mapping = mapping_of(view.rgb.as_ptr() as usize).unwrap_or_default();
    assert!(mapping.starts_with("/dev/shm/"), "frame pixels not in shared memory: {mapping:?}");
}

fn frame_qos(config: &CellConfig) -> ServiceQos {
    // cell_process::frame_qos, which the inference process opens the service with.
    ServiceQos::frame(config.qos.frame.max_subscribers as usize, config.qos.frame.subscriber_buffer as usize)
}

fn health_qos(config: &CellConfig) -> ServiceQos {
    let h = &config.qos.health;
    ServiceQos::health(h.max_publishers as usize, h.max_subscribers as usize, h.subscriber_buffer as usize)
}

/// Receives and checks `frames` frames, waiting on the frame event as the inference
/// process does; returns their sequences.
fn receive_frames(node: &CellNode, config: &CellConfig, tcp: [Transform; 2], frames: usize) -> Vec<u64> {
    let subscriber = node.frame_subscriber(&frame_qos(config)).expect("the Rust frame subscriber opens the bridge's service");
    let listener = node.listener(&node.names().camera_frame()).expect("the frame event service");
    let mut sequences = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(60);
    while sequences.len() < frames {
        assert!(Instant::now() < deadline, "only {} frames in 60 s: {sequences:?}", sequences.len());
        listener.timed_wait(|_| {}, Duration::from_millis(500)).unwrap();
        let Some(newest) = receive_newest_frame(&subscriber).unwrap() else { continue };
        let view = newest.view().expect("FrameView::new accepts the bridge's frame");
        check_frame(&view, newest.sample.payload().len(), config, tcp);
        sequences.push(view.header.header.sequence);
    }
    assert!(sequences.windows(2).all(|w| w[0] < w[1]), "sequences go up: {sequences:?}");
    sequences
}

#[test]
fn the_python_mirror_has_the_rust_layout() {
    let out = run_bridge(&["layout"]);
    assert!(out.status.success(), "cell-zed-bridge layout: {}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_slice(&out.stdout).expect("layout JSON");
    assert_eq!(report["contract_version"], CONTRACT_VERSION, "frame_contract.CONTRACT_VERSION: bump it with cell_contract's");
    assert_eq!(report["contract_version_attribute"], CONTRACT_VERSION_ATTRIBUTE);
    assert_eq!(report["frame_payload_alignment"], FRAME_PAYLOAD_ALIGNMENT);
    let l = FrameLayout::new(2208, 1242);
    let z = &report["zed_2k_layout"];
    assert_eq!(
        [&z["rgb_offset"], &z["rgb_len"], &z["depth_offset"], &z["depth_len"], &z["payload_len"]].map(|v| v.as_u64().unwrap() as usize),
        [l.rgb_offset, l.rgb_len, l.depth_offset, l.depth_len, l.payload_len()]
    );

    // `private` lists the Rust fields `offset_of!` cannot reach from here; the
    // Python side must have exactly the public ones plus those.
    macro_rules! same_layout {
        ($py:literal, $ty:ty, [$($field:ident),*], private [$($private:literal),*]) => {{
            let s = &report["structs"][$py];
            assert_eq!(s["type_name"], core::any::type_name::<$ty>(), "{}: the type name iceoryx2 compares", $py);
            assert_eq!(s["size"], core::mem::size_of::<$ty>(), "{}: size", $py);
            assert_eq!(s["align"], core::mem::align_of::<$ty>(), "{}: alignment", $py);
            let offsets = s["offsets"].as_object().unwrap();
            $(assert_eq!(offsets[stringify!($field)], core::mem::offset_of!($ty, $field), "{}.{}: offset", $py, stringify!($field));)*
            let mut rust: Vec<&str> = vec![$(stringify!($field),)* $($private,)*];
            let mut python: Vec<&str> = offsets.keys().map(String::as_str).collect();
            rust.sort();
            python.sort();
            assert_eq!(python, rust, "{}: fields", $py);
        }};
    }
    same_layout!("MessageHeader", MessageHeader, [contract_version, sequence, stamp_monotonic_ns], private ["_reserved"]);
    same_layout!("FixedString32", FixedString<32>, [], private ["len", "bytes"]);
    same_layout!("FixedString64", FixedString<64>, [], private ["len", "bytes"]);
    same_layout!("FixedString128", FixedString<128>, [], private ["len", "bytes"]);
    same_layout!("Transform", Transform, [column_major], private []);
    same_layout!("CameraIntrinsics", CameraIntrinsics, [fx, fy, cx, cy], private []);
    same_layout!(
        "FrameHeader",
        FrameHeader,
        [header, capture_unix_ns, width, height, pixel_format, depth_source, rgb_offset, rgb_len, depth_offset, depth_len, intrinsics, world_from_camera, world_from_arm_base, world_from_tcp, source],
        private []
    );
    same_layout!(
        "HealthMessage",
        HealthMessage,
        [header, process, pid, event, uptime_ms, published, received, rejected, sequence_gaps, skipped, last_sequence, detail],
        private []
    );
    same_layout!("LoopTiming", LoopTiming, [rate_hz, lateness_p99_ns, lateness_max_ns, compute_p999_ns, compute_max_ns, missed_deadlines], private []);
    same_layout!(
        "ArmState",
        ArmState,
        [
            header, tick, q, dq, q_desired, tau_measured, tau_commanded, tau_external, force_tcp_n, robot_tick, base_from_tcp, gripper_width_m, gripper_grasped, mode,
            trajectory_id, completed_trajectory_id, fault_flags, realtime_flags, commanders, timing
        ],
        private ["_pad2"]
    );
    // The private padding sits where Rust's does: right before `timing`.
    let arm = &report["structs"]["ArmState"]["offsets"];
    assert_eq!(arm["_pad2"].as_u64().unwrap() as usize + 4, core::mem::offset_of!(ArmState, timing));
}

#[test]
fn rust_subscriber_reads_python_frames_field_by_field() {
    let dir = tempfile::tempdir().unwrap();
    let (config_path, config) = test_config(dir.path());
    let cell = unique_cell("zedpy");
    let config_arg = config_path.display().to_string();
    // The bridge creates the services (it starts before its consumers in a cell),
    // the Rust side opens them.
    let mut bridge = Bridge::start(&["--name", &cell, "--config", &config_arg, "bridge", "--synthetic", "--source-name", SOURCE, "--rate-hz", "5", "--no-arm-states"]);
    bridge.wait_for("publishing", Duration::from_secs(600));

    let node = CellNode::create(&cell, "inference").unwrap();
    let health = node.health_subscriber(&health_qos(&config)).expect("the health service as the supervisor opens it");
    let sequences = receive_frames(&node, &config, [Transform::IDENTITY; 2], 3);
    println!("checked frames {sequences:?}");

    // Heartbeats come from the pid that was started: the supervisor matches by it.
    let deadline = Instant::now() + Duration::from_secs(10);
    let beat = loop {
        assert!(Instant::now() < deadline, "no heartbeat from the bridge");
        let mut newest = None;
        while let Some(m) = health.receive().unwrap() {
            if m.event() == Some(HealthEvent::Heartbeat) {
                newest = Some(*m);
            }
        }
        match newest {
            Some(m) => break m,
            None => std::thread::sleep(Duration::from_millis(50)),
        }
    };
    assert_eq!(beat.header.contract_version, CONTRACT_VERSION);
    assert_eq!(beat.pid, bridge.child.id(), "heartbeat pid: every wrapper must exec");
    assert_eq!(beat.process.as_str(), "zed_bridge");
    assert!(beat.published >= 1 && beat.last_sequence + 1 == beat.published, "counters: published {} last {}", beat.published, beat.last_sequence);

    // SIGTERM (what the supervisor and systemd send) ends it cleanly.
    // SAFETY: kill(2) on our own running child.
    unsafe { libc::kill(bridge.child.id() as i32, libc::SIGTERM) };
    let status = bridge.wait_exit(Duration::from_secs(10));
    assert!(status.success(), "the bridge exits 0 on SIGTERM: {status:?}");
}

#[test]
fn python_frames_carry_the_tcp_of_a_publishing_torque_loop() {
    let dir = tempfile::tempdir().unwrap();
    let (config_path, config) = test_config(dir.path());
    let cell = unique_cell("zedarm");
    // Here the Rust side creates every service first, the bridge opens them.
    let node = CellNode::create(&cell, "inference").unwrap();
    let subscriber_probe = node.frame_subscriber(&frame_qos(&config)).unwrap();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let base_from_tcp = isometry_to_transform(&nalgebra::Isometry3::new(nalgebra::Vector3::new(0.31, -0.12, 0.47), nalgebra::Vector3::new(2.9, 0.2, -0.4)));
    let q = [0.1, -0.8, 0.05, -2.1, 0.02, 2.7, 0.8];
    let torque_loop = {
        let (cell, stop) = (cell.clone(), stop.clone());
        std::thread::spawn(move || {
            let node = CellNode::create(&cell, "torque_loop_left").unwrap();
            let publisher = node.arm_state_publisher(ArmId::Left).unwrap();
            let mut sequence = 0;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                let mut s = ArmState::zeroed();
                s.header = MessageHeader::now(sequence);
                s.q = q;
                s.base_from_tcp = base_from_tcp;
                publisher.send_copy(s).unwrap();
                sequence += 1;
                std::thread::sleep(Duration::from_millis(5));
            }
        })
    };
    let config_arg = config_path.display().to_string();
    let mut bridge = Bridge::start(&["bridge", "--name", &cell, "--config", &config_arg, "--synthetic", "--source-name", SOURCE, "--rate-hz", "4"]);
    bridge.wait_for("publishing", Duration::from_secs(600));
    let world_from_left_tcp = isometry_to_transform(&(config.arms.left.base.to_isometry() * cell_contract::transform_conversion::transform_to_isometry(&base_from_tcp.column_major)));
    // The right arm has no torque loop: its TCP stays identity (and the log says so).
    let sequences = receive_frames(&node, &config, [world_from_left_tcp, Transform::IDENTITY], 2);
    println!("checked frames {sequences:?} with the left TCP from arm/left/state");
    bridge.wait_for("no fresh state on", Duration::from_secs(5));
    drop(subscriber_probe);
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    torque_loop.join().unwrap();
}

#[test]
fn recorded_samples_read_back_through_icra_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let (config_path, config) = test_config(dir.path());
    let out_dir = dir.path().join("recorded");
    let cell = unique_cell("zedrec");
    let config_arg = config_path.display().to_string();
    let out_arg = out_dir.display().to_string();
    let record = |count: &str| {
        let out = run_bridge(&["--name", &cell, "--config", &config_arg, "record", "--synthetic", "--source-name", SOURCE, "--without-arms", "--interval-s", "0", "--out", &out_arg, "--count", count]);
        assert!(out.status.success(), "record: {}", String::from_utf8_lossy(&out.stderr));
    };
    record("2");
    // A second session numbers on instead of overwriting.
    record("1");

    let samples = icra_dataset::list_samples(&out_dir).unwrap();
    let names: Vec<String> = samples.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["sample_000000", "sample_000001", "sample_000002"]);
    let report = icra_dataset::check_dataset(&out_dir).unwrap();
    assert_eq!((report.samples, report.samples_ok), (3, 3), "cell dataset check: {:?}", report.problems);

    let (w, h) = (config.camera.width, config.camera.height);
    // Captures 0 and 1 of the first session, capture 0 of the second.
    for (path, capture) in samples.iter().zip([0u64, 1, 0]) {
        let sample = icra_dataset::load_sample(path).unwrap();
        let o = &sample.observation_start;
        let k = &config.camera.intrinsics;
        assert_eq!(
            o.intrinsics,
            icra_dataset::CameraIntrinsics { width: w, height: h, fx: k.fx, fy: k.fy, cx: k.cx, cy: k.cy }
        );
        let iso_close = |a: &icra_dataset::Pose, b: &cell_config::Pose, what: &str| {
            close(&isometry_to_transform(&a.to_isometry()), &config_transform(b), what);
        };
        iso_close(&o.camera_pose_in_world, &config.camera.pose_in_world, "camera_pose_in_world");
        iso_close(&o.arm_left_pose_in_world, &config.arms.left.base, "arm_left_pose_in_world");
        iso_close(&o.arm_right_pose_in_world, &config.arms.right.base, "arm_right_pose_in_world");
        assert_eq!((o.arm_left_joints.as_ref(), o.arm_right_joints.as_ref()), (None, None), "no torque loop, no joints");
        assert!(sample.grasp.is_none(), "recordings are not annotated yet");
        let rgb = image::open(o.dir.join("image_left.png")).unwrap().into_rgb8().into_raw();
        assert!(rgb.iter().enumerate().all(|(i, &b)| b == expected_rgb(i, capture)), "{}: image pattern", path.display());
        let depth = icra_dataset::read_depth_tiff(&o.dir.join("depth_map.tiff")).unwrap();
        assert_eq!((depth.width, depth.height), (w, h));
        let bad = depth.values.iter().enumerate().find(|&(p, &d)| {
            let want = expected_depth(p, capture);
            !(d.to_bits() == want.to_bits() || (d.is_nan() && want.is_nan()))
        });
        assert!(bad.is_none(), "{}: depth pixel {bad:?}", path.display());
        let capture_json: Value = serde_json::from_str(&std::fs::read_to_string(path.join("capture.json")).unwrap()).unwrap();
        assert_eq!(capture_json["source"], SOURCE);
    }
}

/// The ```toml block of docs/zed2i.md with the bridge's `[[process]]` entry.
fn documented_entry() -> String {
    let doc = std::fs::read_to_string(repo().join("docs/zed2i.md")).unwrap();
    doc.split("```toml")
        .skip(1)
        .filter_map(|block| block.split("```").next())
        .find(|block| block.contains("binary = \"cell-zed-bridge\""))
        .expect("a ```toml block with the cell-zed-bridge [[process]] in docs/zed2i.md")
        .to_owned()
}

/// The shipped graph with `camera` disabled and `entry` appended, as docs/zed2i.md says.
fn with_bridge_process(text: String, entry: &str) -> String {
    let camera = text.find("name = \"camera\"").expect("the camera process");
    let (head, tail) = text.split_at(camera);
    format!("{head}{}\n{entry}", tail.replacen("enabled = true", "enabled = false", 1))
}

#[test]
fn documented_process_entry_is_a_valid_process_graph() {
    // The cell's own loader must take the entry a lab copies from docs/zed2i.md.
    let entry = documented_entry();
    let dir = tempfile::tempdir().unwrap();
    let path = shipped_config(dir.path(), |text| with_bridge_process(text, &entry));
    let loaded = cell_config::load_file(&path).unwrap_or_else(|e| panic!("docs/zed2i.md's [[process]] entry is rejected:\n{e}"));
    let bridge = loaded.config.enabled_processes().find(|p| p.binary == "cell-zed-bridge").expect("the bridge is enabled");
    assert_eq!(bridge.args.first().map(String::as_str), Some("bridge"));
    assert!(loaded.config.enabled_processes().all(|p| p.name != "camera"));
}

#[test]
fn the_supervised_cell_runs_on_the_bridge() {
    // `cell up --sim` with the documented entry (the synthetic source in place of the
    // camera, the script by absolute path in place of a PATH lookup): the supervisor
    // keeps the bridge running on its heartbeats, the real inference process and
    // planner take its frames and reject none.
    let script = repo().join("processes/zed_bridge/cell-zed-bridge").canonicalize().unwrap();
    let entry = documented_entry()
        .replacen("binary = \"cell-zed-bridge\"", &format!("binary = {:?}", script.display().to_string()), 1)
        .replacen("args = [\"bridge\"]", "args = [\"bridge\", \"--synthetic\", \"--rate-hz\", \"5\"]", 1);
    let dir = tempfile::tempdir().unwrap();
    let path = shipped_config(dir.path(), |text| {
        // Trials that start with the cloth held: steps i-ii need the simulated camera.
        let text = text.replacen("\nsource = \"sim\"", "\nsource = \"replay\"", 1);
        let at = text.find("[trial.pick]").unwrap();
        let (head, tail) = text.split_at(at);
        let text = format!("{head}{}", tail.replacen("\nenabled = true\n", "\nenabled = false\n", 1));
        cell_system_tests::tolerate_vm_stalls(with_bridge_process(text, &entry))
    });
    let name = unique_cell("zedup");
    let mut cell = cell_system_tests::RunningCell::start(&name, &["--config", &path.display().to_string()]);
    cell.wait_all_running(Duration::from_secs(120));
    let (status, took) = cell.wait_for(Duration::from_secs(60), |s| {
        let p = |n: &str| s.as_slice().iter().find(|p| p.name.as_str() == n).copied();
        matches!((p("zed_bridge"), p("inference")), (Some(b), Some(i)) if b.published >= 10 && i.received >= 5)
    });
    let find = |n: &str| *status.as_slice().iter().find(|p| p.name.as_str() == n).unwrap();
    let (bridge, inference, planner) = (find("zed_bridge"), find("inference"), find("planner"));
    println!(
        "after {took:?}: bridge published {} (restarts {}), inference received {} ran {} rejected {}, planner received {} rejected {}",
        bridge.published, bridge.restarts, inference.received, inference.published, inference.rejected, planner.received, planner.rejected
    );
    assert_eq!(bridge.restarts, 0, "the supervisor restarted the bridge: {}", bridge.detail.as_str());
    assert_eq!((inference.rejected, planner.rejected), (0, 0), "frames rejected: {} / {}", inference.detail.as_str(), planner.detail.as_str());
    assert!(inference.published >= 1, "the inference process ran no bridge frame");
}
