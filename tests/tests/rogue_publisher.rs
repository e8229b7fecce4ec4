//! A rogue process on the running cell (`cell up --sim`): this test opens a publisher
//! on every service the cell's processes read and sends, on each, random bytes,
//! messages with NaN fields, stale ones (stamped 10 s ago), ones of another
//! contract version, truncated camera frames, and a flood of 10 000 commands per
//! arm. A service whose publisher slots are all taken refuses the rogue (the table
//! says so); every consumer reached must reject them (counted in `cell status`,
//! a rejected arm command latching a fault so the arm stops and holds), no process may
//! crash or be restarted, the holding arm must not move, and both torque loops must
//! tick on within their torque and torque-rate limits with no robot reflex. It prints
//! a table (service, messages, outcome).

use std::mem::MaybeUninit;
use std::time::Duration;

use cell_contract::qos::ServiceQos;
use cell_contract::{
    clock, ArmCommand, ArmCommandKind, ArmId, ArmState, CommandSource, FrameLayout, GraspCandidate, GraspCandidates, GripperCommand, HealthEvent, HealthMessage, HoldingMoveRequest,
    HoldingPose, JointTrajectory, MessageHeader, ProcessRunState, StretchParams, Transform, TrialCommand, TrialCommandKind, CONTRACT_VERSION,
};
use cell_ipc::{publish_frame, CellNode};
use cell_system_tests::{check_arm_states, shipped_config, tolerate_vm_stalls, unique_cell, ArmWatch, RunningCell};
use seeded_rng::SplitMix64;

#[derive(Clone, Copy, Debug)]
enum Corruption {
    RandomBytes,
    NanFields,
    Stale,
    OtherVersion,
}

const CORRUPTIONS: [Corruption; 4] = [Corruption::RandomBytes, Corruption::NanFields, Corruption::Stale, Corruption::OtherVersion];
const PER_CORRUPTION: usize = 20;

/// A value of plain-data type `T` made of random bytes.
fn random_bytes<T: Copy>(rng: &mut SplitMix64) -> T {
    let mut value = MaybeUninit::<T>::uninit();
    // SAFETY: the contract's message types are `#[repr(C)]` plain data made only of
    // integers, floats and arrays of them (enums travel as u32), so every bit
    // pattern is a valid value; the bytes are all written before `assume_init`.
    unsafe {
        let bytes = std::slice::from_raw_parts_mut(value.as_mut_ptr().cast::<u8>(), std::mem::size_of::<T>());
        bytes.iter_mut().for_each(|b| *b = rng.next_u64() as u8);
        value.assume_init()
    }
}

/// The header a corruption gets (a well-formed one for the others).
fn header(c: Corruption, sequence: u64) -> MessageHeader {
    let mut h = MessageHeader::now(sequence);
    match c {
        Corruption::Stale => h.stamp_monotonic_ns = clock::monotonic_ns().saturating_sub(10_000_000_000),
        Corruption::OtherVersion => h.contract_version = CONTRACT_VERSION + 1,
        _ => {}
    }
    h
}

/// A stretch command, well-formed but for its corruption: if it were accepted, the
/// arm would move.
fn arm_command(c: Corruption, rng: &mut SplitMix64, k: u64) -> ArmCommand {
    if let Corruption::RandomBytes = c {
        return random_bytes(rng);
    }
    let mut command = ArmCommand::new(header(c, k), ArmCommandKind::Stretch, CommandSource::Planner);
    command.stretch = StretchParams { direction_base: [0.0, 1.0, 0.0], speed_m_s: 0.05, force_threshold_n: 2.0, max_travel_m: 0.1 };
    if let Corruption::NanFields = c {
        command.stretch.direction_base = [f64::NAN, 1.0, 0.0];
    }
    command
}

