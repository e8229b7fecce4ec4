//! Loads the shipped cell description and broken variants of it, checking that every
//! error names the right key and line.

use std::path::{Path, PathBuf};

use cell_config::{
    load_embedded_default, load_file, parse_str, ErrorKind,
    EMBEDDED_DEFAULT,
};

mod common;
use common::{edited, error_for, errors_of, line_of, only_error, FILE};

fn shipped_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../rt_config/cell.toml")
}



// ---------------------------------------------------------------- the defaults

#[test]
fn shipped_file_loads_and_validates() {
    let loaded = load_file(&shipped_path()).unwrap_or_else(|e| panic!("{e}"));
    let c = &loaded.config;
    assert_eq!(c.cell.name, "cell");
    assert_eq!(c.camera.source, cell_config::CameraSource::Sim);
    assert!(c.trial.pick.enabled);
    assert_eq!(c.camera.rate_hz, 15.0);
    assert_eq!((c.camera.width, c.camera.height), (2208, 1242));
    assert!(c.camera.replay.looping);
    let names: Vec<&str> = c.processes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "camera",
            "inference",
            "planner",
            "torque_loop_left",
            "torque_loop_right"
        ]
    );
    assert_eq!(c.processes[0].binary, "cell-camera");
    assert_eq!(c.processes[1].binary, "cell-inference");
    assert_eq!(c.processes[1].subscribes, ["camera/frame"]);
    // Defaults of the optional process keys.
    assert!(c.processes[1].enabled);
    assert!(c.processes[1].args.is_empty() && c.processes[1].cpu_affinity.is_empty());
    assert_eq!(c.processes[1].nice, 10);
    assert_eq!(c.processes[0].nice, 0);
    assert!(loaded.resolve_path(&c.inference.dense_model).is_file() && loaded.resolve_path(&c.inference.locnet_model).is_file());
    assert_eq!(c.service_name("camera/frame"), "cell/camera/frame");
    for (_, q) in c.holding.in_order() {
        assert!(cell_config::fr3_within_limits(q));
    }
    let d = c.arms.left.base.distance_to(&c.arms.right.base);
    assert!((d - 0.9).abs() < 1e-9, "{d}");

    // Relative paths resolve against the file's directory.
    let rt_config = std::path::absolute(shipped_path().parent().unwrap()).unwrap();
    assert_eq!(loaded.base_dir, rt_config);
    assert_eq!(
        loaded.resolve_path(&c.camera.replay.dir),
        rt_config.join("../../shared/data/icra2024")
    );
    assert_eq!(loaded.source, shipped_path().display().to_string());
}

#[test]
fn embedded_default_loads_and_matches_the_file() {
    let embedded = load_embedded_default().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(embedded.source, "<embedded rt_config/cell.toml>");
    assert_eq!(
        embedded.base_dir,
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../rt_config"))
    );
    let file = load_file(&shipped_path()).unwrap();
    assert_eq!(embedded.config, file.config);
    assert_eq!(
        std::fs::read_to_string(shipped_path()).unwrap(),
        EMBEDDED_DEFAULT
    );
}

// ---------------------------------------------------------------- unknown keys

#[test]
fn unknown_top_level_key() {
    let text = format!("colour = \"red\"\n{EMBEDDED_DEFAULT}");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::UnknownKey);
    assert_eq!(e.key, "colour");
    assert_eq!(e.line, Some(1));
    let shown = e.to_string();
    assert!(
        shown.starts_with(
            "rt_config/cell.toml:1: unknown key `colour`; expected one of: `cell`, `camera`"
        ),
        "{shown}"
    );
}

#[test]
fn unknown_top_level_table() {
    let text = format!("{EMBEDDED_DEFAULT}\n[camrea]\nrate_hz = 15.0\n");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::UnknownKey);
    assert_eq!(e.key, "camrea");
    assert_eq!(e.line, Some(line_of(&text, "[camrea]")));
}

