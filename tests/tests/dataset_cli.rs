//! `cell dataset inspect/check` on the real shared samples and on broken copies.

use cell_system_tests::{copy_dir, run_cell, shared_samples};

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn inspect_grasp_pixel_matches_the_clicked_point_on_all_ten_samples() {
    for i in 0..10 {
        let dir = shared_samples().join(format!("sample_{i:06}"));
        let out = run_cell(&["dataset", "inspect", dir.to_str().unwrap(), "--json"]);
        assert!(out.status.success(), "{}", stderr(&out));
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let annotation: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("grasp/grasp_annotation.json")).unwrap()).unwrap();
        let clicked = &annotation["clicked_point_frontal"];
        let pixel = &report["grasp_pixel"];
        let du = pixel[0].as_f64().unwrap() - clicked[0].as_f64().unwrap();
        let dv = pixel[1].as_f64().unwrap() - clicked[1].as_f64().unwrap();
        assert!(du.hypot(dv) < 0.5, "sample {i}: grasp pixel {pixel} vs clicked {clicked}");
        assert_eq!(report["image_size"], serde_json::json!([2208, 1242]));
        assert_eq!(report["sample"], format!("sample_{i:06}"));
        let pose = &report["grasp_pose_camera"];
        assert_eq!(pose["position"].as_array().unwrap().len(), 3);
        assert!(pose["position"][2].as_f64().unwrap() > 0.3, "grasp in front of the camera");
        let missing: Vec<_> = report["missing_files"].as_array().unwrap().iter().map(|m| m.as_str().unwrap().to_owned()).collect();
        assert!(missing.iter().any(|m| m.ends_with("depth_map.tiff")), "{missing:?}");
        assert_eq!(missing.iter().any(|m| m.ends_with("image_left.png")), i != 5, "{missing:?}");
    }
}

#[test]
fn check_passes_on_the_shared_dataset() {
    let out = run_cell(&["dataset", "check", shared_samples().to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}{}", String::from_utf8_lossy(&out.stdout), stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["samples"], 10);
    assert_eq!(report["samples_ok"], 10);
}

#[test]
fn missing_and_malformed_json_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let sample = tmp.path().join("sample_000001");
    copy_dir(&shared_samples().join("sample_000001"), &sample);
    std::fs::remove_file(sample.join("observation_start/camera_intrinsics.json")).unwrap();
    let out = run_cell(&["dataset", "inspect", sample.to_str().unwrap(), "--json"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("camera_intrinsics.json"), "{}", stderr(&out));

    copy_dir(&shared_samples().join("sample_000001"), &sample);
    std::fs::write(sample.join("grasp/grasp_pose.json"), "{\"position_in_meters\": {\"x\": 1,").unwrap();
    let out = run_cell(&["dataset", "inspect", sample.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("grasp_pose.json"), "{}", stderr(&out));
}

#[test]
fn check_lists_a_truncated_png_and_a_wrong_typed_value() {
    let tmp = tempfile::tempdir().unwrap();
    for name in ["sample_000005", "sample_000006"] {
        copy_dir(&shared_samples().join(name), &tmp.path().join(name));
    }
    let png = tmp.path().join("sample_000005/observation_start/image_left.png");
    let bytes = std::fs::read(&png).unwrap();
    std::fs::write(&png, &bytes[..bytes.len() / 2]).unwrap();
    let intrinsics = tmp.path().join("sample_000006/observation_start/camera_intrinsics.json");
    let text = std::fs::read_to_string(&intrinsics).unwrap().replacen("1048.80224609375", "\"wide\"", 1);
    std::fs::write(&intrinsics, text).unwrap();

    let out = run_cell(&["dataset", "check", tmp.path().to_str().unwrap()]);
    assert!(!out.status.success(), "problems make the exit code non-zero");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("sample_000005/observation_start/image_left.png"), "{stdout}");
    assert!(stdout.contains("camera_intrinsics.json") && stdout.contains("fx"), "{stdout}");
    assert!(stdout.contains("0 of 2 samples ok"), "{stdout}");
}
