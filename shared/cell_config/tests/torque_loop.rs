//! The arm backends, `[torque_loop]`, `[sim]` and the torque-loop processes of the
//! shipped cell description, and broken variants of them: every error names the right
//! key and line.

use std::path::Path;
use std::time::Duration;

use cell_config::{
    load_embedded_default, parse_str, ArmBackend, ErrorKind,
    EMBEDDED_DEFAULT, EXTERNAL_INPUT_SERVICES, SUPERVISOR_SERVICES,
};

mod common;
use common::{edited, errors_of, line_of, only_error, FILE, error_for};

fn loads(text: &str) -> cell_config::CellConfig {
    parse_str(text, FILE, Path::new("/cell/rt_config"))
        .unwrap_or_else(|e| panic!("expected the text to load:\n{e}"))
        .config
}

// ---------------------------------------------------------------- the defaults

#[test]
fn embedded_default_has_the_documented_values() {
    let c = load_embedded_default()
        .unwrap_or_else(|e| panic!("{e}"))
        .config;

    for arm in [&c.arms.left, &c.arms.right] {
        assert_eq!(arm.backend, ArmBackend::Sim);
        assert_eq!(arm.robot_ip, None);
        assert_eq!(arm.robot_addr(), None);
        assert!(cell_config::fr3_within_limits(&arm.q_start));
    }
    assert_eq!(c.arms.left.q_start, c.holding.q_default);
    assert_eq!(
        c.arms.right.q_start,
        [1.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
    );

    let t = &c.torque_loop;
    assert_eq!(
        t.stiffness,
        [600.0, 600.0, 600.0, 600.0, 300.0, 250.0, 150.0]
    );
    assert_eq!(t.damping, [50.0, 50.0, 50.0, 50.0, 20.0, 20.0, 10.0]);
    assert_eq!(t.command_timeout_ms, 200);
    assert_eq!(t.command_timeout(), Duration::from_millis(200));
    assert_eq!(t.command_timeout_ns(), 200_000_000);
    assert_eq!(t.stale_trajectory_ms, 200);
    assert_eq!(t.stale_trajectory(), Duration::from_millis(200));
    assert_eq!(t.stale_trajectory_ns(), 200_000_000);
    assert_eq!(t.max_tracking_error_rad, 0.1);
    assert_eq!(t.stop_limit_fraction, 0.5);
    assert_eq!(t.torque_limit_fraction, 0.95);
    assert_eq!(t.force_filter_hz, 10.0);
    assert_eq!(t.realtime.fifo_priority, 80);
    assert!(t.realtime.wants_fifo());
    assert!(t.realtime.lock_memory);
    assert_eq!(t.realtime.stack_prefault_kb, 512);
    assert_eq!(t.stretch.speed_m_s, 0.05);
    assert_eq!(t.stretch.force_threshold_n, 2.0);
    assert_eq!(t.stretch.max_distance_m, 0.9);
    assert_eq!(t.stretch.acceleration_m_s2, 0.5);

    let s = &c.sim;
    assert_eq!(s.seed, 1);
    assert_eq!(s.torque_noise_std_nm, 0.05);
    assert_eq!(s.friction_compensation_error, 0.2);
    assert_eq!(s.substeps, 4);
    assert_eq!(s.max_consecutive_lost, 20);
    assert_eq!(s.cloth.slack_length_m, 0.8);
    assert_eq!(s.cloth.stiffness_n_m, 200.0);
    assert_eq!(s.cloth.thickness_m, 0.004);

    let left = c.process("torque_loop_left").expect("torque_loop_left");
    assert_eq!(left.binary, "cell-torque-loop");
    assert_eq!(left.args, ["--arm", "left"]);
    assert!(left.enabled);
    assert_eq!(left.publishes, ["arm/left/state", "health"]);
    assert_eq!(
        left.subscribes,
        [
            "planner/trajectory/left",
            "arm/left/command",
            "arm/left/gripper",
            "arm/right/state"
        ]
    );
    let right = c.process("torque_loop_right").expect("torque_loop_right");
    assert_eq!(right.binary, "cell-torque-loop");
    assert_eq!(right.args, ["--arm", "right"]);
    assert_eq!(right.publishes, ["arm/right/state", "health"]);
    assert_eq!(
        right.subscribes,
        [
            "planner/trajectory/right",
            "arm/right/command",
            "arm/right/gripper",
            "arm/left/state"
        ]
    );
    // Every enabled process fits [qos.health].
    let health = c
        .enabled_processes()
        .filter(|p| p.publishes_service("health"))
        .count();
    assert!(health <= c.qos.health.max_publishers as usize);
}

// ---------------------------------------------------------------- ranges

#[test]
fn every_new_range_names_its_key_and_line() {
    // (replace, by, key path)
    let cases: &[(&str, &str, &str)] = &[
        (
            "stiffness = [600.0, 600.0, 600.0, 600.0, 300.0,",
            "stiffness = [600.0, 600.0, 600.0, 600.0, 3500.0,",
            "torque_loop.stiffness[4]",
        ),
        (
            "stiffness = [600.0,",
            "stiffness = [-1.0,",
            "torque_loop.stiffness[0]",
        ),
        (
            "damping = [50.0, 50.0,",
            "damping = [50.0, 250.0,",
            "torque_loop.damping[1]",
        ),
        (
            "damping = [50.0, 50.0, 50.0, 50.0, 20.0, 20.0, 10.0]",
            "damping = [50.0, 50.0, 50.0, 50.0, 20.0, 20.0, -0.5]",
            "torque_loop.damping[6]",
        ),
        (
            "command_timeout_ms = 200",
            "command_timeout_ms = 10",
            "torque_loop.command_timeout_ms",
        ),
        (
            "command_timeout_ms = 200",
            "command_timeout_ms = 5001",
            "torque_loop.command_timeout_ms",
        ),
        (
            "stale_trajectory_ms = 200",
            "stale_trajectory_ms = 0",
            "torque_loop.stale_trajectory_ms",
        ),
        (
            "stale_trajectory_ms = 200",
            "stale_trajectory_ms = 10001",
            "torque_loop.stale_trajectory_ms",
        ),
        (
            "max_tracking_error_rad = 0.1",
            "max_tracking_error_rad = 0.0005",
            "torque_loop.max_tracking_error_rad",
        ),
        (
            "max_tracking_error_rad = 0.1",
            "max_tracking_error_rad = 0.6",
            "torque_loop.max_tracking_error_rad",
        ),
        (
            "stop_limit_fraction = 0.5",
            "stop_limit_fraction = 0.01",
            "torque_loop.stop_limit_fraction",
        ),
        (
            "stop_limit_fraction = 0.5",
            "stop_limit_fraction = 1.01",
            "torque_loop.stop_limit_fraction",
        ),
        (
            "torque_limit_fraction = 0.95",
            "torque_limit_fraction = 0.05",
            "torque_loop.torque_limit_fraction",
        ),
        (
            "torque_limit_fraction = 0.95",
            "torque_limit_fraction = 1.5",
            "torque_loop.torque_limit_fraction",
        ),
        (
            "force_filter_hz = 10.0",
            "force_filter_hz = 0.0",
            "torque_loop.force_filter_hz",
        ),
        (
            "force_filter_hz = 10.0",
            "force_filter_hz = 600.0",
            "torque_loop.force_filter_hz",
        ),
        (
            "fifo_priority = 80",
            "fifo_priority = 100",
            "torque_loop.realtime.fifo_priority",
        ),
        (
            "stack_prefault_kb = 512",
            "stack_prefault_kb = 70000",
            "torque_loop.realtime.stack_prefault_kb",
        ),
        (
            "speed_m_s = 0.05",
            "speed_m_s = 0.0",
            "torque_loop.stretch.speed_m_s",
        ),
        (
            "speed_m_s = 0.05",
            "speed_m_s = 0.3",
            "torque_loop.stretch.speed_m_s",
        ),
        (
            "force_threshold_n = 2.0",
            "force_threshold_n = 0.0",
            "torque_loop.stretch.force_threshold_n",
        ),
        (
            "force_threshold_n = 2.0",
            "force_threshold_n = 60",
            "torque_loop.stretch.force_threshold_n",
        ),
        (
            "max_distance_m = 0.9",
            "max_distance_m = 0.05",
            "torque_loop.stretch.max_distance_m",
        ),
        (
            "max_distance_m = 0.9",
            "max_distance_m = 1.6",
            "torque_loop.stretch.max_distance_m",
        ),
        (
            "acceleration_m_s2 = 0.5",
            "acceleration_m_s2 = -1.0",
            "torque_loop.stretch.acceleration_m_s2",
        ),
        (
            "acceleration_m_s2 = 0.5",
            "acceleration_m_s2 = 6.0",
            "torque_loop.stretch.acceleration_m_s2",
        ),
        (
            "torque_noise_std_nm = 0.05",
            "torque_noise_std_nm = 1.5",
            "sim.torque_noise_std_nm",
        ),
        (
            "torque_noise_std_nm = 0.05",
            "torque_noise_std_nm = -0.01",
            "sim.torque_noise_std_nm",
        ),
        (
            "friction_compensation_error = 0.2",
            "friction_compensation_error = 1.2",
            "sim.friction_compensation_error",
        ),
        ("substeps = 4", "substeps = 0", "sim.substeps"),
        ("substeps = 4", "substeps = 33", "sim.substeps"),
        (
            "max_consecutive_lost = 20",
            "max_consecutive_lost = 0",
            "sim.max_consecutive_lost",
        ),
        (
            "max_consecutive_lost = 20",
            "max_consecutive_lost = 1001",
            "sim.max_consecutive_lost",
        ),
        (
            "slack_length_m = 0.8",
            "slack_length_m = 0.01",
            "sim.cloth.slack_length_m",
        ),
        (
            "slack_length_m = 0.8",
            "slack_length_m = 2.5",
            "sim.cloth.slack_length_m",
        ),
        (
            "stiffness_n_m = 200.0",
            "stiffness_n_m = 0.5",
            "sim.cloth.stiffness_n_m",
        ),
        (
            "stiffness_n_m = 200.0",
            "stiffness_n_m = 20000.0",
            "sim.cloth.stiffness_n_m",
        ),
        (
            "thickness_m = 0.004",
            "thickness_m = 0.1",
            "sim.cloth.thickness_m",
        ),
        (
            "thickness_m = 0.004",
            "thickness_m = -0.001",
            "sim.cloth.thickness_m",
        ),
    ];
    for (from, to, key) in cases {
        let text = edited(from, to);
        let e = only_error(&text);
        assert_eq!(e.kind, ErrorKind::Invalid, "{from} -> {to}: {e}");
        assert_eq!(e.key, *key, "{from} -> {to}: {e}");
        let line = line_of(&text, to);
        assert_eq!(e.line, Some(line), "{from} -> {to}: {e}");
        let shown = e.to_string();
        assert!(
            shown.starts_with(&format!("{FILE}:{line}: {key} = ")) && shown.contains(": expected "),
            "{shown}"
        );
    }
}

#[test]
fn range_messages_read_as_documented() {
    let text = edited("speed_m_s = 0.05", "speed_m_s = 0.0");
    let line = line_of(&text, "speed_m_s = 0.0");
    assert_eq!(
        only_error(&text).to_string(),
        format!("{FILE}:{line}: torque_loop.stretch.speed_m_s = 0: expected > 0 and <= 0.25 (metres per second)")
    );

    let text = edited("command_timeout_ms = 200", "command_timeout_ms = 10");
    let line = line_of(&text, "command_timeout_ms = 10");
    assert_eq!(
        only_error(&text).to_string(),
        format!(
            "{FILE}:{line}: torque_loop.command_timeout_ms = 10: expected 20..=5000 (milliseconds)"
        )
    );

    let text = edited("stiffness = [600.0,", "stiffness = [3000.5,");
    let line = line_of(&text, "stiffness = [3000.5,");
    assert_eq!(
        only_error(&text).to_string(),
        format!("{FILE}:{line}: torque_loop.stiffness[0] = 3000.5: expected 0..=3000 (Nm/rad)")
    );
}

#[test]
fn range_edges_are_accepted() {
    let mut text = EMBEDDED_DEFAULT.to_string();
    for (from, to) in [
        ("command_timeout_ms = 200", "command_timeout_ms = 20"),
        ("stale_trajectory_ms = 200", "stale_trajectory_ms = 10000"),
        ("fifo_priority = 80", "fifo_priority = 0"),
        ("speed_m_s = 0.05", "speed_m_s = 0.25"),
        ("stack_prefault_kb = 512", "stack_prefault_kb = 65536"),
        ("thickness_m = 0.004", "thickness_m = 0.0"),
        ("substeps = 4", "substeps = 32"),
        ("lock_memory = true", "lock_memory = false"),
    ] {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        text = text.replacen(from, to, 1);
    }
    let c = loads(&text);
    assert_eq!(c.torque_loop.command_timeout(), Duration::from_millis(20));
    assert!(!c.torque_loop.realtime.wants_fifo());
    assert!(!c.torque_loop.realtime.lock_memory);
    assert_eq!(c.sim.substeps, 32);
}

#[test]
fn several_new_violations_are_all_reported_in_line_order() {
    let mut text = EMBEDDED_DEFAULT.to_string();
    for (from, to) in [
        ("damping = [50.0, 50.0,", "damping = [50.0, 250.0,"),
        ("fifo_priority = 80", "fifo_priority = 100"),
        ("max_distance_m = 0.9", "max_distance_m = 2.0"),
        ("substeps = 4", "substeps = 0"),
        ("thickness_m = 0.004", "thickness_m = 0.1"),
    ] {
        text = text.replacen(from, to, 1);
    }
    let errs = errors_of(&text);
    let keys: Vec<&str> = errs.iter().map(|e| e.key.as_str()).collect();
    assert_eq!(
        keys,
        [
            "torque_loop.damping[1]",
            "torque_loop.realtime.fifo_priority",
            "torque_loop.stretch.max_distance_m",
            "sim.substeps",
            "sim.cloth.thickness_m",
        ],
        "{errs}"
    );
}

// ---------------------------------------------------------------- structure

#[test]
fn unknown_key_in_torque_loop_stretch() {
    let text = edited("speed_m_s = 0.05", "speed_m_s = 0.05\nspeed_ms = 0.05");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::UnknownKey);
    assert_eq!(e.key, "torque_loop.stretch.speed_ms");
    let line = line_of(&text, "speed_ms = 0.05");
    assert_eq!(
        e.to_string(),
        format!(
            "{FILE}:{line}: unknown key `torque_loop.stretch.speed_ms`; expected one of: `speed_m_s`, `force_threshold_n`, `max_distance_m`, `acceleration_m_s2`"
        )
    );
}