#[test]
fn unknown_nested_key_is_reported_with_the_missing_one() {
    let text = edited("rate_hz = 15.0", "rat_hz = 15.0");
    let errs = errors_of(&text);
    let unknown = error_for(&errs, "camera.rat_hz");
    assert_eq!(unknown.kind, ErrorKind::UnknownKey);
    let line = line_of(&text, "rat_hz = 15.0");
    assert_eq!(unknown.line, Some(line));
    assert_eq!(
        unknown.to_string(),
        format!(
            "rt_config/cell.toml:{line}: unknown key `camera.rat_hz`; expected one of: `source`, `rate_hz`, `width`, `height`, `replay`, `intrinsics`, `pose_in_world`"
        )
    );
    // The correct key is now missing: reported at the [camera] header.
    let missing = error_for(&errs, "camera.rate_hz");
    assert_eq!(missing.kind, ErrorKind::MissingKey);
    assert_eq!(missing.line, Some(line_of(&text, "[camera]\n")));
    assert_eq!(errs.len(), 2, "{errs}");
}

#[test]
fn unknown_key_deeply_nested_in_dotted_key_and_process() {
    let text = edited(
        "base.euler_xyz = [0.0, 0.0, -1.5708]\n\n[arms.right]",
        "base.euler_xyz = [0.0, 0.0, -1.5708]\nbase.orientation = 1\n\n[arms.right]",
    );
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::UnknownKey);
    assert_eq!(e.key, "arms.left.base.orientation");
    assert_eq!(e.line, Some(line_of(&text, "base.orientation")));

    let text = edited(
        "binary = \"cell-inference\"",
        "binary = \"cell-inference\"\nnicee = 3",
    );
    let e = only_error(&text);
    assert_eq!(e.key, "process[1].nicee");
    assert_eq!(e.line, Some(line_of(&text, "nicee")));
    assert!(e.message.contains("`nice`"), "{}", e.message);
}

// ---------------------------------------------------------------- wrong types

#[test]
fn wrong_type_names_line_and_types() {
    let text = edited("rate_hz = 15.0", "rate_hz = \"fast\"");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::WrongType);
    assert_eq!(e.key, "camera.rate_hz");
    let line = line_of(&text, "rate_hz = \"fast\"");
    assert_eq!(
        e.to_string(),
        format!(
            "rt_config/cell.toml:{line}: camera.rate_hz = \"fast\": expected a float, got a string"
        )
    );

    let text = edited("width = 2208", "width = 2208.5");
    let e = only_error(&text);
    assert_eq!(e.key, "camera.width");
    assert_eq!(e.line, Some(line_of(&text, "width = 2208.5")));
    assert!(
        e.message
            .ends_with("expected a non-negative integer, got a float"),
        "{}",
        e.message
    );

    let text = edited("loop = true", "loop = 1");
    let e = only_error(&text);
    assert_eq!(e.key, "camera.replay.loop");
    assert!(e.message.contains("expected a boolean"), "{}", e.message);
}

#[test]
fn wrong_type_inside_an_array_and_wrong_length() {
    let text = edited("q_near    = [0.0, -0.323,", "q_near    = [0.0, \"x\",");
    let e = only_error(&text);
    assert_eq!(e.key, "holding.q_near[1]");
    assert_eq!(e.line, Some(line_of(&text, "q_near    =")));

    let text = edited(
        "position = [-1.3044, 0.0267, 0.9267]",
        "position = [-1.3044, 0.0267]",
    );
    let e = only_error(&text);
    assert_eq!(e.key, "camera.pose_in_world.position");
    assert_eq!(e.line, Some(line_of(&text, "position = [-1.3044")));
    assert!(
        e.message
            .contains("expected an array of length 3, got 2 elements"),
        "{}",
        e.message
    );
}

#[test]
fn unknown_camera_source() {
    let text = edited("\nsource = \"sim\"", "\nsource = \"zed2i\"");
    let e = only_error(&text);
    assert_eq!(e.key, "camera.source");
    assert_eq!(e.line, Some(line_of(&text, "source = \"zed2i\"")));
    assert!(
        e.message.contains("expected one of: \"replay\", \"sim\""),
        "{}",
        e.message
    );
}

