//! The detector on the grasp model fixtures of `grasp_inference` (tiny random-weight
//! models with a Python reference): candidates in the model's order at the
//! reference's pixels, located at the frame's depth, posed in the camera and the
//! world; holes in the depth drop candidates with the reason; 3-DoF grasps levelled.

use std::path::{Path, PathBuf};

use cell_contract::CameraIntrinsics;
use grasp_detection::{CameraFrame, DepthWindow, DetectorOptions, DropReason, GraspDetector};
use grasp_inference::{CropRect, PipelineOptions, Runtime};
use nalgebra::{Isometry3, Point3, Vector3};
use serde_json::Value;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../grasp_inference/tests/fixtures").join(name)
}

fn case(name: &str) -> Value {
    let all: Value = serde_json::from_str(&std::fs::read_to_string(fixture("reference.json")).unwrap()).unwrap();
    all["cases"].as_array().unwrap().iter().find(|c| c["name"] == name).unwrap().clone()
}

fn detector(case: &Value) -> GraspDetector {
    detector_with(case, false)
}

fn detector_with(case: &Value, yaw_only: bool) -> GraspDetector {
    let (dense, locnet) = (case["dense"].as_str().unwrap(), case["locnet"].as_str().unwrap());
    let runtime = Runtime::load(None).unwrap_or_else(|e| panic!("{e}"));
    let options = DetectorOptions {
        pipeline: PipelineOptions { image_size: Some((240, 180)), ..Default::default() },
        depth_window: DepthWindow::new(5, [0.2, 5.0]),
        yaw_only,
    };
    GraspDetector::load(&runtime, &fixture(dense), &fixture(locnet), &options).unwrap_or_else(|e| panic!("{e}"))
}

fn image() -> (usize, usize, Vec<u8>) {
    let image = image::open(fixture("image.png")).unwrap().into_rgb8();
    (image.width() as usize, image.height() as usize, image.into_raw())
}

const K: CameraIntrinsics = CameraIntrinsics { fx: 200.0, fy: 210.0, cx: 118.0, cy: 92.0 };

/// A camera 1.3 m in front of the cell looking at it along world +x, slightly down.
fn world_from_camera() -> Isometry3<f64> {
    let look = nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[-Vector3::y(), -Vector3::z(), Vector3::x()]));
    let tilt = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), -0.2);
    Isometry3::from_parts(nalgebra::Translation3::new(-1.3, 0.0, 0.93), nalgebra::UnitQuaternion::from_rotation_matrix(&(look * tilt)))
}

fn frame<'a>(rgb: &'a [u8], depth: &'a [f32], w: usize, h: usize) -> CameraFrame<'a> {
    CameraFrame {
        rgb,
        depth,
        width: w,
        height: h,
        intrinsics: K,
        world_from_camera: world_from_camera(),
        left_base: Point3::new(0.0, 0.45, 0.0),
        right_base: Point3::new(0.0, -0.45, 0.0),
        left_tcp: Point3::new(0.0, 0.1, 0.9),
        depth_measured: true,
    }
}