#[test]
fn unknown_keys_in_the_other_new_tables() {
    let text = edited("substeps = 4", "substeps = 4\nsub_steps = 4");
    let e = only_error(&text);
    assert_eq!(e.key, "sim.sub_steps");
    assert_eq!(e.line, Some(line_of(&text, "sub_steps")));

    let text = edited("thickness_m = 0.004", "thickness_m = 0.004\nmass_kg = 0.2");
    let e = only_error(&text);
    assert_eq!(e.key, "sim.cloth.mass_kg");

    let text = edited("lock_memory = true", "lock_memory = true\npriority = 3");
    let e = only_error(&text);
    assert_eq!(e.key, "torque_loop.realtime.priority");

    let text = edited(
        "q_start = [1.0, -0.785,",
        "home = 1\nq_start = [0.0, -0.785,",
    );
    let e = only_error(&text);
    assert_eq!(e.key, "arms.right.home");
    assert!(e.message.contains("`robot_ip`"), "{}", e.message);
}

#[test]
fn missing_new_keys_are_reported_at_their_table() {
    let text = edited("stiffness_n_m = 200.0\n", "");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::MissingKey);
    assert_eq!(e.key, "sim.cloth.stiffness_n_m");
    assert_eq!(e.line, Some(line_of(&text, "[sim.cloth]")));

    let text = edited(
        "q_start = [1.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]\n",
        "",
    );
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::MissingKey);
    assert_eq!(e.key, "arms.right.q_start");
    assert_eq!(e.line, Some(line_of(&text, "[arms.right]")));
}