#[test]
fn missing_key_is_reported_at_its_table() {
    let text = edited("fy = 1048.8\n", "");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::MissingKey);
    assert_eq!(e.key, "camera.intrinsics.fy");
    assert_eq!(e.line, Some(line_of(&text, "[camera.intrinsics]")));
    assert!(e
        .to_string()
        .contains("missing required key `camera.intrinsics.fy`"));
}

#[test]
fn syntax_error_has_a_line() {
    let text = edited("height = 1242", "height = 1242\nheight = 1243");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert_eq!(e.line, Some(line_of(&text, "height = 1243")));
    assert!(e.message.contains("duplicate key"), "{}", e.message);
}

// ---------------------------------------------------------------- ranges and rules

#[test]
fn rate_out_of_range() {
    let text = edited("rate_hz = 15.0", "rate_hz = 500");
    let e = only_error(&text);
    assert_eq!(e.kind, ErrorKind::Invalid);
    let line = line_of(&text, "rate_hz = 500\n");
    assert_eq!(
        e.to_string(),
        format!("rt_config/cell.toml:{line}: camera.rate_hz = 500: expected 0.1..=120 (frames per second)")
    );
}

#[test]
fn joint_outside_fr3_limit_names_joint_and_limit() {
    let text = edited(
        "q_default = [0.0, -0.877, 0.0, -2.085,",
        "q_default = [0.0, -0.877, 0.0, -0.10,",
    );
    let e = only_error(&text);
    assert_eq!(e.key, "holding.q_default[3]");
    assert_eq!(e.line, Some(line_of(&text, "q_default = [")));
    assert!(e.message.contains("joint 4 (index 3)"), "{}", e.message);
    assert!(e.message.contains("upper limit -0.1518"), "{}", e.message);

    let text = edited("2.779, 0.785]\nq_near", "0.5, 0.785]\nq_near");
    let e = only_error(&text);
    assert_eq!(e.key, "holding.q_default[5]");
    assert!(e.message.contains("lower limit 0.5445"), "{}", e.message);
}

#[test]
fn heartbeat_timeout_below_three_periods() {
    let text = edited("heartbeat_timeout_ms = 1000", "heartbeat_timeout_ms = 200");
    let errs = errors_of(&text);
    // The planner's time budget must fit in half of it, too.
    assert_eq!(errs.len(), 2, "{errs}");
    assert!(error_for(&errs, "planner.selection_budget_ms").message.contains("at most half of supervisor.heartbeat_timeout_ms = 200"));
    let e = error_for(&errs, "supervisor.heartbeat_timeout_ms").clone();
    assert_eq!(e.line, Some(line_of(&text, "heartbeat_timeout_ms = 200")));
    assert!(
        e.message
            .contains(">= 3 * supervisor.heartbeat_period_ms = 300"),
        "{}",
        e.message
    );
}

#[test]
fn backoff_max_below_initial() {
    let text = edited(
        "restart_backoff_max_ms = 5000",
        "restart_backoff_max_ms = 50",
    );
    let e = only_error(&text);
    assert_eq!(e.key, "supervisor.restart_backoff_max_ms");
    assert_eq!(e.line, Some(line_of(&text, "restart_backoff_max_ms = 50")));
}

#[test]
fn duplicate_process_names() {
    let text = edited("name = \"inference\"", "name = \"camera\"");
    let errs = errors_of(&text);
    let e = error_for(&errs, "process[1].name");
    assert!(
        e.message.contains("duplicate process name"),
        "{}",
        e.message
    );
    // The second [[process]]'s name line, not the first's.
    let second = text.rfind("name = \"camera\"").unwrap();
    assert_eq!(e.line, Some(text[..second].matches('\n').count() + 1));
}

