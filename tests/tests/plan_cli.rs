//! `cell plan` as users call it: a plan as JSON, or the reason there is none.

use std::process::Command;

use cell_system_tests::bin;

fn plan(args: &[&str]) -> (bool, serde_json::Value, String) {
    let out = Command::new(bin("cell")).arg("plan").args(args).output().unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    let value = serde_json::from_str(stdout.trim()).unwrap_or(serde_json::Value::Null);
    (out.status.success(), value, String::from_utf8(out.stderr).unwrap())
}

const BEHIND_SHEET: &str = "--from=-1.0,-0.785,0,-2.356,0,1.571,0.785";

#[test]
fn plans_around_the_sheet_and_reports_the_motion() {
    // Gripper pointing at the sheet from the camera side, 15 cm in front of it.
    let pose = r#"{"position":[-0.15,-0.05,0.5],"euler_xyz":[-1.5708,0,-1.5708]}"#;
    let (ok, v, err) = plan(&["--sheet", BEHIND_SHEET, "--to-pose", pose]);
    assert!(ok, "{v} {err}");
    let waypoints = v["waypoints"].as_array().unwrap();
    assert!(waypoints.len() >= 3, "around the sheet, not straight: {v}");
    assert!(v["rrt_waypoints"].as_u64().unwrap() >= waypoints.len() as u64);
    let duration = v["duration_s"].as_f64().unwrap();
    assert!(duration > 0.5 && duration < 20.0, "{duration}");
    assert_eq!(v["points"].as_u64().unwrap(), (duration / 0.01).round() as u64 + 1);
    for key in ["velocity", "acceleration", "jerk"] {
        let used = v["limit_usage"][key].as_f64().unwrap();
        assert!(used > 0.0 && used <= 0.5 + 1e-6, "{key} {used}");
    }
    // The goal reaches the requested pose.
    let goal: Vec<f64> = v["goal"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let cfg = cell_config::load_embedded_default().unwrap().config;
    let tcp = cfg.arms.right.base.to_isometry() * fr3_model::tcp_pose(&goal.try_into().unwrap());
    assert!((tcp.translation.vector - nalgebra::Vector3::new(-0.15, -0.05, 0.5)).norm() < 1e-6);
}

#[test]
fn explains_why_there_is_no_plan_and_rejects_bad_input() {
    let (ok, v, _) = plan(&["--to-pose", r#"{"position":[0,-0.1,0.0],"euler_xyz":[3.14159,0,0]}"#]);
    assert!(!ok);
    assert!(v["error"].as_str().unwrap().contains("box `table`"), "{v}");

    let (ok, v, _) = plan(&["--to-pose", r#"{"position":[0,1.5,0.5],"euler_xyz":[0,0,0]}"#]);
    assert!(!ok);
    assert!(v["error"].as_str().unwrap().contains("no IK solution"), "{v}");

    let (ok, _, err) = plan(&["--to-pose", r#"{"position":[0,-0.1],"euler_xyz":[0,0,0]}"#]);
    assert!(!ok);
    assert!(err.contains("`position` has 2 numbers, expected 3"), "{err}");
    let (ok, _, err) = plan(&["--from=0,0,0", "--to-pose", r#"{"position":[0,0,0.5],"euler_xyz":[0,0,0]}"#]);
    assert!(!ok);
    assert!(err.contains("--from: expected 7 joint angles, got 3"), "{err}");
}