#[test]
fn wrong_types_in_the_new_keys() {
    let text = edited("fifo_priority = 80", "fifo_priority = -1");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::WrongType);
    assert_eq!(e.key, "torque_loop.realtime.fifo_priority");

    let text = edited("damping = [50.0, 50.0,", "damping = [50.0, \"soft\",");
    let e = only_error(&text);
    assert_eq!(e.key, "torque_loop.damping[1]");

    let text = edited(
        "stiffness = [600.0, 600.0, 600.0, 600.0, 300.0, 250.0, 150.0]",
        "stiffness = [600.0, 600.0, 600.0, 600.0, 250.0, 150.0]",
    );
    let e = only_error(&text);
    assert_eq!(e.key, "torque_loop.stiffness");
    assert!(
        e.message
            .contains("expected an array of length 7, got 6 elements"),
        "{}",
        e.message
    );
}

// ---------------------------------------------------------------- arm backends

const LEFT_BACKEND: &str = "backend = \"sim\"\n# robot_ip = \"172.16.0.2\"";
const RIGHT_BACKEND: &str = "backend = \"sim\"\n# robot_ip = \"172.16.1.2\"";

#[test]
fn fci_backend_without_robot_ip_fails_naming_the_key() {
    let text = edited(LEFT_BACKEND, "backend = \"fci\"");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert_eq!(e.key, "arms.left.robot_ip");
    assert_eq!(e.line, Some(line_of(&text, "[arms.left]")));
    assert!(
        e.message
            .starts_with("arms.left.robot_ip: missing; required when arms.left.backend = \"fci\""),
        "{}",
        e.message
    );
}