#[test]
fn unknown_service() {
    let text = edited(
        "publishes = [\"camera/frame\", \"health\"]",
        "publishes = [\"camera/frames\", \"health\"]",
    );
    let errs = errors_of(&text);
    let e = error_for(&errs, "process[0].publishes[0]");
    assert_eq!(e.line, Some(line_of(&text, "camera/frames")));
    assert!(e.message.contains("unknown service"), "{}", e.message);
    // ... which also leaves inference and the planner without a frame publisher.
    let e = error_for(&errs, "process[1].subscribes[0]");
    assert!(e.message.contains("no enabled process publishes it"));
    let e = error_for(&errs, "process[2].subscribes[4]");
    assert!(e.message.contains("process `planner` subscribes to `camera/frame`"), "{}", e.message);
    assert_eq!(errs.len(), 3, "{errs}");
}

#[test]
fn subscriber_without_publisher() {
    let text = edited(
        "publishes = [\"camera/frame\", \"health\"]",
        "publishes = [\"health\"]",
    );
    let errs = errors_of(&text);
    let e = error_for(&errs, "process[1].subscribes[0]");
    assert_eq!(
        e.line,
        Some(line_of(&text, "subscribes = [\"camera/frame\"]"))
    );
    assert!(
        e.message
            .contains("process `inference` subscribes to `camera/frame`"),
        "{}",
        e.message
    );
    // The planner's cloth comes from the frames too.
    assert!(error_for(&errs, "process[2].subscribes[4]").message.contains("process `planner`"));
    assert_eq!(errs.len(), 2, "{errs}");

    // Disabling the camera has the same effect.
    let text = edited("enabled = true\ncpu_affinity", "enabled = false\ncpu_affinity");
    let errs = errors_of(&text);
    assert_eq!(errs.len(), 2, "{errs}");
    error_for(&errs, "process[1].subscribes[0]");
}

#[test]
fn no_enabled_process() {
    let text =
        edited("enabled = true\ncpu_affinity", "cpu_affinity").replace("\nbinary = ", "\nenabled = false\nbinary = ");
    assert_eq!(text.matches("enabled = false").count(), 5);
    let e = only_error(&text);
    assert_eq!(e.key, "process");
    assert_eq!(e.line, Some(line_of(&text, "[[process]]\n# Publishes")));
}

#[test]
fn arm_bases_too_close() {
    let text = edited(
        "base.position = [0.0, -0.45, 0.0]",
        "base.position = [0.0, 0.2, 0.0]",
    );
    let e = only_error(&text);
    assert_eq!(e.key, "arms.right.base.position");
    assert_eq!(
        e.line,
        Some(line_of(&text, "base.position = [0.0, 0.2, 0.0]"))
    );
    assert!(e.message.contains("expected 0.5..=1.5 m"), "{}", e.message);
}

#[test]
fn principal_point_outside_image_and_other_ranges() {
    let text = edited("cx = 1104.6", "cx = 2300.0");
    let e = only_error(&text);
    assert_eq!(e.key, "camera.intrinsics.cx");
    assert!(e.message.contains("expected 0..2208"), "{}", e.message);

    let text = edited("cpu_affinity = []", "cpu_affinity = [1, 2048]");
    let e = only_error(&text);
    assert_eq!(e.key, "process[0].cpu_affinity[1]");

    let text = edited("nice = 0", "nice = -21");
    let e = only_error(&text);
    assert_eq!(e.key, "process[0].nice");

    let text = edited("name = \"cell\"", "name = \"my cell\"");
    let e = only_error(&text);
    assert_eq!(e.key, "cell.name");
    assert_eq!(e.line, Some(line_of(&text, "name = \"my cell\"")));
}

// ---------------------------------------------------------------- several at once

