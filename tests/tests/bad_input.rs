//! Bad configs, a too-small /dev/shm and a broken sample in the replay: clear
//! errors that say what and where, and a camera that keeps going.

use std::collections::BTreeSet;
use std::process::Command;
use std::time::{Duration, Instant};

use cell_contract::FrameView;
use cell_ipc::CellNode;
use cell_system_tests::{bin, copy_dir, run_cell, shared_samples, unique_cell};

fn default_config() -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../rt_config/cell.toml")).unwrap()
}

/// Writes a variant of the shipped config (replay dir made absolute) and runs `cell up` on it.
fn up_with(config_text: &str) -> (String, String) {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("bad.toml");
    std::fs::write(&path, config_text).unwrap();
    let out = run_cell(&["up", "--sim", "--quiet", "--name", &unique_cell("cfg"), "--config", path.to_str().unwrap()]);
    assert!(!out.status.success(), "a bad config must not start the cell");
    (path.display().to_string(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).expect("needle in config") + 1
}

#[test]
fn unknown_config_key_names_file_line_and_key() {
    let text = default_config().replacen("rate_hz = 15.0", "rate_hz = 15.0\nrat_hz = 5.0", 1);
    let (path, err) = up_with(&text);
    let line = line_of(&text, "rat_hz");
    assert!(err.contains(&format!("{path}:{line}")), "{err}");
    assert!(err.contains("camera.rat_hz"), "{err}");
}

#[test]
fn wrong_typed_and_out_of_range_values_name_file_line_and_key() {
    let text = default_config().replacen("rate_hz = 15.0", "rate_hz = \"fast\"", 1);
    let (path, err) = up_with(&text);
    assert!(err.contains(&format!("{path}:{}", line_of(&text, "\"fast\""))), "{err}");
    assert!(err.contains("camera.rate_hz"), "{err}");

    let text = default_config().replacen("heartbeat_timeout_ms = 1000", "heartbeat_timeout_ms = 100", 1);
    let (path, err) = up_with(&text);
    assert!(err.contains(&format!("{path}:{}", line_of(&text, "heartbeat_timeout_ms = 100"))), "{err}");
    assert!(err.contains("supervisor.heartbeat_timeout_ms"), "{err}");
}

#[test]
fn too_small_dev_shm_is_a_clear_error() {
    // A private mount namespace with a 64 MB /dev/shm: the 2K frame service needs ~190 MB.
    let probe = Command::new("unshare").args(["-m", "true"]).status();
    if !probe.map(|s| s.success()).unwrap_or(false) {
        eprintln!("note: unshare -m is not permitted here; /dev/shm budget covered by cell_ipc unit tests only");
        assert!(std::env::var_os("CI").is_none(), "CI runs as root and must be able to run this test");
        return;
    }
    let script = format!(
        "mount -t tmpfs -o size=64m tmpfs /dev/shm && exec {} --name {}",
        bin("cell-camera").display(),
        unique_cell("shm")
    );
    let out = Command::new("unshare").args(["-m", "sh", "-c", &script]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("/dev/shm has") && err.contains("MB free") && err.contains("camera frames"), "{err}");
}

#[test]
fn the_camera_skips_a_bad_sample_and_keeps_publishing() {
    let tmp = tempfile::tempdir().unwrap();
    for name in ["sample_000000", "sample_000001", "sample_000002"] {
        copy_dir(&shared_samples().join(name), &tmp.path().join(name));
    }
    std::fs::write(tmp.path().join("sample_000001/observation_start/camera_pose_in_world.json"), "not json").unwrap();
    let cell = unique_cell("skip");
    let node = CellNode::create(&cell, "test-subscriber").unwrap();
    let subscriber = node.frame_subscriber(&cell_system_tests::shipped_frame_qos()).unwrap();
    // The replay from the first frame (the shipped simulated camera replays only once the cloth is regrasped).
    let config = cell_system_tests::shipped_config(tmp.path(), cell_system_tests::replay_camera);
    let mut camera = Command::new(bin("cell-camera"))
        .args(["--name", &cell, "--config", config.to_str().unwrap(), "--replay-dir", tmp.path().to_str().unwrap(), "--rate-hz", "30"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut sources = BTreeSet::new();
    let start = Instant::now();
    let mut frames = 0;
    while frames < 20 && start.elapsed() < Duration::from_secs(30) {
        while let Some(sample) = subscriber.receive().unwrap() {
            let view = FrameView::new(sample.user_header(), sample.payload()).unwrap();
            sources.insert(view.header.source.as_str().to_owned());
            frames += 1;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let still_running = camera.try_wait().unwrap().is_none();
    unsafe { libc::kill(camera.id() as i32, libc::SIGTERM) };
    let out = camera.wait_with_output().unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(still_running, "the camera died on a bad sample:\n{log}");
    assert!(frames >= 20, "only {frames} frames:\n{log}");
    assert_eq!(sources, BTreeSet::from(["sample_000000".to_owned(), "sample_000002".to_owned()]));
    assert!(log.contains("skipping sample") && log.contains("camera_pose_in_world.json"), "{log}");
}