#[test]
fn robot_ip_that_is_not_an_ipv4_address_fails_naming_the_key() {
    let text = edited(RIGHT_BACKEND, "backend = \"fci\"\nrobot_ip = \"not-an-ip\"");
    let e = only_error(&text);
    assert_eq!(e.key, "arms.right.robot_ip");
    let line = line_of(&text, "robot_ip = \"not-an-ip\"");
    assert_eq!(
        e.to_string(),
        format!("{FILE}:{line}: arms.right.robot_ip = \"not-an-ip\": expected an IPv4 address such as \"172.16.0.2\" (the arm's control unit)")
    );

    // An IPv6 address, or one with a port, is not accepted either; nor is a bad one
    // with the simulated backend.
    for bad in ["\"::1\"", "\"172.16.0.2:1337\"", "\"172.16.0.256\""] {
        let text = edited(
            RIGHT_BACKEND,
            &format!("backend = \"sim\"\nrobot_ip = {bad}"),
        );
        let e = only_error(&text);
        assert_eq!(e.key, "arms.right.robot_ip", "{bad}");
    }
}

#[test]
fn fci_backend_with_robot_ip_loads() {
    let text = edited(LEFT_BACKEND, "backend = \"fci\"\nrobot_ip = \"172.16.0.2\"");
    let c = loads(&text);
    assert_eq!(c.arms.left.backend, ArmBackend::Fci);
    assert_eq!(c.arms.left.backend.as_str(), "fci");
    assert_eq!(c.arms.left.robot_ip.as_deref(), Some("172.16.0.2"));
    assert_eq!(
        c.arms.left.robot_addr(),
        Some(std::net::Ipv4Addr::new(172, 16, 0, 2))
    );
    assert_eq!(c.arms.right.backend, ArmBackend::Sim);
}