/// A trajectory 0.2 rad away from `q` on joint 1 over 2 s, corrupted.
fn trajectory(c: Corruption, rng: &mut SplitMix64, k: u64, q: [f64; 7]) -> Box<JointTrajectory> {
    let mut t = JointTrajectory::new_boxed();
    if let Corruption::RandomBytes = c {
        let bytes: [u8; 4096] = random_bytes(rng);
        // SAFETY: as `random_bytes`: plain data; only the first 4 KiB (header, count,
        // the first points) are overwritten.
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), (&mut *t as *mut JointTrajectory).cast::<u8>(), bytes.len()) };
        return t;
    }
    t.header = header(c, k);
    t.trajectory_id = 9_000 + k;
    t.count = 20;
    for i in 0..20 {
        let p = &mut t.points[i];
        p.time_from_start_s = i as f64 * 0.1;
        p.q = q;
        p.q[0] += 0.2 * i as f64 / 19.0;
    }
    if let Corruption::NanFields = c {
        t.points[7].q[3] = f64::NAN;
    }
    t
}

fn gripper(c: Corruption, rng: &mut SplitMix64, k: u64) -> GripperCommand {
    match c {
        Corruption::RandomBytes => random_bytes(rng),
        Corruption::NanFields => GripperCommand::new(header(c, k), GripperCommand::MOVE, f64::NAN, 0.1, 0.0),
        _ => GripperCommand::new(header(c, k), GripperCommand::MOVE, 0.02, 0.1, 0.0),
    }
}

fn candidates(c: Corruption, rng: &mut SplitMix64, k: u64) -> GraspCandidates {
    if let Corruption::RandomBytes = c {
        return random_bytes(rng);
    }
    let mut list = GraspCandidates::new(header(c, k), 1_000 + k, clock::monotonic_ns());
    let mut pose = Transform::IDENTITY;
    if let Corruption::NanFields = c {
        pose.column_major[12] = f64::NAN;
    }
    list.push(GraspCandidate::new([100.0, 100.0], 0.9, pose, pose, true));
    list
}

fn trial_command(c: Corruption, rng: &mut SplitMix64, k: u64) -> TrialCommand {
    match c {
        Corruption::RandomBytes => random_bytes(rng),
        // Trial id 0 is invalid; the others keep a grasp request that must not count.
        Corruption::NanFields => TrialCommand::new(header(c, k), 0, TrialCommandKind::Grasp),
        _ => TrialCommand::new(header(c, k), 900 + k, TrialCommandKind::Grasp),
    }
}

fn holding_request(c: Corruption, rng: &mut SplitMix64, k: u64) -> HoldingMoveRequest {
    match c {
        Corruption::RandomBytes => random_bytes(rng),
        Corruption::NanFields => {
            let mut r = HoldingMoveRequest::new(header(c, k), 700 + k, HoldingPose::Near);
            r.pose = 77;
            r
        }
        _ => HoldingMoveRequest::new(header(c, k), 700 + k, HoldingPose::Near),
    }
}

/// The rogue's arm states carry sequences from here on, so the test's own record of
/// each arm keeps only the torque loop's.
const ROGUE_SEQUENCE: u64 = 1 << 62;

fn arm_state(c: Corruption, rng: &mut SplitMix64, k: u64) -> ArmState {
    let mut s = if let Corruption::RandomBytes = c { random_bytes(rng) } else { ArmState::zeroed() };
    if !matches!(c, Corruption::RandomBytes) {
        s.header = header(c, k);
    }
    s.header.sequence = ROGUE_SEQUENCE + k;
    if matches!(c, Corruption::RandomBytes) {
        return s;
    }
    if let Corruption::NanFields = c {
        s.q = [f64::NAN; 7];
        s.base_from_tcp.column_major = [f64::NAN; 16];
    }
    s.gripper_grasped = 1;
    s
}

fn health(c: Corruption, rng: &mut SplitMix64, k: u64) -> HealthMessage {
    match c {
        Corruption::RandomBytes => random_bytes(rng),
        // A forged heartbeat of a process with another pid.
        _ => HealthMessage::new(header(c, k), "planner", 1, HealthEvent::Heartbeat),
    }
}

/// (service, messages sent, outcome) rows.
struct Table(Vec<(String, usize, String)>);

impl Table {
    fn row(&mut self, service: &str, opened: Result<usize, cell_ipc::IpcError>) {
        let row = match opened {
            Ok(n) => (service.to_owned(), n, "sent".to_owned()),
            Err(cell_ipc::IpcError::Service { reason, .. }) => (service.to_owned(), 0, format!("publisher refused: {reason}")),
            Err(e) => (service.to_owned(), 0, format!("publisher refused: {e}")),
        };
        self.0.push(row);
    }
}

