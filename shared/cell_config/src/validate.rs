//! Semantic validation of a deserialized [`CellConfig`]: ranges, units and the
//! cross-field rules of the cell (FR3 joint limits, the arm backends, the process graph). Produces [`Violation`]s that name the key path; the
//! loader turns them into [`crate::ConfigError`]s with file and line.
//!
//! All rules are checked; nothing stops at the first problem.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Display;

use crate::fr3::{FR3_Q_LOWER, FR3_Q_UPPER};
use crate::schema::{ArmBackend, ArmConfig, CameraSource, CellConfig, Pose, ProcessConfig};
use crate::services::{is_known_service, FRAME_SERVICE, HEALTH_SERVICE, KNOWN_SERVICES};

/// Services provided by the supervisor side of the cell itself, so that a `[[process]]`
/// may subscribe to them without another `[[process]]` publishing them. The supervisor
/// publishes keepalives and stop commands on `arm/<side>/command`, and moves the
/// holding arm on request (`planner/trajectory/left`, `supervisor/holding_status`).
pub const SUPERVISOR_SERVICES: &[&str] = &[
    "supervisor/status",
    "supervisor/control",
    "supervisor/holding_status",
    "supervisor/trial",
    "arm/left/command",
    "arm/right/command",
    "planner/trajectory/left",
];

/// Inputs that operator tools (`cell arm ...`) may publish when no process does, so a
/// `[[process]]` may subscribe to them without another `[[process]]` publishing them.
/// `inference/candidates`: recorded or hand-made candidates, replayed by a tool or a
/// test harness, drive the planner without the model.
pub const EXTERNAL_INPUT_SERVICES: &[&str] = &[
    "inference/candidates",
    "planner/trajectory/left",
    "planner/trajectory/right",
    "arm/left/gripper",
    "arm/right/gripper",
];

/// Allowed distance between the two arm bases, metres.
pub const ARM_BASE_DISTANCE_M: (f64, f64) = (0.5, 1.5);

/// One broken rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation {
    /// Key path, e.g. `camera.rate_hz`, `holding.q_default[3]`, `process[1].name`.
    pub key: String,
    /// Complete message, starting with the key path.
    pub message: String,
}

/// Checks every rule and returns all violations (empty = valid).
pub fn validate(config: &CellConfig) -> Vec<Violation> {
    let mut c = Checker::default();
    cell(&mut c, config);
    camera(&mut c, config);
    arms(&mut c, config);
    holding(&mut c, config);
    qos(&mut c, config);
    supervisor(&mut c, config);
    torque_loop(&mut c, config);
    sim(&mut c, config);
    world(&mut c, config);
    planner(&mut c, config);
    inference(&mut c, config);
    trial(&mut c, config);
    processes(&mut c, config);
    c.out
}

#[derive(Default)]
struct Checker {
    out: Vec<Violation>,
}

impl Checker {
    fn push(&mut self, key: impl Into<String>, message: impl Into<String>) {
        self.out.push(Violation {
            key: key.into(),
            message: message.into(),
        });
    }

    /// `key = value: expected lo..=hi (what)`.
    fn range_f(&mut self, key: &str, v: f64, lo: f64, hi: f64, what: &str) {
        if !(lo..=hi).contains(&v) {
            self.push(key, format!("{key} = {v}: expected {lo}..={hi} ({what})"));
        }
    }

    /// `key = value: expected > lo and <= hi (what)`: a range open at its lower end.
    fn range_f_above(&mut self, key: &str, v: f64, lo: f64, hi: f64, what: &str) {
        if !(v > lo && v <= hi) {
            self.push(
                key,
                format!("{key} = {v}: expected > {lo} and <= {hi} ({what})"),
            );
        }
    }

    /// [`Self::range_f`] for every element, keyed `key[i]`.
    fn range_each(&mut self, key: &str, vs: &[f64], lo: f64, hi: f64, what: &str) {
        for (i, v) in vs.iter().enumerate() {
            self.range_f(&format!("{key}[{i}]"), *v, lo, hi, what);
        }
    }

    fn range_i(&mut self, key: &str, v: impl Into<i128>, lo: i128, hi: i128, what: &str) {
        let v = v.into();
        if !(lo..=hi).contains(&v) {
            self.push(key, format!("{key} = {v}: expected {lo}..={hi} ({what})"));
        }
    }
}

fn quoted(s: &str) -> String {
    format!("{s:?}")
}

fn fmt_floats(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| x.to_string()).collect();
    format!("[{}]", items.join(", "))
}