#[test]
fn backend_defaults_to_sim_and_unknown_backends_are_rejected() {
    let text = edited(RIGHT_BACKEND, "");
    let c = loads(&text);
    assert_eq!(c.arms.right.backend, ArmBackend::Sim);
    assert_eq!(ArmBackend::default(), ArmBackend::Sim);

    let text = edited(RIGHT_BACKEND, "backend = \"ros\"");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::WrongType);
    assert_eq!(e.key, "arms.right.backend");
    assert_eq!(e.line, Some(line_of(&text, "backend = \"ros\"")));
    assert!(
        e.message.contains("expected one of: \"sim\", \"fci\""),
        "{}",
        e.message
    );

    // Lowercase only.
    let text = edited(RIGHT_BACKEND, "backend = \"FCI\"");
    assert_eq!(only_error(&text).key, "arms.right.backend");
}

// ---------------------------------------------------------------- q_start

#[test]
fn q_start_outside_fr3_limits_names_the_joint() {
    let text = edited(
        "q_start = [1.0, -0.785, 0.0, -2.356,",
        "q_start = [1.0, -0.785, 0.0, -0.1,",
    );
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::Invalid);
    assert_eq!(e.key, "arms.right.q_start[3]");
    let line = line_of(&text, "q_start = [1.0, -0.785, 0.0, -0.1,");
    assert_eq!(
        e.to_string(),
        format!("{FILE}:{line}: arms.right.q_start[3] = -0.1: FR3 joint 4 (index 3) is above its upper limit -0.1518 rad; expected -3.0421..=-0.1518 (radians)")
    );

    let text = edited(
        "q_start = [0.0, -0.877, 0.0, -2.085, 0.0, 2.779, 0.785]",
        "q_start = [-3.0, -0.877, 0.0, -2.085, 0.0, 2.779, 0.785]",
    );
    let e = only_error(&text);
    assert_eq!(e.key, "arms.left.q_start[0]");
    assert!(e.message.contains("lower limit -2.7437"), "{}", e.message);
}