#[test]
fn several_errors_are_all_reported_in_line_order() {
    let mut text = edited("rate_hz = 15.0", "rate_hz = 500");
    for (from, to) in [
        ("cache_mb = 512", "cache_mb = 20000"),
        ("tick_ms = 50", "tick_ms = 1"),
        ("heartbeat_timeout_ms = 1000", "heartbeat_timeout_ms = 200"),
        ("name = \"inference\"", "name = \"Inference\""),
        (
            "subscriber_buffer = 2\n",
            "subscriber_buffer = 2\nmax_publishers = 1\n",
        ),
    ] {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        text = text.replacen(from, to, 1);
    }
    let errs = errors_of(&text);
    let keys: Vec<&str> = errs.iter().map(|e| e.key.as_str()).collect();
    assert_eq!(
        keys,
        [
            "camera.rate_hz",
            "camera.replay.cache_mb",
            "qos.frame.max_publishers",
            "supervisor.tick_ms",
            "supervisor.heartbeat_timeout_ms",
            "planner.selection_budget_ms",
            "process[1].name",
        ],
        "{errs}"
    );
    for e in &errs {
        assert!(e.line.is_some(), "{e}");
        assert_eq!(e.file, FILE);
    }
    assert_eq!(
        errs.iter()
            .filter(|e| e.kind == ErrorKind::UnknownKey)
            .count(),
        1
    );
    // Display: one error per line.
    let shown = errs.to_string();
    assert_eq!(shown.lines().count(), 7, "{shown}");
    assert!(shown.lines().all(|l| l.starts_with("rt_config/cell.toml:")));
}

#[test]
fn several_structural_errors_are_all_reported() {
    let mut text = edited("rate_hz = 15.0", "rate_hz = \"fast\"");
    for (from, to) in [
        ("loop = true", "loop = \"yes\""),
        ("tick_ms = 50", "tick_ms = -5"),
        (
            "heartbeat_period_ms = 100",
            "heartbeat_period_ms = 100\nheartbeat_jitter_ms = 5",
        ),
        ("nice = 0", "nice = 0.5"),
    ] {
        text = text.replacen(from, to, 1);
    }
    let errs = errors_of(&text);
    let got: Vec<(&str, usize)> = errs
        .iter()
        .map(|e| (e.key.as_str(), e.line.unwrap()))
        .collect();
    assert_eq!(
        got,
        [
            ("camera.rate_hz", line_of(&text, "rate_hz = \"fast\"")),
            ("camera.replay.loop", line_of(&text, "loop = \"yes\"")),
            ("supervisor.tick_ms", line_of(&text, "tick_ms = -5")),
            (
                "supervisor.heartbeat_jitter_ms",
                line_of(&text, "heartbeat_jitter_ms")
            ),
            ("process[0].nice", line_of(&text, "nice = 0.5")),
        ],
        "{errs}"
    );
}

// ---------------------------------------------------------------- files and paths

#[test]
fn load_file_resolves_relative_paths_against_its_directory() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("conf");
    std::fs::create_dir(&sub).unwrap();
    let file = sub.join("cell.toml");
    let text = edited(
        "dir = \"../../shared/data/icra2024\"",
        "dir = \"data/replay\"",
    );
    std::fs::write(&file, &text).unwrap();

    let loaded = load_file(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.base_dir, sub);
    assert_eq!(loaded.source, file.display().to_string());
    assert_eq!(
        loaded.resolve_path(&loaded.config.camera.replay.dir),
        sub.join("data/replay")
    );
    // Absolute paths stay as they are.
    assert_eq!(
        loaded.resolve_path(Path::new("/opt/cell/data")),
        PathBuf::from("/opt/cell/data")
    );

    // Errors name the file as given.
    std::fs::write(&file, edited("rate_hz = 15.0", "rate_hz = 500")).unwrap();
    let errs = load_file(&file).unwrap_err();
    assert!(
        errs.to_string()
            .starts_with(&format!("{}:", file.display())),
        "{errs}"
    );
}

#[test]
fn parse_str_uses_the_given_base_dir() {
    let loaded = parse_str(EMBEDDED_DEFAULT, "x.toml", Path::new("/etc/cell")).unwrap();
    assert_eq!(
        loaded.resolve_path(Path::new("data")),
        PathBuf::from("/etc/cell/data")
    );
    assert_eq!(
        loaded.resolve_path(Path::new("/data")),
        PathBuf::from("/data")
    );
}

#[test]
fn unreadable_file_is_an_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let errs = load_file(&dir.path().join("missing.toml")).unwrap_err();
    assert_eq!(errs.len(), 1);
    assert_eq!(errs.errors[0].kind, ErrorKind::Io);
    assert_eq!(errs.errors[0].line, None);
}
