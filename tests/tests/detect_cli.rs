//! `cell detect` with the shipped models on the real shared samples: well-formed
//! candidates inside the image and the robot-aware crop, sorted, posed consistently
//! in the camera and the world; the overlay written; bad input named.

use cell_system_tests::{run_cell, shared_samples};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde_json::Value;

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn detect(args: &[&str]) -> Value {
    let mut all = vec!["detect"];
    all.extend_from_slice(args);
    all.push("--json");
    let out = run_cell(&all);
    assert!(out.status.success(), "{}", stderr(&out));
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stdout)))
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn pose(v: &Value) -> Isometry3<f64> {
    let (p, e) = (floats(&v["position"]), floats(&v["euler_xyz"]));
    Isometry3::from_parts(Vector3::new(p[0], p[1], p[2]).into(), UnitQuaternion::from_euler_angles(e[0], e[1], e[2]))
}

#[test]
fn detect_prints_well_formed_candidates_and_writes_the_overlay() {
    let dir = shared_samples().join("sample_000005");
    let overlay = tempfile::Builder::new().suffix(".png").tempfile().unwrap();
    let r = detect(&[dir.to_str().unwrap(), "--overlay", overlay.path().to_str().unwrap()]);
    let crop = floats(&r["crop"]);
    assert!(crop[0] < crop[2] && crop[1] < crop[3] && crop[2] <= 2208.0 && crop[3] <= 1242.0, "{crop:?}");
    assert!(r["depth"].as_str().unwrap().starts_with("synthetic"), "sample 5 has no depth map: {}", r["depth"]);
    let candidates = r["candidates"].as_array().unwrap();
    assert!(!candidates.is_empty() && candidates.len() <= 64, "{r}");
    let camera = icra_dataset::read_pose_json(&dir.join("observation_start/camera_pose_in_world.json")).unwrap().to_isometry();
    let mut previous = f64::INFINITY;
    for c in candidates {
        let [u, v] = [c["pixel"][0].as_f64().unwrap(), c["pixel"][1].as_f64().unwrap()];
        assert!(u >= crop[0] && u < crop[2] && v >= crop[1] && v < crop[3], "pixel ({u}, {v}) outside the crop {crop:?}");
        let confidence = c["confidence"].as_f64().unwrap();
        assert!(confidence.is_finite() && confidence <= previous, "not sorted: {confidence} after {previous}");
        previous = confidence;
        let (in_camera, in_world) = (pose(&c["pose_camera"]), pose(&c["pose_world"]));
        assert!(in_camera.translation.vector.iter().chain(in_world.translation.vector.iter()).all(|x| x.is_finite()));
        assert!(in_camera.translation.z > 0.3, "in front of the camera");
        assert!(((camera * in_camera).to_homogeneous() - in_world.to_homogeneous()).abs().max() < 1e-9, "world = camera pose * camera-frame pose");
        assert!((c["depth_m"].as_f64().unwrap() - in_camera.translation.z).abs() < 1e-6);
    }
    for key in ["preprocess", "dense", "locnet", "decode", "poses", "total"] {
        assert!(r["timing_ms"][key].as_f64().unwrap() >= 0.0, "{key}");
    }
    let image = image_size(overlay.path());
    assert_eq!(image, (2208, 1242));
}

fn image_size(path: &std::path::Path) -> (u32, u32) {
    // PNG IHDR: width and height are the big-endian u32s at bytes 16..24.
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    (u32::from_be_bytes(bytes[16..20].try_into().unwrap()), u32::from_be_bytes(bytes[20..24].try_into().unwrap()))
}

#[test]
fn the_crop_contains_the_annotated_grasp_on_all_ten_samples() {
    for i in 0..10 {
        let dir = shared_samples().join(format!("sample_{i:06}"));
        let r = detect(&[dir.to_str().unwrap()]);
        let crop = floats(&r["crop"]);
        let sample = icra_dataset::load_sample(&dir).unwrap();
        let [u, v] = sample.grasp_pixel().unwrap();
        assert!(u >= crop[0] && u < crop[2] && v >= crop[1] && v < crop[3], "sample {i}: grasp ({u:.1}, {v:.1}) outside {crop:?}");
    }
}

#[test]
fn a_corrupt_model_or_a_wrong_image_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/cedirnet_atto_synthetic");
    let model = dir.path().join("broken.onnx");
    std::fs::write(&model, b"not an onnx file").unwrap();
    std::fs::copy(shipped.with_extension("card.json"), dir.path().join("broken.card.json")).unwrap();
    let sample = shared_samples().join("sample_000005");
    let out = run_cell(&["detect", sample.to_str().unwrap(), "--model", model.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("broken.onnx"), "{}", stderr(&out));

    let small = dir.path().join("small.png");
    std::fs::write(&small, include_bytes!("../../shared/grasp_inference/tests/fixtures/image.png")).unwrap();
    let out = run_cell(&["detect", small.to_str().unwrap()]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("small.png") && e.contains("expected 2208x1242"), "{e}");
}