/// Sends `PER_CORRUPTION` messages of each corruption through `send`.
fn each_corruption(rng: &mut SplitMix64, mut send: impl FnMut(Corruption, &mut SplitMix64, u64) -> bool) -> usize {
    let mut sent = 0;
    for c in CORRUPTIONS {
        for k in 0..PER_CORRUPTION as u64 {
            sent += usize::from(send(c, rng, k));
            std::thread::sleep(Duration::from_micros(500));
        }
    }
    sent
}

#[test]
fn a_rogue_publisher_on_every_service_is_rejected_and_the_cell_holds() {
    cell_ipc::iceoryx2::prelude::set_log_level(cell_ipc::iceoryx2::prelude::LogLevel::Error);
    let dir = tempfile::tempdir().unwrap();
    let config_path = shipped_config(dir.path(), tolerate_vm_stalls);
    let config = cell_config::load_file(&config_path).unwrap().config;
    let name = unique_cell("rogue");
    let (left, right) = (ArmWatch::start(&name, ArmId::Left), ArmWatch::start(&name, ArmId::Right));
    let mut cell = RunningCell::start(&name, &["--config", config_path.to_str().unwrap()]);
    let before = cell.wait_all_running(Duration::from_secs(60));
    // The inference process takes frames, and the planner's start-up grasp attempt
    // runs; the rogue comes once both arms report.
    let q_left = left.wait_until(Duration::from_secs(20), "left arm state", |_| true).q;
    right.wait_until(Duration::from_secs(20), "right arm state", |_| true);
    std::thread::sleep(Duration::from_secs(2));
    let left_before_attack = left.snapshot().len();
    assert!(left_before_attack > 0);

    let seed = 0x005E_ED0F_0BAD;
    let mut rng = SplitMix64::new(seed);
    let node = CellNode::create(&name, "rogue").unwrap();
    let mut table = Table(Vec::new());
    for arm in [ArmId::Left, ArmId::Right] {
        let side = arm.name();
        table.row(&format!("arm/{side}/command"), node.arm_command_publisher(arm).map(|p| {
            let mut n = each_corruption(&mut rng, |c, r, k| p.send_copy(arm_command(c, r, k)).is_ok());
            // The flood: 10 000 random commands as fast as they go.
            for _ in 0..10_000 {
                n += usize::from(p.send_copy(random_bytes::<ArmCommand>(&mut rng)).is_ok());
            }
            n
        }));
        let q = if arm == ArmId::Left { q_left } else { right.latest().unwrap().q };
        table.row(&format!("planner/trajectory/{side}"), node.trajectory_publisher(arm).map(|p| {
            each_corruption(&mut rng, |c, r, k| cell_ipc::send_trajectory(&p, &trajectory(c, r, k, q)).is_ok())
        }));
        table.row(&format!("arm/{side}/gripper"), node.gripper_command_publisher(arm).map(|p| each_corruption(&mut rng, |c, r, k| p.send_copy(gripper(c, r, k)).is_ok())));
        table.row(&format!("arm/{side}/state"), node.arm_state_publisher(arm).map(|p| each_corruption(&mut rng, |c, r, k| p.send_copy(arm_state(c, r, k)).is_ok())));
    }
    table.row("inference/candidates", node.candidates_publisher().map(|p| each_corruption(&mut rng, |c, r, k| p.send_copy(candidates(c, r, k)).is_ok())));
    table.row("supervisor/trial", node.trial_command_publisher().map(|p| each_corruption(&mut rng, |c, r, k| p.send_copy(trial_command(c, r, k)).is_ok())));
    table.row("planner/holding_request", node.holding_request_publisher().map(|p| each_corruption(&mut rng, |c, r, k| p.send_copy(holding_request(c, r, k)).is_ok())));
    let h = &config.qos.health;
    let health_qos = ServiceQos::health(h.max_publishers as usize, h.max_subscribers as usize, h.subscriber_buffer as usize);
    table.row("health", node.health_publisher(&health_qos).map(|p| each_corruption(&mut rng, |c, r, k| p.send_copy(health(c, r, k)).is_ok())));
    let f = &config.qos.frame;
    let frame_qos = ServiceQos::frame(f.max_subscribers as usize, f.subscriber_buffer as usize);
    let layout = FrameLayout::new(config.camera.width, config.camera.height);
    table.row("camera/frame", node.frame_publisher(&frame_qos, layout.payload_len()).map(|p| {
        let notifier = node.notifier(&node.names().camera_frame()).unwrap();
        let mut n = 0;
        for (k, c) in CORRUPTIONS.iter().enumerate() {
            let sent = publish_frame(&p, layout, 50_000 + k as u64, |h, payload| {
                payload.fill(0);
                match c {
                    // A header that claims more payload than the sample holds.
                    Corruption::RandomBytes => h.depth_len = payload.len() as u64 * 2,
                    Corruption::NanFields => h.intrinsics.fx = f64::NAN,
                    Corruption::Stale => {
                        h.width = 640;
                        h.height = 480;
                    }
                    Corruption::OtherVersion => h.pixel_format = 99,
                }
            });
            n += usize::from(sent.is_ok());
            let _ = notifier.notify();
            std::thread::sleep(Duration::from_millis(200));
        }
        n
    }));
    // Let every consumer drain and report.
    std::thread::sleep(Duration::from_secs(3));

    let after = cell.wait_all_running(Duration::from_secs(10));
    let mut problems = Vec::new();
    for p in before.as_slice() {
        let now = after.as_slice().iter().find(|q| q.name == p.name).unwrap();
        if now.pid != p.pid || now.restarts != p.restarts || now.state != ProcessRunState::Running as u32 {
            problems.push(format!("{} disturbed: pid {} -> {}, restarts {} -> {}", p.name.as_str(), p.pid, now.pid, p.restarts, now.restarts));
        }
    }
    let rejected = |name: &str| after.as_slice().iter().find(|p| p.name.as_str() == name).map_or(0, |p| p.rejected);
    // A consumer counts rejections when one of its inputs let the rogue in (a
    // service whose publishers are all taken refuses it, which the table shows).
    let sent = |service: &str| table.0.iter().any(|(s, n, _)| s == service && *n > 0);
    let consumers: [(&str, &[&str]); 4] = [
        ("torque_loop_left", &["arm/left/command", "planner/trajectory/left"]),
        ("torque_loop_right", &["arm/right/command", "planner/trajectory/right"]),
        ("inference", &["camera/frame"]),
        ("planner", &["inference/candidates"]),
    ];
    for (consumer, inputs) in consumers {
        if inputs.iter().any(|i| sent(i)) && rejected(consumer) == 0 {
            problems.push(format!("{consumer} counted no rejected message"));
        }
    }
    let torque_loop_states = |watch: &ArmWatch| -> Vec<ArmState> { watch.snapshot().into_iter().filter(|s| s.header.sequence < ROGUE_SEQUENCE).collect() };
    for (arm, watch) in [(ArmId::Left, &left), (ArmId::Right, &right)] {
        let states = torque_loop_states(watch);
        if check_arm_states(arm, &states, &mut problems) != 1 {
            problems.push(format!("{} torque loop restarted", arm.name()));
        }
    }
    // The holding arm never moved: no rogue command, trajectory or holding request took.
    let drift = torque_loop_states(&left)[left_before_attack..].iter().flat_map(|s| s.q.iter().zip(&q_left).map(|(a, b)| (a - b).abs())).fold(0.0f64, f64::max);
    if drift > 2e-3 {
        problems.push(format!("the holding arm moved {drift:.4} rad during the attack"));
    }

    println!("\n {:<26} {:>8}  outcome", "service", "messages");
    for (service, n, outcome) in &table.0 {
        println!(" {service:<26} {n:>8}  {outcome}");
    }
    println!(
        "\n rejected in cell status: torque_loop_left {}, torque_loop_right {}, inference {}, planner {}; holding arm drift {drift:.5} rad; no process restarted: {}",
        rejected("torque_loop_left"),
        rejected("torque_loop_right"),
        rejected("inference"),
        rejected("planner"),
        problems.iter().all(|p| !p.contains("disturbed"))
    );
    assert!(problems.is_empty(), "unexpected outcomes:\n{}", problems.join("\n"));
}
