//! `cell demo --record FILE.rrd`: one trial on the replayed samples writes a Rerun
//! recording that the Rerun Python SDK (training/requirements.lock) reads back with
//! the entity paths docs/recording.md lists, each with data on the `time` timeline;
//! a recording path that cannot be written stops the command, naming the path,
//! before the cell starts; and a recording that fails mid-run (its file stops taking
//! data) is logged and dropped while the trial runs to its end.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use cell_system_tests::{bin, unique_cell};
use serde_json::Value;

/// One cell at a time: two cells' four 1 kHz loops would share the two cores.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// What every recorded trial has, whatever its outcome.
const ALWAYS: [&str; 22] = [
    "/world/camera",
    "/world/camera/rgb",
    "/world/camera/depth",
    "/world/camera/crop",
    "/world/camera/candidates",
    "/world/grasp/candidates",
    "/world/grasp/candidates/axes",
    "/inference/fields/center_sin",
    "/inference/fields/segmentation",
    "/inference/fields/localization",
    "/arms/left/joints",
    "/arms/right/joints",
    "/arms/left/gripper_width_m",
    "/arms/right/gripper_width_m",
    "/world/arms/left/tcp",
    "/world/arms/right/tcp",
    "/world/arms/left/links",
    "/world/arms/right/links",
    "/world/arms/left/capsules",
    "/world/arms/right/capsules",
    "/planner/grasp_status",
    "/trial/steps",
];
/// The cell's fixed geometry: the world's axes and the arm bases.
const STATIC: [&str; 3] = ["/world", "/world/arms/left", "/world/arms/right"];
/// Once a grasp was chosen, and once the arms stretched.
const CHOSEN: [&str; 1] = ["/world/grasp/chosen"];
const STRETCHED: [&str; 4] = ["/arms/left/force", "/arms/right/force", "/trial/stretch/distance_m", "/trial/stretch/force_n"];

fn demo(runs: &Path, record: &Path, cell: &str) -> Command {
    let config = cell_system_tests::shipped_config(runs, |text| cell_system_tests::tolerate_vm_stalls(cell_system_tests::replay_camera(text)));
    let mut command = Command::new(bin("cell"));
    command.args([
        "demo",
        "--trials",
        "1",
        "--json",
        "--name",
        cell,
        "--config",
        config.to_str().unwrap(),
        "--runs-dir",
        runs.to_str().unwrap(),
    ]);
    command.arg("--record").arg(record);
    command
}

fn report(out: &Output) -> Value {
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "cell demo failed:\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(stdout.lines().last().unwrap()).unwrap()
}

/// The recording as the Rerun SDK reads it (tests/read_recording.py).
fn read_back(path: &Path) -> Value {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(root.join("../training/run"))
        .arg("python")
        .arg(root.join("read_recording.py"))
        .arg(std::path::absolute(path).unwrap())
        .output()
        .expect("training/run python");
    assert!(
        out.status.success(),
        "the Rerun SDK could not read {}:\n{}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn steps(trial: &Value) -> Vec<&str> {
    trial["steps"].as_array().unwrap().iter().map(|s| s["step"].as_str().unwrap()).collect()
}

#[test]
fn a_demo_recording_reads_back_with_the_expected_entities() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let runs = tempfile::tempdir().unwrap();
    let path = runs.path().join("demo.rrd");
    let out = demo(runs.path(), &path, &unique_cell("record")).stderr(Stdio::piped()).output().unwrap();
    let report = report(&out);
    let trial = &report["trials"][0];
    let bytes = std::fs::metadata(&path).unwrap().len();
    println!(
        "{} ({:.1} MB) for trial 1: {} in {:.1} s",
        path.display(),
        bytes as f64 / 1e6,
        trial["outcome"],
        trial["timing_ms"]["total"].as_f64().unwrap() / 1000.0
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("recording written"), "{stderr}");

    let recording = read_back(&path);
    assert_eq!(recording["application_ids"], serde_json::json!(["cloth_cell"]));
    let entities = recording["entities"].as_object().unwrap();
    let mut expected: Vec<&str> = ALWAYS.to_vec();
    if trial["details"]["grasp"].is_object() {
        expected.extend(CHOSEN);
    }
    if steps(trial).contains(&"stretch") {
        expected.extend(STRETCHED);
    }
    let missing: Vec<&&str> = expected
        .iter()
        .filter(|e| {
            !entities
                .get(**e)
                .is_some_and(|v| v["rows"].as_u64().unwrap() > 0 && v["timelines"].as_array().unwrap().contains(&Value::from("time")))
        })
        .collect();
    assert!(
        missing.is_empty(),
        "no data on the time timeline for {missing:?}; the recording has {:?}",
        entities.keys().collect::<Vec<_>>()
    );
    let not_static: Vec<&&str> = STATIC
        .iter()
        .filter(|e| !entities.get(**e).is_some_and(|v| v["static_rows"].as_u64().unwrap() > 0))
        .collect();
    assert!(not_static.is_empty(), "static geometry missing: {not_static:?}");

    // What each entity holds: the image is a JPEG, the camera carries its pinhole,
    // the joints are scalars, the steps are text.
    let has = |entity: &str, component: &str| entities[entity]["components"].as_array().unwrap().contains(&Value::from(component));
    assert!(has("/world/camera/rgb", "EncodedImage:blob") && has("/world/camera/rgb", "EncodedImage:media_type"));
    assert!(has("/world/camera", "Pinhole:image_from_camera") && has("/world/camera", "Transform3D:translation"));
    assert!(has("/world/camera/depth", "DepthImage:buffer"));
    assert!(has("/arms/left/joints", "Scalars:scalars"));
    assert!(has("/world/arms/right/capsules", "Capsules3D:lengths"));
    assert!(has("/trial/steps", "TextLog:text"));
    // Each step's start and end, the trial's start and end.
    let step_lines = entities["/trial/steps"]["rows"].as_u64().unwrap() as usize;
    assert!(step_lines >= 2 * steps(trial).len() + 2, "{step_lines} step lines for steps {:?}", steps(trial));
    // The limits hold: at most 2 camera frames a second, 50 arm states a second.
    let seconds = trial["timing_ms"]["total"].as_f64().unwrap() / 1000.0 + 60.0;
    let rows = |e: &str| entities[e]["rows"].as_u64().unwrap() as f64;
    assert!(rows("/world/camera/rgb") <= 2.0 * seconds + 1.0, "{} frames", rows("/world/camera/rgb"));
    assert!(rows("/arms/left/joints") <= 50.0 * seconds + 1.0, "{} arm states", rows("/arms/left/joints"));
}

