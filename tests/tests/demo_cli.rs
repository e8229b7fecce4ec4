//! `cell demo`, the README's main command, on the embedded default (simulated arms,
//! the simulated camera's cloth on the table for steps i-ii, then the replay of the
//! shared samples, the shipped models): two trials run to an outcome each, with all
//! their steps, a summary, the run directory (its policy and
//! item read back by `cell eval summary`); and a planner or inference process
//! killed with SIGKILL mid-trial ends that trial with the reason (or the restarted
//! process lets it go on) while the record keeps everything written before; a
//! stretch cut short stops both arms, and the right arm still goes home.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use cell_system_tests::{bin, unique_cell};
use serde_json::Value;

const STEPS: [&str; 7] = ["setup", "pick", "regrasp", "grasp", "close_gripper", "stretch", "capture"];

/// One cell at a time: two cells' four 1 kHz loops would share the two cores.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn records(run_dir: &Path) -> Vec<Value> {
    std::fs::read_to_string(run_dir.join("trials.jsonl")).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

fn check_trial(t: &Value) {
    let steps: Vec<&str> = t["steps"].as_array().unwrap().iter().map(|s| s["step"].as_str().unwrap()).collect();
    // Without steps i-ii (trial.pick.enabled = false) the setup goes straight to the grasp.
    let all: Vec<&str> = if steps.len() > 1 && steps[1] == "grasp" { STEPS.into_iter().filter(|s| !["pick", "regrasp"].contains(s)).collect() } else { STEPS.to_vec() };
    assert!(!steps.is_empty() && all.starts_with(&steps), "steps out of order: {steps:?}");
    match t["outcome"].as_str().unwrap() {
        "succeeded" => {
            assert_eq!(steps, all);
            assert!(t["steps"].as_array().unwrap().iter().all(|s| s["ok"] == true));
            assert!(t["details"]["stretch"]["final_distance_m"].as_f64().unwrap() > t["details"]["stretch"]["start_distance_m"].as_f64().unwrap());
        }
        "failed" => {
            assert_eq!(t["failed_step"], *steps.last().unwrap(), "{t}");
            assert!(!t["reason"].as_str().unwrap().is_empty());
        }
        other => panic!("trial outcome {other}: {t}"),
    }
    assert!(t["timing_ms"]["total"].as_f64().unwrap() > 0.0);
}