// ---------------------------------------------------------------- process graph

#[test]
fn supervisor_and_external_inputs_are_the_documented_services() {
    assert_eq!(
        SUPERVISOR_SERVICES,
        [
            "supervisor/status",
            "supervisor/control",
            "supervisor/holding_status",
            "supervisor/trial",
            "arm/left/command",
            "arm/right/command",
            "planner/trajectory/left"
        ]
    );
    assert_eq!(
        EXTERNAL_INPUT_SERVICES,
        [
            "inference/candidates",
            "planner/trajectory/left",
            "planner/trajectory/right",
            "arm/left/gripper",
            "arm/right/gripper"
        ]
    );
    for s in SUPERVISOR_SERVICES.iter().chain(EXTERNAL_INPUT_SERVICES) {
        assert!(cell_config::is_known_service(s), "{s}");
    }
    // The shipped graph relies on them: no process publishes the supervisor's own
    // services; the candidates come from inference, or from a tool when it is off.
    let c = load_embedded_default().unwrap().config;
    for s in ["supervisor/status", "supervisor/control"] {
        assert!(!c.processes.iter().any(|p| p.publishes_service(s)), "{s}");
    }
    assert!(c.process("inference").unwrap().publishes_service("inference/candidates"));
}

#[test]
fn external_inputs_may_be_subscribed_without_a_publisher() {
    let text = format!(
        "{EMBEDDED_DEFAULT}
[[process]]
name = \"operator_probe\"
binary = \"probe\"
subscribes = [\"planner/trajectory/left\", \"planner/trajectory/right\", \"arm/left/gripper\", \"arm/right/gripper\", \"arm/left/command\", \"arm/right/command\", \"supervisor/status\"]
"
    );
    let c = loads(&text);
    assert_eq!(c.processes.len(), 6);
}

#[test]
fn unknown_or_unpublished_subscriptions_still_fail() {
    // Unknown service.
    let text = edited(
        "subscribes = [\"planner/trajectory/left\",",
        "subscribes = [\"planner/trajectory/middle\",",
    );
    let e = only_error(&text);
    assert_eq!(e.key, "process[3].subscribes[0]");
    assert_eq!(e.line, Some(line_of(&text, "planner/trajectory/middle")));
    assert!(e.message.contains("unknown service"), "{}", e.message);

    // A known service that is neither exempt nor published (inference is off).
    let text = edited(
        "\"arm/left/gripper\", \"arm/right/state\"]",
        "\"arm/left/gripper\", \"inference/fields\"]",
    )
    .replace("name = \"inference\"\n", "name = \"inference\"\nenabled = false\n");
    let e = only_error(&text);
    assert_eq!(e.key, "process[3].subscribes[3]");
    assert!(
        e.message.contains(
            "process `torque_loop_left` subscribes to `inference/fields` but no enabled process publishes it"
        ),
        "{}",
        e.message
    );

    // Disabling the right torque loop leaves the left one without the partner state.
    let text = edited(
        "name = \"torque_loop_right\"",
        "name = \"torque_loop_right\"\nenabled = false",
    );
    let errs = errors_of(&text);
    // The planner and the camera (following the cloth in simulation) read the right arm's state as well.
    assert_eq!(errs.len(), 3, "{errs}");
    assert!(error_for(&errs, "process[3].subscribes[3]").message.contains("`arm/right/state`"));
    assert!(error_for(&errs, "process[2].subscribes[3]").message.contains("process `planner`"));
    assert!(error_for(&errs, "process[0].subscribes[1]").message.contains("process `camera`"));
}

#[test]
fn health_publishers_must_fit_the_qos() {
    let text = edited("max_publishers = 16", "max_publishers = 3");
    let e = only_error(&text);
    assert_eq!(e.key, "qos.health.max_publishers");
    assert!(
        e.message.contains("5 enabled processes publish `health` (camera, inference, planner, torque_loop_left, torque_loop_right); expected >= 5"),
        "{}",
        e.message
    );
    let text = edited("max_publishers = 16", "max_publishers = 5");
    loads(&text);
}