#[test]
fn a_recording_path_that_cannot_be_written_stops_the_command_before_the_cell_starts() {
    let runs = tempfile::tempdir().unwrap();
    let cell = unique_cell("recordbad");
    let directory = runs.path().join("taken.rrd");
    std::fs::create_dir(&directory).unwrap();
    let missing = runs.path().join("no/such/dir/run.rrd");
    for (path, says) in [
        (missing, "No such file or directory"),
        (directory.clone(), "Is a directory"),
        (runs.path().join("run.txt"), "ending in .rrd"),
    ] {
        let runs_dir = runs.path().to_str().unwrap();
        for args in [vec!["demo", "--trials", "1", "--runs-dir", runs_dir], vec!["up", "--sim", "--quiet"]] {
            let started = Instant::now();
            let out = Command::new(bin("cell"))
                .args(&args)
                .args(["--name", &cell])
                .arg("--record")
                .arg(&path)
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{args:?} --record {}: {stderr}", path.display());
            assert!(
                stderr.contains(&path.display().to_string()) && stderr.contains(says),
                "{args:?} --record {}: {stderr}",
                path.display()
            );
            // Nothing of the cell started: no process, no run directory.
            assert!(!stderr.contains("started") && started.elapsed() < Duration::from_secs(20), "{stderr}");
        }
    }
    let left: Vec<PathBuf> = std::fs::read_dir(runs.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| *p != directory)
        .collect();
    assert!(left.is_empty(), "the refused runs left {left:?}");
}

#[test]
fn a_recording_that_fails_mid_run_is_dropped_and_the_trial_runs_on() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let runs = tempfile::tempdir().unwrap();
    // A pipe whose reader takes the stream's first bytes and goes: from then on every
    // write fails, as on a full disk.
    let path = runs.path().join("cut.rrd");
    let c_path = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo(3) with a NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0);
    let child = demo(runs.path(), &path, &unique_cell("recordcut"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut magic = [0u8; 4];
    std::fs::File::open(&path).unwrap().read_exact(&mut magic).unwrap();
    assert_eq!(&magic, b"RRF2");
    let out = child.wait_with_output().unwrap();
    let report = report(&out);
    let trial = &report["trials"][0];
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("the recording stopped") && stderr.contains(&path.display().to_string()),
        "{stderr}"
    );
    assert!(stderr.contains("the cell runs on without it"), "{stderr}");
    // The trial went on past the failure to an outcome of its own, with every step.
    assert!(steps(trial).len() >= 2 && trial["outcome"].is_string(), "{trial}");
    assert!(!stderr.contains("recording written"), "{stderr}");
}