#[test]
fn demo_runs_two_trials_and_writes_the_run_directory() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let runs = tempfile::tempdir().unwrap();
    let out = Command::new(bin("cell"))
        .args(["demo", "--trials", "2", "--json", "--name", &unique_cell("demo"), "--runs-dir", runs.path().to_str().unwrap()])
        .stderr(Stdio::null())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(stdout.contains(" trial | outcome"), "summary table: {stdout}");
    let report: Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    assert_eq!((report["policy"].as_str(), report["item"].as_str()), (Some("cedirnet_6dof"), Some("simulated_cloth")), "{report}");
    assert!(report["model"].as_str().unwrap().ends_with("cedirnet_atto_synthetic.onnx"));
    let trials = report["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 2);
    trials.iter().for_each(check_trial);
    let run_dir = PathBuf::from(report["run_dir"].as_str().unwrap());
    assert!(run_dir.starts_with(runs.path()) && run_dir.join("report.json").is_file());
    let log = records(&run_dir);
    assert_eq!(log[0]["event"], "run_start");
    assert!(log[0]["note"].as_str().unwrap().contains("simulated"));
    let ends: Vec<&Value> = log.iter().filter(|r| r["event"] == "trial_end").collect();
    assert_eq!(ends.len(), 2);
    for (t, end) in trials.iter().zip(ends) {
        assert_eq!(end["report"]["outcome"], t["outcome"]);
        // The record of a grasped trial: the candidate lists the planner chose from,
        // the IK solution and motion, arm excerpts at each step's end, stretch forces.
        let k = &t["trial"];
        let of_trial: Vec<&Value> = log.iter().filter(|r| r["trial"] == *k || r["report"]["trial"] == *k).collect();
        assert!(of_trial.iter().filter(|r| r["event"] == "step_end").all(|r| r["arms"]["left"]["q"].as_array().is_some_and(|q| q.len() == 7)), "{of_trial:?}");
        // Steps i-ii: where the highest and the lowest point were found, and each motion.
        let ok = |step: &str| t["steps"].as_array().unwrap().iter().any(|s| s["step"] == step && s["ok"] == true);
        for (step, motions) in [("pick", 2), ("regrasp", 3)] {
            if ok(step) {
                let found = of_trial.iter().find(|r| r["event"] == "located" && r["step"] == step).unwrap_or_else(|| panic!("no {step} target in {of_trial:?}"));
                assert!(found["target"]["position"][2].as_f64().unwrap() > 0.0, "{found}");
                let done = of_trial.iter().filter(|r| r["event"] == "motion_done" && r["step"] == step).count();
                assert_eq!(done, motions, "{step}'s motions in the record");
            }
        }
        if let Some(chosen) = of_trial.iter().find(|r| r["event"] == "grasp_chosen") {
            let lists: Vec<&&Value> = of_trial.iter().filter(|r| r["event"] == "candidates").collect();
            let list = lists.iter().find(|l| l["frame_sequence"] == chosen["grasp"]["frame_sequence"]).expect("the chosen candidate's list is in the record");
            // The frame's source: the replayed sample the grasp was found on (`cell judge` draws it there).
            assert!(list["frame_source"].as_str().is_some_and(|s| s.starts_with("sample_")), "{list}");
            let q = chosen["grasp"]["ik_solution_q"].as_array().unwrap();
            assert!(q.len() == 7 && q.iter().all(|v| v.as_f64().unwrap().is_finite()));
            assert!(chosen["grasp"]["trajectory"]["duration_s"].as_f64().unwrap() > 0.0);
        }
        if t["outcome"] == "succeeded" {
            assert!(of_trial.iter().any(|r| r["event"] == "stretch_sample" && r["force_n"][1].as_f64().is_some()), "no stretch samples");
        } else {
            // A failed trial sends the right arm home (or says why it could not).
            let home = of_trial.iter().find(|r| r["event"] == "safe_pose").unwrap_or_else(|| panic!("no safe_pose after a failed trial: {of_trial:?}"));
            assert!(!home["outcome"].as_str().unwrap().is_empty());
        }
        let grasp = run_dir.join(format!("trial_{:03}/grasp_pose.json", t["trial"].as_u64().unwrap()));
        if t["details"]["grasp"].is_object() {
            let pose: Value = serde_json::from_str(&std::fs::read_to_string(grasp).unwrap()).unwrap();
            assert!(pose["position_in_meters"]["z"].as_f64().unwrap().is_finite());
            assert!(pose["rotation_euler_xyz_in_radians"]["yaw"].as_f64().unwrap().is_finite());
        }
    }
    // `cell runs` reads the same outcomes back from the record.
    let show = cell_system_tests::run_cell(&["runs", "show", run_dir.to_str().unwrap(), "--json"]);
    let shown: Value = serde_json::from_slice(&show.stdout).unwrap();
    let outcomes = |v: &Value| v.as_array().unwrap().iter().map(|t| t["outcome"].clone()).collect::<Vec<_>>();
    assert_eq!(outcomes(&shown["trials"]), outcomes(&report["trials"]));
    let list = cell_system_tests::run_cell(&["runs", "list", "--runs-dir", runs.path().to_str().unwrap(), "--json"]);
    let listed: Value = serde_json::from_slice(&list.stdout).unwrap();
    assert_eq!(listed[0]["trials"], 2);
    let empty = tempfile::tempdir().unwrap();
    let out = cell_system_tests::run_cell(&["runs", "show", empty.path().to_str().unwrap()]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("no trials.jsonl"));
    // Each succeeded trial kept its result frame in the dataset's layout; `cell
    // coverage --trial` measures it (a mask drawn here: the replayed frame does not
    // show the simulated cloth) and `cell eval summary` groups the run by its
    // policy and item.
    let mask = runs.path().join("mask.png");
    image::GrayImage::from_fn(2208, 1242, |x, y| image::Luma([if (900..1300).contains(&x) && (300..900).contains(&y) { 255 } else { 0 }])).save(&mask).unwrap();
    let mut measured = 0;
    for t in trials.iter().filter(|t| t["outcome"] == "succeeded") {
        let trial_dir = run_dir.join(format!("trial_{:03}", t["trial"].as_u64().unwrap()));
        let observation = trial_dir.join("observation_result");
        assert!(observation.join("image_left.png").is_file() && observation.join("depth_map.tiff").is_file(), "{}", observation.display());
        let out = cell_system_tests::run_cell(&[
            "coverage", observation.to_str().unwrap(), "--mask", mask.to_str().unwrap(), "--reference-area-m2", "0.5", "--trial", trial_dir.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        measured += 1;
    }
    let summary = cell_system_tests::run_cell(&["eval", "summary", run_dir.to_str().unwrap(), "--json"]);
    assert!(summary.status.success(), "{}", String::from_utf8_lossy(&summary.stderr));
    let summary: Value = serde_json::from_str(String::from_utf8_lossy(&summary.stdout).lines().last().unwrap()).unwrap();
    let group = &summary["policies"]["cedirnet_6dof"]["items"]["simulated_cloth"];
    assert_eq!(group["trials"], 2);
    let grasped = trials.iter().filter(|t| t["steps"].as_array().unwrap().iter().any(|s| s["step"] == "close_gripper" && s["ok"] == true)).count();
    assert_eq!(group["grasp_success"]["successes"], grasped);
    if measured == 0 {
        assert!(group["coverage"].is_null());
    } else {
        assert_eq!(group["coverage"]["n"], measured);
        assert!(group["coverage"]["mean"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn killing_the_planner_mid_trial_ends_or_resumes_it_and_keeps_the_record() {
    kill_mid_grasp("planner");
}

#[test]
fn killing_the_inference_process_mid_trial_ends_or_resumes_it_and_keeps_the_record() {
    kill_mid_grasp("inference");
}

/// One trial; once its grasp step has begun, SIGKILL of `process`.
fn kill_mid_grasp(process: &str) {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let runs = tempfile::tempdir().unwrap();
    let cell = unique_cell("demokill");
    // Straight to the grasp step (no steps i-ii): the kill lands in the model's and the planner's step.
    // A test of the kill, not of the lost-command reflex: VM stalls are tolerated.
    let config = cell_system_tests::shipped_config(runs.path(), |t| cell_system_tests::tolerate_vm_stalls(cell_system_tests::replay_camera(t)));
    let mut demo = Command::new(bin("cell"))
        .args(["demo", "--trials", "1", "--json", "--name", &cell, "--config", config.to_str().unwrap(), "--runs-dir", runs.path().to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(demo.stdout.take().unwrap()).lines();
    let first = lines.next().unwrap().unwrap();
    let run_dir = PathBuf::from(first.rsplit("run directory ").next().unwrap());
    // Once the grasp step has begun, kill -9 the process.
    let start = Instant::now();
    let before = loop {
        let so_far = records(&run_dir);
        if so_far.iter().any(|r| r["event"] == "step_start" && r["step"] == "grasp") {
            break so_far;
        }
        let ended = so_far.iter().any(|r| r["event"] == "trial_end");
        let exited = demo.try_wait().unwrap();
        assert!(
            !ended && exited.is_none() && start.elapsed() < Duration::from_secs(90),
            "the grasp step never began (demo exit: {exited:?}); the record: {so_far:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    let status = Command::new(bin("cell")).args(["status", "--name", &cell, "--json"]).output().unwrap();
    let status: Value = serde_json::from_slice(&status.stdout).unwrap();
    let pid = status["processes"].as_array().unwrap().iter().find(|p| p["name"] == process).unwrap()["pid"].as_u64().unwrap();
    unsafe { libc::kill(pid as i32, libc::SIGKILL) };
    let rest: Vec<String> = lines.map(|l| l.unwrap()).collect();
    assert!(demo.wait().unwrap().success(), "{rest:?}");
    let report: Value = serde_json::from_str(rest.last().unwrap()).unwrap();
    let trial = &report["trials"][0];
    check_trial(trial);
    // Every record written before the kill is still there, in order.
    let after = records(&run_dir);
    assert_eq!(&after[..before.len()], &before[..]);
    assert!(after[before.len()..].iter().any(|r| r["event"] == "trial_end"), "the trial's end is not in the record");
    if trial["outcome"] == "failed" {
        let home = after.iter().find(|r| r["event"] == "safe_pose").expect("a failed trial sends the right arm home");
        println!("right arm home after the failed trial: {}", home["outcome"]);
    }
}

#[test]
fn a_stretch_cut_short_stops_both_arms_and_the_right_arm_still_goes_home() {
    // The stretch's step timeout ends the trial while both arms stretch: their
    // keepalives end with it. Without a stop they would latch command_timeout and
    // the right arm could not be commanded home.
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let runs = tempfile::tempdir().unwrap();
    let config = cell_system_tests::shipped_config(runs.path(), |text| {
        let text = cell_system_tests::tolerate_vm_stalls(cell_system_tests::replay_camera(text));
        assert_eq!(text.matches("stretch_timeout_ms = 60000").count(), 1, "test setup");
        text.replacen("stretch_timeout_ms = 60000", "stretch_timeout_ms = 300", 1)
    });
    let out = Command::new(bin("cell"))
        .args(["demo", "--trials", "1", "--json", "--name", &unique_cell("demostop"), "--config", config.to_str().unwrap(), "--runs-dir", runs.path().to_str().unwrap()])
        .stderr(Stdio::null())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    let report: Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    let trial = &report["trials"][0];
    assert_eq!((trial["outcome"].as_str(), trial["failed_step"].as_str()), (Some("failed"), Some("stretch")), "{trial}");
    let log = records(Path::new(report["run_dir"].as_str().unwrap()));
    let stopped = log.iter().find(|r| r["event"] == "arms_stopped").unwrap_or_else(|| panic!("no arms_stopped in {log:?}"));
    assert_eq!((stopped["arms"]["left"].as_str(), stopped["arms"]["right"].as_str()), (Some("stopped; holding"), Some("stopped; holding")), "{stopped}");
    let home = log.iter().find(|r| r["event"] == "safe_pose").unwrap_or_else(|| panic!("no safe_pose in {log:?}"));
    assert_eq!(home["outcome"], "reached", "{home}");
    let end = log.iter().position(|r| r["event"] == "trial_end").unwrap();
    assert!(end < log.iter().position(|r| r["event"] == "arms_stopped").unwrap());
}