fn crop(case: &Value) -> CropRect {
    let c: Vec<usize> = case["crop"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
    CropRect::new(c[0], c[1], c[2], c[3])
}

#[test]
fn candidates_are_posed_at_their_pixel_and_depth_in_camera_and_world() {
    let case = case("6dof_dynamic_locnet");
    let (w, h, rgb) = image();
    let depth = vec![1.25f32; w * h];
    let mut detector = detector(&case);
    let d = detector.detect_in(&frame(&rgb, &depth, w, h), crop(&case)).unwrap();
    let expected = case["candidates"].as_array().unwrap();
    assert_eq!(d.candidates.len(), expected.len());
    assert!(d.dropped.is_empty() && d.depth_measured);
    for (c, want) in d.candidates.iter().zip(expected) {
        let pixel: Vec<f64> = want["pixel"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert!((c.image.pixel[0] - pixel[0]).abs() < 0.5 && (c.image.pixel[1] - pixel[1]).abs() < 0.5);
        assert_eq!(c.depth_m, 1.25);
        // The camera-frame point lies on the pixel's ray at the depth.
        let p = c.camera_from_grasp.translation.vector;
        assert!((p.z - 1.25).abs() < 1e-12);
        let (u, v) = (K.fx * p.x / p.z + K.cx, K.fy * p.y / p.z + K.cy);
        assert!((u - c.image.pixel[0]).abs() < 1e-9 && (v - c.image.pixel[1]).abs() < 1e-9);
        // The orientation is the predicted Euler angles, and the world pose is the
        // camera pose through the extrinsics.
        let euler: Vec<f64> = want["euler"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let rebuilt = nalgebra::UnitQuaternion::from_euler_angles(euler[0], euler[1], euler[2]);
        assert!(rebuilt.angle_to(&c.camera_from_grasp.rotation) < 1e-4, "{euler:?}");
        let world = world_from_camera() * c.camera_from_grasp;
        assert!((world.to_homogeneous() - c.world_from_grasp.to_homogeneous()).abs().max() < 1e-12);
    }
    for pair in d.candidates.windows(2) {
        assert!(pair[0].image.confidence >= pair[1].image.confidence);
    }
}

#[test]
fn a_hole_in_the_depth_drops_that_candidate_with_the_reason_and_keeps_the_others() {
    let case = case("6dof_dynamic_locnet");
    let (w, h, rgb) = image();
    let mut depth = vec![1.0f32; w * h];
    let first = &case["candidates"][0]["pixel"];
    let (u, v) = (first[0].as_f64().unwrap().round() as usize, first[1].as_f64().unwrap().round() as usize);
    for row in v - 3..=v + 3 {
        for col in u - 3..=u + 3 {
            depth[row * w + col] = if (row + col) % 2 == 0 { f32::NAN } else { 0.0 };
        }
    }
    let mut detector = detector(&case);
    let mut synthetic = frame(&rgb, &depth, w, h);
    synthetic.depth_measured = false;
    let d = detector.detect_in(&synthetic, crop(&case)).unwrap();
    assert_eq!(d.candidates.len(), case["candidates"].as_array().unwrap().len() - 1);
    assert_eq!(d.dropped.len(), 1);
    assert!(matches!(d.dropped[0].reason, DropReason::NoDepth(_)));
    assert_eq!(d.dropped[0].reason.to_string(), format!("no valid depth in the 5x5 window at ({u}, {v}) (valid: finite, 0.2..=5 m)"));
    assert!(d.candidates.iter().all(|c| !c.depth_measured));
}

#[test]
fn three_dof_grasps_approach_parallel_to_the_table() {
    let case = case("3dof_fixed_locnet");
    let (w, h, rgb) = image();
    let depth = vec![1.0f32; w * h];
    let mut detector = detector(&case);
    let d = detector.detect_in(&frame(&rgb, &depth, w, h), crop(&case)).unwrap();
    assert_eq!(d.candidates.len(), case["candidates"].as_array().unwrap().len());
    for c in d.candidates {
        assert!(c.image.yaw_only);
        let r = c.world_from_grasp.rotation.to_rotation_matrix();
        assert!(r.matrix().column(2).z.abs() < 1e-9, "approach {:?}", r.matrix().column(2));
        assert!((r.matrix().determinant() - 1.0).abs() < 1e-9);
        // The point stays where the pixel and depth put it.
        let p = world_from_camera().inverse() * Point3::from(c.world_from_grasp.translation.vector);
        assert!((p.z - 1.0).abs() < 1e-9);
    }
}

#[test]
fn the_3dof_baseline_keeps_only_the_yaw_of_a_6dof_model() {
    let case = case("6dof_dynamic_locnet");
    let (w, h, rgb) = image();
    let depth = vec![1.0f32; w * h];
    let full = detector(&case).detect_in(&frame(&rgb, &depth, w, h), crop(&case)).unwrap().candidates.to_vec();
    let mut baseline = detector_with(&case, true);
    let d = baseline.detect_in(&frame(&rgb, &depth, w, h), crop(&case)).unwrap();
    assert_eq!(d.candidates.len(), full.len());
    let mut differs = false;
    for (b, f) in d.candidates.iter().zip(&full) {
        // Same point, a levelled approach from the yaw alone.
        assert_eq!(b.image.pixel, f.image.pixel);
        assert!((b.world_from_grasp.translation.vector - f.world_from_grasp.translation.vector).norm() < 1e-12);
        let r = b.world_from_grasp.rotation.to_rotation_matrix();
        assert!(r.matrix().column(2).z.abs() < 1e-9, "approach {:?}", r.matrix().column(2));
        let yaw_only = grasp_detection::grasp_pose::camera_from_grasp(Point3::origin(), [0.0, 0.0, f.image.euler[2]]);
        let expected = grasp_detection::grasp_pose::level_approach(&(world_from_camera() * yaw_only)).unwrap();
        assert!(b.world_from_grasp.rotation.angle_to(&expected.rotation) < 1e-9);
        differs |= b.world_from_grasp.rotation.angle_to(&f.world_from_grasp.rotation) > 1e-3;
    }
    assert!(differs, "the baseline changed no orientation");
}

#[test]
fn a_depth_image_of_the_wrong_size_is_an_error_naming_it() {
    let (w, h, rgb) = image();
    let depth = vec![1.0f32; w * h - 1];
    let mut detector = detector(&case("6dof_dynamic_locnet"));
    let e = detector.detect_in(&frame(&rgb, &depth, w, h), CropRect::full(w, h)).unwrap_err().to_string();
    assert!(e.contains("depth image") && e.contains("43200"), "{e}");
}

fn read_f32(name: &str) -> Vec<f32> {
    std::fs::read(fixture(name)).unwrap().chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect()
}

#[test]
fn the_rgbd_model_gets_the_depth_encoding_and_matches_the_python_reference() {
    let r: Value = serde_json::from_str(&std::fs::read_to_string(fixture("reference_rgbd.json")).unwrap()).unwrap();
    let (w, h, rgb) = image();
    let depth = read_f32("depth_rgbd.f32");
    let num = |v: &Value| v.as_f64().unwrap();
    let k = CameraIntrinsics { fx: num(&r["intrinsics"]["fx"]), fy: num(&r["intrinsics"]["fy"]), cx: num(&r["intrinsics"]["cx"]), cy: num(&r["intrinsics"]["cy"]) };
    let rows: Vec<f64> = r["world_from_camera"]["rotation_rows"].as_array().unwrap().iter().flat_map(|row| row.as_array().unwrap().iter().map(num)).collect();
    let p: Vec<f64> = r["world_from_camera"]["position"].as_array().unwrap().iter().map(num).collect();
    let rotation = nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_row_slice(&rows));
    let camera = Isometry3::from_parts(nalgebra::Translation3::new(p[0], p[1], p[2]), nalgebra::UnitQuaternion::from_rotation_matrix(&rotation));
    let tcp: Vec<f64> = r["left_tcp"].as_array().unwrap().iter().map(num).collect();
    let frame = CameraFrame {
        intrinsics: k,
        world_from_camera: camera,
        left_tcp: Point3::new(tcp[0], tcp[1], tcp[2]),
        ..frame(&rgb, &depth, w, h)
    };
    let case = serde_json::json!({ "dense": r["dense"], "locnet": r["locnet"] });
    let mut detector = detector(&case);
    assert!(detector.pipeline().needs_depth());
    let (detected, dropped): (Vec<_>, Vec<_>) = {
        let d = detector.detect_in(&frame, crop(&r)).unwrap();
        (d.candidates.to_vec(), d.dropped.to_vec())
    };
    // The fourth channel as the model got it: the Python reference's, to float rounding.
    let plane = 48 * 64;
    let got = &detector.pipeline().input_tensor()[3 * plane..];
    let want = read_f32("input_rgbd_depth.f32");
    let worst = got.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "depth channel differs from the reference by {worst}");
    assert!(got.iter().any(|&v| v != 0.0) && got.iter().all(|v| (-1.0..=1.0).contains(v)));
    // The reference's candidates, less those in the depth map's holes (dropped, with
    // the reason: the reference stops at image space).
    let in_hole = |p: &[f64]| {
        let (u, v) = (p[0].round() as usize, p[1].round() as usize);
        let window = (v.saturating_sub(2)..=v + 2).flat_map(|y| (u.saturating_sub(2)..=u + 2).map(move |x| (x, y)));
        window.filter(|&(x, y)| x < w && y < h).all(|(x, y)| depth[y * w + x].is_nan() || depth[y * w + x] <= 0.0)
    };
    let pixels: Vec<Vec<f64>> = r["candidates"].as_array().unwrap().iter().map(|c| c["pixel"].as_array().unwrap().iter().map(num).collect()).collect();
    let expected: Vec<&Value> = r["candidates"].as_array().unwrap().iter().zip(&pixels).filter(|(_, p)| !in_hole(p)).map(|(c, _)| c).collect();
    assert_eq!(dropped.len(), pixels.len() - expected.len(), "{dropped:?}");
    assert!(!dropped.is_empty() && dropped.iter().all(|d| matches!(d.reason, DropReason::NoDepth(_))), "the fixture puts a peak in a hole");
    assert_eq!(detected.len(), expected.len());
    for (c, want) in detected.iter().zip(expected) {
        let pixel: Vec<f64> = want["pixel"].as_array().unwrap().iter().map(num).collect();
        assert!((c.image.pixel[0] - pixel[0]).abs() < 0.5 && (c.image.pixel[1] - pixel[1]).abs() < 0.5, "{:?} vs {pixel:?}", c.image.pixel);
        for (a, b) in c.image.euler.iter().zip(want["euler"].as_array().unwrap()) {
            assert!((a - num(b)).abs() < 1e-4, "{:?} vs {}", c.image.euler, want["euler"]);
        }
    }
}

#[test]
fn the_rgbd_model_without_image_size_still_runs_and_an_rgb_model_ignores_depth() {
    let r: Value = serde_json::from_str(&std::fs::read_to_string(fixture("reference_rgbd.json")).unwrap()).unwrap();
    let runtime = Runtime::load(None).unwrap();
    let mut detector = GraspDetector::load(&runtime, &fixture(r["dense"].as_str().unwrap()), &fixture("locnet.onnx"), &DetectorOptions::default()).unwrap();
    let (w, h, rgb) = image();
    let depth = vec![f32::NAN; w * h];
    // No depth anywhere: the channel is all zeros, the model still runs.
    let d = detector.detect_in(&frame(&rgb, &depth, w, h), crop(&r)).unwrap();
    assert_eq!(d.candidates.len(), 0, "every candidate lacks depth");
    assert!(detector.pipeline().input_tensor()[3 * 48 * 64..].iter().all(|&v| v == 0.0));
}
