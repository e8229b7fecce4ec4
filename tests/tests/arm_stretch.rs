//! The stretch primitive end to end in a running cell: both simulated grippers close
//! on the cloth, `cell arm stretch` pulls the TCPs apart until the force estimated
//! from joint torques reaches the threshold (the simulated cloth is a spring beyond
//! its slack length), then both arms hold.

use std::process::Command;
use std::time::Duration;

use cell_system_tests::{arms_only_config, bin, unique_cell, RunningCell};

fn cell_arm(cell: &str, config: &str, args: &[&str]) -> serde_json::Value {
    let out = Command::new(bin("cell")).args(["arm", "--name", cell, "--config", config]).args(args).output().unwrap();
    assert!(out.status.success(), "cell arm {args:?} failed: {}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("cell arm {args:?}: {e}: {}", String::from_utf8_lossy(&out.stdout)))
}

#[test]
fn stretching_the_held_cloth_stops_at_the_force_threshold_and_both_arms_hold() {
    let dir = tempfile::tempdir().unwrap();
    let config = arms_only_config(dir.path()).display().to_string();
    let name = unique_cell("stretch");
    let mut cell = RunningCell::start(&name, &["--config", &config]);
    cell.wait_all_running(Duration::from_secs(20));
    for arm in ["left", "right"] {
        let s = cell_arm(&name, &config, &["gripper", "--arm", arm, "--grasp"]);
        assert_eq!(s["gripper_grasped"], true, "{arm}: {s}");
        assert!((s["gripper_width_m"].as_f64().unwrap() - 0.004).abs() < 1e-3, "closed on the 4 mm cloth: {s}");
    }
    let loaded = cell_config::load_file(std::path::Path::new(&config)).unwrap();
    let (slack, stiffness) = (loaded.config.sim.cloth.slack_length_m, loaded.config.sim.cloth.stiffness_n_m);
    let threshold = loaded.config.torque_loop.stretch.force_threshold_n;
    let report = cell_arm(&name, &config, &["stretch"]);
    println!("{report}");
    assert_eq!(report["result"], "stretched", "{report}");
    let (start, end) = (report["start_distance_m"].as_f64().unwrap(), report["final_distance_m"].as_f64().unwrap());
    assert!(start < slack, "the grippers must start with the cloth slack ({start} m)");
    // Stopped by the force, not the 0.9 m limit: just past the slack length, where the
    // spring pulls with about the threshold.
    let pull_at_end = stiffness * (end - slack);
    assert!(end > slack && end < loaded.config.torque_loop.stretch.max_distance_m - 0.02, "final distance {end} m");
    assert!(pull_at_end >= threshold * 0.8 && pull_at_end <= threshold * 3.0, "cloth pull at the end {pull_at_end:.2} N");
    for arm in ["left", "right"] {
        let s = &report[arm];
        assert_eq!(s["mode"], "holding", "{arm}: {s}");
        assert_eq!(s["faults"].as_array().unwrap().len(), 0, "{arm}: {s}");
        let f: Vec<f64> = s["force_tcp_n"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let magnitude = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        assert!((magnitude - pull_at_end).abs() < 0.5 * pull_at_end + 0.5, "{arm}: estimated force {magnitude:.2} N, cloth pulls {pull_at_end:.2} N");
    }
}