fn list<T: Display>(items: impl IntoIterator<Item = T>) -> String {
    items
        .into_iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn cell(c: &mut Checker, cfg: &CellConfig) {
    let name = &cfg.cell.name;
    let ok_chars = name
        .chars()
        .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-');
    let len = name.chars().count();
    if !ok_chars || !(1..=32).contains(&len) {
        c.push(
            "cell.name",
            format!(
                "cell.name = {}: expected 1..=32 characters from [A-Za-z0-9_-] (it prefixes every iceoryx2 service name)",
                quoted(name)
            ),
        );
    }
}

fn camera(c: &mut Checker, cfg: &CellConfig) {
    let cam = &cfg.camera;
    c.range_f(
        "camera.rate_hz",
        cam.rate_hz,
        0.1,
        120.0,
        "frames per second",
    );
    c.range_i("camera.width", cam.width, 16, 4096, "pixels");
    c.range_i("camera.height", cam.height, 16, 4096, "pixels");

    let r = &cam.replay;
    if r.dir.as_os_str().is_empty() {
        c.push(
            "camera.replay.dir",
            "camera.replay.dir = \"\": expected a non-empty directory path (relative to this file's directory)",
        );
    }
    c.range_i(
        "camera.replay.cache_mb",
        r.cache_mb,
        0,
        16384,
        "MiB for decoded frames",
    );
    c.range_f(
        "camera.replay.fallback_depth_m",
        r.fallback_depth_m,
        0.2,
        10.0,
        "metres",
    );

    let k = &cam.intrinsics;
    for (name, v) in [("fx", k.fx), ("fy", k.fy)] {
        if !(v.is_finite() && v > 0.0) {
            c.push(
                format!("camera.intrinsics.{name}"),
                format!("camera.intrinsics.{name} = {v}: expected a finite value > 0 (pixels)"),
            );
        }
    }
    for (name, v, limit, limit_key) in [
        ("cx", k.cx, cam.width, "camera.width"),
        ("cy", k.cy, cam.height, "camera.height"),
    ] {
        if !(v >= 0.0 && v < f64::from(limit)) {
            c.push(
                format!("camera.intrinsics.{name}"),
                format!(
                    "camera.intrinsics.{name} = {v}: expected 0..{limit} (pixels, inside {limit_key} = {limit})"
                ),
            );
        }
    }
    pose(c, "camera.pose_in_world", &cam.pose_in_world);
}

fn pose(c: &mut Checker, key: &str, p: &Pose) {
    for (i, v) in p.position.iter().enumerate() {
        if !(v.is_finite() && v.abs() <= 10.0) {
            c.push(
                format!("{key}.position[{i}]"),
                format!("{key}.position[{i}] = {v}: expected a finite value in -10..=10 (metres)"),
            );
        }
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    for (i, v) in p.euler_xyz.iter().enumerate() {
        if !(v.is_finite() && v.abs() <= two_pi) {
            let axis = ["roll", "pitch", "yaw"][i];
            c.push(
                format!("{key}.euler_xyz[{i}]"),
                format!(
                    "{key}.euler_xyz[{i}] = {v}: expected a finite angle in -2*pi..=2*pi (radians, {axis})"
                ),
            );
        }
    }
}

fn arms(c: &mut Checker, cfg: &CellConfig) {
    for (side, arm) in [("left", &cfg.arms.left), ("right", &cfg.arms.right)] {
        arm_backend(c, &format!("arms.{side}"), arm);
        fr3_joints(c, &format!("arms.{side}.q_start"), &arm.q_start);
    }
    let (l, r) = (&cfg.arms.left.base, &cfg.arms.right.base);
    pose(c, "arms.left.base", l);
    pose(c, "arms.right.base", r);
    let finite = |p: &Pose| p.position.iter().all(|v| v.is_finite());
    if finite(l) && finite(r) {
        let d = l.distance_to(r);
        let (lo, hi) = ARM_BASE_DISTANCE_M;
        if !(lo..=hi).contains(&d) {
            c.push(
                "arms.right.base.position",
                format!(
                    "arms.right.base.position = {}: distance to arms.left.base.position = {} is {:.3} m; expected {lo}..={hi} m (the arm bases are about 0.9 m apart in this cell)",
                    fmt_floats(&r.position),
                    fmt_floats(&l.position),
                    d
                ),
            );
        }
    }
}

/// `backend` / `robot_ip` of `[arms.<side>]` (`key` = `arms.<side>`).
fn arm_backend(c: &mut Checker, key: &str, arm: &ArmConfig) {
    let ip_key = format!("{key}.robot_ip");
    match &arm.robot_ip {
        Some(ip) if ip.parse::<std::net::Ipv4Addr>().is_err() => {
            c.push(
                ip_key.clone(),
                format!(
                    "{ip_key} = {}: expected an IPv4 address such as \"172.16.0.2\" (the arm's control unit)",
                    quoted(ip)
                ),
            );
        }
        None if arm.backend == ArmBackend::Fci => {
            c.push(
                ip_key.clone(),
                format!(
                    "{ip_key}: missing; required when {key}.backend = \"fci\" (the IPv4 address of the arm's control unit, e.g. \"172.16.0.2\")"
                ),
            );
        }
        _ => {}
    }
}

/// Each joint of `q` inside the FR3 limits; keys `key[j]`.
fn fr3_joints(c: &mut Checker, key: &str, q: &[f64; 7]) {
    for (j, v) in q.iter().enumerate() {
        let (lo, hi) = (FR3_Q_LOWER[j], FR3_Q_UPPER[j]);
        let key = format!("{key}[{j}]");
        let which = if v.is_nan() {
            "is not a number".to_string()
        } else if *v < lo {
            format!("is below its lower limit {lo} rad")
        } else if *v > hi {
            format!("is above its upper limit {hi} rad")
        } else {
            continue;
        };
        c.push(
            key.clone(),
            format!(
                "{key} = {v}: FR3 joint {} (index {j}) {which}; expected {lo}..={hi} (radians)",
                j + 1
            ),
        );
    }
}

fn holding(c: &mut Checker, cfg: &CellConfig) {
    for (name, q) in cfg.holding.in_order() {
        fr3_joints(c, &format!("holding.{name}"), q);
    }
}

fn qos(c: &mut Checker, cfg: &CellConfig) {
    let q = &cfg.qos;
    c.range_i(
        "qos.frame.max_subscribers",
        q.frame.max_subscribers,
        1,
        16,
        "subscribers",
    );
    c.range_i(
        "qos.frame.subscriber_buffer",
        q.frame.subscriber_buffer,
        1,
        8,
        "frames per subscriber",
    );
    c.range_i(
        "qos.health.max_publishers",
        q.health.max_publishers,
        2,
        64,
        "publishers",
    );
    c.range_i(
        "qos.health.max_subscribers",
        q.health.max_subscribers,
        1,
        16,
        "subscribers",
    );
    c.range_i(
        "qos.health.subscriber_buffer",
        q.health.subscriber_buffer,
        1,
        1024,
        "messages per subscriber",
    );
}

fn supervisor(c: &mut Checker, cfg: &CellConfig) {
    let s = &cfg.supervisor;
    c.range_i("supervisor.tick_ms", s.tick_ms, 5, 1000, "milliseconds");
    c.range_i(
        "supervisor.heartbeat_period_ms",
        s.heartbeat_period_ms,
        10,
        5000,
        "milliseconds",
    );
    if s.heartbeat_timeout_ms > 60_000 {
        c.push(
            "supervisor.heartbeat_timeout_ms",
            format!(
                "supervisor.heartbeat_timeout_ms = {}: expected <= 60000 (milliseconds)",
                s.heartbeat_timeout_ms
            ),
        );
    }
    let min_timeout = u128::from(s.heartbeat_period_ms) * 3;
    if u128::from(s.heartbeat_timeout_ms) < min_timeout {
        c.push(
            "supervisor.heartbeat_timeout_ms",
            format!(
                "supervisor.heartbeat_timeout_ms = {}: must be >= 3 * supervisor.heartbeat_period_ms = {min_timeout} (a process may miss two heartbeats before it counts as hung)",
                s.heartbeat_timeout_ms
            ),
        );
    }
    c.range_i(
        "supervisor.restart_backoff_initial_ms",
        s.restart_backoff_initial_ms,
        10,
        60_000,
        "milliseconds",
    );
    if s.restart_backoff_max_ms > 600_000 {
        c.push(
            "supervisor.restart_backoff_max_ms",
            format!(
                "supervisor.restart_backoff_max_ms = {}: expected <= 600000 (milliseconds)",
                s.restart_backoff_max_ms
            ),
        );
    }
    if s.restart_backoff_max_ms < s.restart_backoff_initial_ms {
        c.push(
            "supervisor.restart_backoff_max_ms",
            format!(
                "supervisor.restart_backoff_max_ms = {}: must be >= supervisor.restart_backoff_initial_ms = {}",
                s.restart_backoff_max_ms, s.restart_backoff_initial_ms
            ),
        );
    }
    c.range_i(
        "supervisor.stable_after_ms",
        s.stable_after_ms,
        100,
        3_600_000,
        "milliseconds",
    );
    c.range_i(
        "supervisor.shutdown_grace_ms",
        s.shutdown_grace_ms,
        100,
        60_000,
        "milliseconds",
    );
}

fn torque_loop(c: &mut Checker, cfg: &CellConfig) {
    let t = &cfg.torque_loop;
    c.range_each("torque_loop.stiffness", &t.stiffness, 0.0, 3000.0, "Nm/rad");
    c.range_each("torque_loop.damping", &t.damping, 0.0, 200.0, "Nm s/rad");
    c.range_i(
        "torque_loop.command_timeout_ms",
        t.command_timeout_ms,
        20,
        5000,
        "milliseconds",
    );
    c.range_i(
        "torque_loop.stale_trajectory_ms",
        t.stale_trajectory_ms,
        1,
        10_000,
        "milliseconds",
    );
    c.range_f(
        "torque_loop.max_tracking_error_rad",
        t.max_tracking_error_rad,
        0.001,
        0.5,
        "radians",
    );
    c.range_f(
        "torque_loop.stop_limit_fraction",
        t.stop_limit_fraction,
        0.05,
        1.0,
        "fraction of the FR3 acceleration and jerk limits",
    );
    c.range_f(
        "torque_loop.torque_limit_fraction",
        t.torque_limit_fraction,
        0.1,
        1.0,
        "fraction of the FR3 torque limits",
    );
    c.range_f(
        "torque_loop.force_filter_hz",
        t.force_filter_hz,
        0.1,
        500.0,
        "hertz",
    );

    let rt = &t.realtime;
    c.range_i(
        "torque_loop.realtime.fifo_priority",
        rt.fifo_priority,
        0,
        99,
        "SCHED_FIFO priority; 0 = do not request SCHED_FIFO",
    );
    c.range_i(
        "torque_loop.realtime.stack_prefault_kb",
        rt.stack_prefault_kb,
        0,
        65_536,
        "KiB",
    );

    let s = &t.stretch;
    c.range_f_above(
        "torque_loop.stretch.speed_m_s",
        s.speed_m_s,
        0.0,
        0.25,
        "metres per second",
    );
    c.range_f_above(
        "torque_loop.stretch.force_threshold_n",
        s.force_threshold_n,
        0.0,
        50.0,
        "newtons",
    );
    c.range_f(
        "torque_loop.stretch.max_distance_m",
        s.max_distance_m,
        0.1,
        1.5,
        "metres between the two TCPs",
    );
    c.range_f_above(
        "torque_loop.stretch.acceleration_m_s2",
        s.acceleration_m_s2,
        0.0,
        5.0,
        "metres per second squared",
    );
}

fn sim(c: &mut Checker, cfg: &CellConfig) {
    let s = &cfg.sim;
    c.range_f(
        "sim.torque_noise_std_nm",
        s.torque_noise_std_nm,
        0.0,
        1.0,
        "Nm",
    );
    c.range_f(
        "sim.friction_compensation_error",
        s.friction_compensation_error,
        0.0,
        1.0,
        "relative error",
    );
    c.range_i("sim.substeps", s.substeps, 1, 32, "substeps per 1 ms cycle");
    c.range_i(
        "sim.max_consecutive_lost",
        s.max_consecutive_lost,
        1,
        1000,
        "lost commands in a row",
    );
    let cl = &s.cloth;
    c.range_f(
        "sim.cloth.slack_length_m",
        cl.slack_length_m,
        0.05,
        2.0,
        "metres",
    );
    c.range_f(
        "sim.cloth.stiffness_n_m",
        cl.stiffness_n_m,
        1.0,
        10_000.0,
        "N/m",
    );
    c.range_f("sim.cloth.thickness_m", cl.thickness_m, 0.0, 0.08, "metres");
    let sc = &s.scene;
    c.range_each("sim.scene.cloth_size_m", &sc.cloth_size_m, 0.1, 1.5, "metres");
    c.range_i("sim.scene.particles", sc.particles, 8, 200, "particles along the longer side");
    for j in 0..2 {
        min_below_max(c, "sim.scene.pile", sc.pile_min_m[j], sc.pile_max_m[j], j);
    }
    let [low, high] = sc.pile_height_m;
    if !(low.is_finite() && high.is_finite() && 0.02 <= low && low <= high && high <= 0.5) {
        c.push("sim.scene.pile_height_m", format!("sim.scene.pile_height_m = [{low}, {high}]: expected 0.02 <= min <= max <= 0.5 (metres)"));
    }
    c.range_f("sim.scene.grasp_radius_m", sc.grasp_radius_m, 0.005, 0.1, "metres");
}

/// `{prefix}_min_m[j] < {prefix}_max_m[j]`, both within 10 m of the origin.
fn min_below_max(c: &mut Checker, prefix: &str, lo: f64, hi: f64, j: usize) {
    if !(lo.is_finite() && hi.is_finite() && lo < hi && lo.abs() <= 10.0 && hi.abs() <= 10.0) {
        c.push(format!("{prefix}_max_m[{j}]"), format!("{prefix}_min_m[{j}] = {lo}, {prefix}_max_m[{j}] = {hi}: expected min < max, each in -10..=10 (metres)"));
    }
}

fn processes(c: &mut Checker, cfg: &CellConfig) {
    if !cfg.processes.iter().any(|p| p.enabled) {
        c.push(
            "process",
            "process: at least one [[process]] must be enabled (`enabled = true`)",
        );
    }

    let mut first_by_name: BTreeMap<&str, usize> = BTreeMap::new();
    for (i, p) in cfg.processes.iter().enumerate() {
        let key = format!("process[{i}]");
        process_fields(c, &key, p);
        if let Some(first) = first_by_name.get(p.name.as_str()) {
            c.push(
                format!("{key}.name"),
                format!(
                    "{key}.name = {}: duplicate process name (already used by process[{first}]); names must be unique",
                    quoted(&p.name)
                ),
            );
        } else {
            first_by_name.insert(&p.name, i);
        }
    }

    // The graph: every subscription of an enabled process needs an enabled publisher,
    // except for what the supervisor provides and the inputs operator tools may publish.
    let published: BTreeSet<&str> = cfg
        .enabled_processes()
        .flat_map(|p| p.publishes.iter().map(String::as_str))
        .chain(SUPERVISOR_SERVICES.iter().copied())
        .chain(EXTERNAL_INPUT_SERVICES.iter().copied())
        .collect();
    for (i, p) in cfg.processes.iter().enumerate().filter(|(_, p)| p.enabled) {
        for (j, s) in p.subscribes.iter().enumerate() {
            if is_known_service(s) && !published.contains(s.as_str()) {
                c.push(
                    format!("process[{i}].subscribes[{j}]"),
                    format!(
                        "process[{i}].subscribes[{j}] = {}: process `{}` subscribes to `{s}` but no enabled process publishes it",
                        quoted(s),
                        p.name
                    ),
                );
            }
        }
    }

    // Capacity of the services whose QoS this file sets.
    let frame_subscribers = cfg
        .enabled_processes()
        .filter(|p| p.subscribes_service(FRAME_SERVICE));
    check_capacity(
        c,
        "qos.frame.max_subscribers",
        cfg.qos.frame.max_subscribers,
        "subscribe to",
        FRAME_SERVICE,
        frame_subscribers,
    );
    let health_publishers = cfg
        .enabled_processes()
        .filter(|p| p.publishes_service(HEALTH_SERVICE));
    check_capacity(
        c,
        "qos.health.max_publishers",
        cfg.qos.health.max_publishers,
        "publish",
        HEALTH_SERVICE,
        health_publishers,
    );
}

fn process_fields(c: &mut Checker, key: &str, p: &ProcessConfig) {
    if p.name.is_empty()
        || !p
            .name
            .chars()
            .all(|ch| ch.is_ascii_lowercase() || ch == '_')
    {
        c.push(
            format!("{key}.name"),
            format!(
                "{key}.name = {}: expected one or more characters from [a-z_]",
                quoted(&p.name)
            ),
        );
    }
    if p.binary.trim().is_empty() || p.binary.trim() != p.binary || p.binary.contains('\0') {
        c.push(
            format!("{key}.binary"),
            format!(
                "{key}.binary = {}: expected a non-empty executable name without surrounding whitespace",
                quoted(&p.binary)
            ),
        );
    }
    for (j, a) in p.args.iter().enumerate() {
        if a.contains('\0') {
            c.push(
                format!("{key}.args[{j}]"),
                format!(
                    "{key}.args[{j}] = {}: an argument cannot contain a NUL character",
                    quoted(a)
                ),
            );
        }
    }
    let mut seen_cpus = BTreeSet::new();
    for (j, cpu) in p.cpu_affinity.iter().enumerate() {
        let k = format!("{key}.cpu_affinity[{j}]");
        if *cpu > 1023 {
            c.push(
                k.clone(),
                format!("{k} = {cpu}: expected a CPU index in 0..=1023"),
            );
        }
        if !seen_cpus.insert(*cpu) {
            c.push(k.clone(), format!("{k} = {cpu}: CPU listed twice"));
        }
    }
    c.range_i(&format!("{key}.nice"), p.nice, -20, 19, "niceness");

    for (field, services) in [("publishes", &p.publishes), ("subscribes", &p.subscribes)] {
        let mut seen = BTreeSet::new();
        for (j, s) in services.iter().enumerate() {
            let k = format!("{key}.{field}[{j}]");
            if !is_known_service(s) {
                c.push(
                    k.clone(),
                    format!(
                        "{k} = {}: unknown service; expected one of: {}",
                        quoted(s),
                        list(KNOWN_SERVICES.iter().map(|s| quoted(s)))
                    ),
                );
            } else if !seen.insert(s.as_str()) {
                c.push(
                    k.clone(),
                    format!("{k} = {}: service listed twice", quoted(s)),
                );
            }
        }
    }
}

/// A QoS limit must cover every enabled process that uses the service.
fn check_capacity<'a>(
    c: &mut Checker,
    key: &str,
    limit: u32,
    verb: &str,
    service: &str,
    users: impl Iterator<Item = &'a ProcessConfig>,
) {
    let names: Vec<&str> = users.map(|p| p.name.as_str()).collect();
    if names.len() > limit as usize {
        c.push(
            key,
            format!(
                "{key} = {limit}: {} enabled processes {verb} `{service}` ({}); expected >= {}",
                names.len(),
                list(&names),
                names.len()
            ),
        );
    }
}

fn world(c: &mut Checker, cfg: &CellConfig) {
    let w = &cfg.world;
    c.range_f("world.padding_m", w.padding_m, 0.0, 0.2, "metres");
    let mut names: Vec<&str> = Vec::new();
    for (i, b) in w.boxes.iter().enumerate() {
        let key = format!("world.box[{i}]");
        let ok = !b.name.is_empty() && b.name.len() <= 32 && b.name.chars().all(|ch| ch.is_ascii_lowercase() || ch.is_ascii_digit() || ch == '_');
        if !ok {
            c.push(format!("{key}.name"), format!("{key}.name = {:?}: expected 1..=32 characters from [a-z0-9_]", b.name));
        } else if names.contains(&b.name.as_str()) {
            c.push(format!("{key}.name"), format!("{key}.name = {:?}: expected a unique box name (used twice)", b.name));
        }
        names.push(&b.name);
        pose(c, &format!("{key}.pose"), &b.pose);
        for (j, v) in b.size_m.iter().enumerate() {
            c.range_f_above(&format!("{key}.size_m[{j}]"), *v, 0.0, 20.0, "metres");
        }
    }
    for (j, v) in w.camera_size_m.iter().enumerate() {
        c.range_f(&format!("world.camera_size_m[{j}]"), *v, 0.0, 2.0, "metres");
    }
    let cl = &w.cloth;
    c.range_f_above("world.cloth.voxel_m", cl.voxel_m, 0.0, 0.5, "metres");
    if cl.voxel_m.is_finite() && !(cl.sphere_radius_m >= cl.voxel_m / 2.0 && cl.sphere_radius_m <= 0.5) {
        c.push(
            "world.cloth.sphere_radius_m",
            format!(
                "world.cloth.sphere_radius_m = {}: expected world.cloth.voxel_m / 2 ({})..=0.5 (metres; smaller spheres leave gaps)",
                cl.sphere_radius_m,
                cl.voxel_m / 2.0
            ),
        );
    }
    let [near, far] = cl.depth_range_m;
    if !(near.is_finite() && far.is_finite() && 0.0 < near && near < far && far <= 20.0) {
        c.push("world.cloth.depth_range_m", format!("world.cloth.depth_range_m = [{near}, {far}]: expected 0 < near < far <= 20 (metres)"));
    }
    for j in 0..3 {
        min_below_max(c, "world.cloth.region", cl.region_min_m[j], cl.region_max_m[j], j);
    }
    c.range_i("world.cloth.pixel_stride", cl.pixel_stride, 1, 32, "pixels");
}

fn inference(c: &mut Checker, cfg: &CellConfig) {
    let i = &cfg.inference;
    for (key, path) in [("inference.dense_model", &i.dense_model), ("inference.locnet_model", &i.locnet_model)] {
        if path.as_os_str().is_empty() {
            c.push(key, format!("{key} = \"\": expected an ONNX model file (relative to this file's directory)"));
        }
    }
    if !execution_provider_ok(&i.execution_provider) {
        c.push(
            "inference.execution_provider",
            format!("inference.execution_provider = {}: expected \"cpu\", \"cuda\", \"cuda:N\", \"tensorrt\" or \"tensorrt:N\"", quoted(&i.execution_provider)),
        );
    }
    c.range_i("inference.intra_threads", i.intra_threads, 0, 64, "threads; 0 = one per core");
    if let Some(t) = i.peak_threshold {
        c.range_f("inference.peak_threshold", t, 0.0, 10.0, "LocNet heat");
    }
    c.range_i("inference.max_candidates", i.max_candidates, 1, 64, "candidates per frame");
    if !(1..=31).contains(&i.depth_window_px) || i.depth_window_px.is_multiple_of(2) {
        c.push("inference.depth_window_px", format!("inference.depth_window_px = {}: expected an odd number of pixels in 1..=31", i.depth_window_px));
    }
    let [lo, hi] = i.depth_range_m;
    if !(lo.is_finite() && hi.is_finite() && 0.05 <= lo && lo < hi && hi <= 20.0) {
        c.push("inference.depth_range_m", format!("inference.depth_range_m = {}: expected [min, max] with 0.05 <= min < max <= 20 (metres)", fmt_floats(&i.depth_range_m)));
    }
    c.range_i("inference.frame_timeout_ms", i.frame_timeout_ms, 100, 600_000, "milliseconds");
    let p = &i.point_cloud;
    c.range_i("inference.point_cloud.pixel_stride", p.pixel_stride, 1, 16, "pixels");
    c.range_f("inference.point_cloud.neighbourhood_m", p.neighbourhood_m, 0.005, 0.2, "metres");
    c.range_f("inference.point_cloud.edge_variation", p.edge_variation, 0.001, 0.333, "surface variation");
    c.range_f("inference.point_cloud.lowest_band_m", p.lowest_band_m, 0.005, 0.5, "metres");
    c.range_f("inference.point_cloud.min_separation_m", p.min_separation_m, 0.0, 0.5, "metres");
}

fn trial(c: &mut Checker, cfg: &CellConfig) {
    let t = &cfg.trial;
    for (key, v) in [
        ("trial.setup_timeout_ms", t.setup_timeout_ms),
        ("trial.pick_timeout_ms", t.pick_timeout_ms),
        ("trial.regrasp_timeout_ms", t.regrasp_timeout_ms),
        ("trial.grasp_timeout_ms", t.grasp_timeout_ms),
        ("trial.close_gripper_timeout_ms", t.close_gripper_timeout_ms),
        ("trial.stretch_timeout_ms", t.stretch_timeout_ms),
        ("trial.capture_timeout_ms", t.capture_timeout_ms),
    ] {
        c.range_i(key, v, 100, 600_000, "milliseconds");
    }
    let p = &t.pick;
    for j in 0..3 {
        min_below_max(c, "trial.pick.table_region", p.table_region_min_m[j], p.table_region_max_m[j], j);
    }
    c.range_f("trial.pick.min_height_m", p.min_height_m, 0.002, 0.1, "metres");
    fr3_joints(c, "trial.pick.q_lift_right", &p.q_lift_right);
    c.range_f("trial.pick.hanging_radius_m", p.hanging_radius_m, 0.05, 1.0, "metres");
    c.range_f("trial.pick.hanging_min_height_m", p.hanging_min_height_m, 0.02, 0.5, "metres");
    c.range_i("trial.pick.pixel_stride", p.pixel_stride, 1, 16, "pixels");
    if p.enabled && cfg.camera.source != CameraSource::Sim {
        c.push(
            "trial.pick.enabled",
            format!("trial.pick.enabled = true needs a camera that sees the table: camera.source = \"sim\" (it is {:?}); or set trial.pick.enabled = false", cfg.camera.source),
        );
    }
    if p.enabled {
        table_for_pick(c, cfg);
    }
    if cfg.camera.source == CameraSource::Sim && !p.enabled {
        c.push(
            "camera.source",
            "camera.source = \"sim\" renders the simulated cloth from the table up: it needs trial.pick.enabled = true (or camera.source = \"replay\" for trials that start with the cloth held)",
        );
    }
    if cfg.camera.source == CameraSource::Sim {
        let sc = &cfg.sim.scene;
        for j in 0..2 {
            if sc.pile_min_m[j] < p.table_region_min_m[j] || sc.pile_max_m[j] > p.table_region_max_m[j] {
                c.push(
                    format!("sim.scene.pile_max_m[{j}]"),
                    format!(
                        "sim.scene.pile_min_m[{j}]..pile_max_m[{j}] = {}..{} lies outside trial.pick.table_region_min_m[{j}]..table_region_max_m[{j}] = {}..{}: the simulated cloth must lie where step i looks for it",
                        sc.pile_min_m[j], sc.pile_max_m[j], p.table_region_min_m[j], p.table_region_max_m[j]
                    ),
                );
            }
        }
    }
}

/// Steps i-ii search the cloth on the `table` box's top face: it must be there,
/// level, and under all of step i's region.
fn table_for_pick(c: &mut Checker, cfg: &CellConfig) {
    let Some(i) = cfg.world.boxes.iter().position(|b| b.name == crate::TABLE_BOX) else {
        c.push("world.box", format!("trial.pick.enabled = true needs a [[world.box]] named {:?}: steps i-ii search the cloth on its top face", crate::TABLE_BOX));
        return;
    };
    if !cfg.world.boxes[i].size_m.iter().all(|v| *v > 0.0) {
        return; // reported with the box
    }
    let [roll, pitch, _] = cfg.world.boxes[i].pose.euler_xyz;
    if roll != 0.0 || pitch != 0.0 {
        c.push(
            format!("world.box[{i}].pose.euler_xyz"),
            format!("world.box[{i}].pose.euler_xyz = [{roll}, {pitch}, ..]: the {:?} box must be level (roll = pitch = 0) for steps i-ii", crate::TABLE_BOX),
        );
        return;
    }
    let Some(top) = cfg.world.table_top() else { return };
    let p = &cfg.trial.pick;
    for j in 0..2 {
        if p.table_region_min_m[j] < top.min_xy_m[j] - 1e-9 || p.table_region_max_m[j] > top.max_xy_m[j] + 1e-9 {
            c.push(
                format!("trial.pick.table_region_max_m[{j}]"),
                format!(
                    "trial.pick.table_region_min_m[{j}]..table_region_max_m[{j}] = {}..{} reaches beyond the {:?} box's top ({}..{}): step i searches the cloth on the table",
                    p.table_region_min_m[j], p.table_region_max_m[j], crate::TABLE_BOX, top.min_xy_m[j], top.max_xy_m[j]
                ),
            );
        }
    }
}

/// `cpu`, `cuda`, `tensorrt` (or `trt`), each optionally `:N`.
fn execution_provider_ok(s: &str) -> bool {
    let (name, device) = s.split_once(':').unwrap_or((s, "0"));
    matches!(name, "cpu" | "cuda" | "tensorrt" | "trt") && device.parse::<u32>().is_ok()
}

fn planner(c: &mut Checker, cfg: &CellConfig) {
    let p = &cfg.planner;
    c.range_f_above("planner.reach_m", p.reach_m, 0.0, 1.0, "metres; the FR3 reaches 0.855");
    c.range_f("planner.grasp_depth_m", p.grasp_depth_m, 0.0, 0.1, "metres");
    if p.approach_offsets_m.is_empty() || p.approach_offsets_m.len() > 16 {
        c.push("planner.approach_offsets_m", format!("planner.approach_offsets_m has {} entries: expected 1..=16 offsets", p.approach_offsets_m.len()));
    }
    let mut previous = 0.0;
    for (i, v) in p.approach_offsets_m.iter().enumerate() {
        let key = format!("planner.approach_offsets_m[{i}]");
        if !(v.is_finite() && *v > previous && *v <= 0.5) {
            c.push(key.clone(), format!("{key} = {v}: expected increasing offsets in (0, 0.5] (metres), each above the previous {previous}"));
        }
        previous = if v.is_finite() { *v } else { previous };
    }
    c.range_f("planner.hand_in_cloth_m", p.hand_in_cloth_m, 0.0, 0.5, "metres");
    c.range_f_above("planner.q7_step_rad", p.q7_step_rad, 0.0, 1.0, "radians");
    fr3_joints(c, "planner.q_desired", &p.q_desired);
    c.range_f("planner.clearance_margin_m", p.clearance_margin_m, 0.001, 0.1, "metres");
    c.range_f_above("planner.rrt_step_rad", p.rrt_step_rad, 0.0, 1.0, "radians");
    c.range_i("planner.rrt_max_samples", p.rrt_max_samples, 10, 1_000_000, "samples");
    c.range_i("planner.shortcut_attempts", p.shortcut_attempts, 0, 100_000, "attempts");
    let budget_max = (cfg.supervisor.heartbeat_timeout_ms / 2).max(10);
    if !(10..=budget_max).contains(&p.selection_budget_ms) {
        c.push(
            "planner.selection_budget_ms",
            format!(
                "planner.selection_budget_ms = {}: expected 10..={budget_max} (milliseconds; at most half of supervisor.heartbeat_timeout_ms = {}, or the planner would be killed as hung while it plans)",
                p.selection_budget_ms, cfg.supervisor.heartbeat_timeout_ms
            ),
        );
    }
    c.range_i("planner.seed", p.seed, 0, i64::MAX as i128, "seed");
    c.range_f_above("planner.limit_fraction", p.limit_fraction, 0.0, 1.0, "fraction of the FR3 limits");
    c.range_i("planner.sample_period_ms", p.sample_period_ms, 1, 100, "milliseconds");
    c.range_f_above("planner.holding_limit_fraction", p.holding_limit_fraction, 0.0, 1.0, "fraction of the FR3 limits");
    c.range_i("planner.holding_status_timeout_ms", p.holding_status_timeout_ms, 300, 10_000, "milliseconds; the supervisor re-sends the move's status every 100 ms");
}
