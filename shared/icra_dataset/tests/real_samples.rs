mod common;

use common::*;
use icra_dataset::*;
use nalgebra::Point3;

/// SPEC §3: the annotated grasp, stepped back by grasp_depth along its z
/// axis and projected into the left image, is the clicked pixel.
#[test]
fn grasp_pixel_matches_clicked_point_on_all_samples() {
    for dir in all_sample_dirs() {
        let sample = load_sample(&dir).unwrap();
        // Read the clicked point straight from the file so the test does not
        // trust the crate's own annotation parser.
        let raw: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("grasp/grasp_annotation.json")).unwrap(),
        )
        .unwrap();
        let clicked = [
            raw["clicked_point_frontal"][0].as_f64().unwrap(),
            raw["clicked_point_frontal"][1].as_f64().unwrap(),
        ];
        let px = sample.grasp_pixel().expect("grasp in front of the camera");
        let err = ((px[0] - clicked[0]).powi(2) + (px[1] - clicked[1]).powi(2)).sqrt();
        assert!(err < 0.5, "{}: projected {px:?}, clicked {clicked:?} ({err:.3} px)", sample.name);
        assert_eq!(sample.grasp.unwrap().annotation.clicked_point_frontal, clicked);
    }
}

#[test]
fn grasp_pose_in_camera_maps_back_to_world() {
    for dir in all_sample_dirs() {
        let sample = load_sample(&dir).unwrap();
        let in_camera = sample.grasp_pose_in_camera().unwrap();
        let world = sample.observation_start.camera_pose_in_world.to_isometry() * in_camera.to_isometry();
        let want = sample.grasp.unwrap().pose_in_world.to_isometry();
        assert!((world.translation.vector - want.translation.vector).norm() < 1e-12);
        assert!(world.rotation.angle_to(&want.rotation) < 1e-9);
        // The grasp sits in front of the camera, within a couple of metres.
        assert!(in_camera.position[2] > 0.3 && in_camera.position[2] < 3.0, "{in_camera:?}");
    }
}

#[test]
fn surface_point_projects_through_intrinsics() {
    let sample = load_sample(&sample_dir(3)).unwrap();
    let p = sample.grasp_surface_point_camera().unwrap();
    let k = sample.observation_start.intrinsics;
    assert_eq!(k.project(&p), sample.grasp_pixel());
    assert_eq!(k.project(&Point3::new(p.x, p.y, -p.z)), None);
}

#[test]
fn load_sample_reads_all_geometry() {
    let sample = load_sample(&sample_dir(0)).unwrap();
    assert_eq!(sample.name, "sample_000000");
    let k = sample.observation_start.intrinsics;
    assert_eq!((k.width, k.height), (2208, 1242));
    assert_eq!(k.fx, 1048.80224609375);
    assert_eq!(k.cy, 621.6849975585938);
    let cam = sample.observation_start.camera_pose_in_world;
    assert_eq!(cam.position, [-1.3044313379641588, 0.02674518353635602, 0.9266801808276479]);
    assert_eq!(cam.euler_xyz[0], -1.9760258764979506);
    assert_eq!(sample.observation_start.arm_left_joints.as_ref().unwrap().len(), 6);
    assert_eq!(sample.observation_start.arm_right_joints.as_ref().unwrap()[0], -3.141571585332052);
    assert_eq!(sample.observation_start.arm_right_tcp_pose_in_world.euler_xyz[0], 3.1400967225696568);
    let grasp = sample.grasp.unwrap();
    assert_eq!(grasp.annotation.clicked_point_topdown, Some([1145.0, 913.0]));
    assert_eq!(grasp.annotation.grasp_depth, 0.05);
    // Older samples have no top-down click.
    let s2 = load_sample(&sample_dir(2)).unwrap();
    assert_eq!(s2.grasp.unwrap().annotation.clicked_point_topdown, None);
}

#[test]
fn list_samples_sorted_and_sample_root() {
    let list = list_samples(&data_root()).unwrap();
    assert_eq!(list, all_sample_dirs());
    assert_eq!(list_samples(&sample_dir(4)).unwrap(), vec![sample_dir(4)]);
    let err = list_samples(&data_root().join("nope")).unwrap_err();
    assert!(matches!(err, DatasetError::MissingFile { .. }), "{err}");
}

#[test]
fn missing_files_lists_the_dropped_large_files() {
    let s0 = load_sample(&sample_dir(0)).unwrap();
    assert_eq!(
        s0.missing_files(),
        vec![
            "observation_start/confidence_map.tiff",
            "observation_start/depth_map.tiff",
            "observation_start/image_left.png",
            "observation_start/image_right.png",
            "observation_start/point_cloud.ply",
        ]
    );
    let s5 = load_sample(&sample_dir(5)).unwrap();
    assert!(!s5.missing_files().contains(&"observation_start/image_left.png".to_owned()));
    let s4 = load_sample(&sample_dir(4)).unwrap();
    assert!(!s4.missing_files().contains(&"observation_start/image_right.png".to_owned()));
}

#[test]
fn inspect_report_serialises() {
    let report = inspect(&sample_dir(5)).unwrap();
    assert_eq!(report.sample, "sample_000005");
    assert_eq!(report.image_size, [2208, 1242]);
    let px = report.grasp_pixel.unwrap();
    assert!((px[0] - 1151.0).abs() < 0.5 && (px[1] - 565.0).abs() < 0.5, "{px:?}");
    let json = serde_json::to_value(&report).unwrap();
    for key in ["sample", "image_size", "grasp_pixel", "grasp_pose_camera", "missing_files"] {
        assert!(json.get(key).is_some(), "{key} missing in {json}");
    }
    assert_eq!(json["grasp_pose_camera"]["position"].as_array().unwrap().len(), 3);
    assert_eq!(json["grasp_pose_camera"]["euler_xyz"].as_array().unwrap().len(), 3);
}

#[test]
fn unannotated_sample_has_no_grasp() {
    let (_tmp, dir) = copy_sample(1, IMAGES);
    std::fs::remove_dir_all(dir.join("grasp")).unwrap();
    let sample = load_sample(&dir).unwrap();
    assert!(sample.grasp.is_none());
    assert_eq!(sample.grasp_pixel(), None);
    assert_eq!(sample.grasp_pose_in_camera(), None);
    assert!(sample.missing_files().contains(&"grasp/grasp_pose.json".to_owned()));
    let report = inspect(&dir).unwrap();
    assert_eq!(report.grasp_pixel, None);
}

/// SPEC §2: the robot-aware crop keeps the cloth and its grasp; on every shared
/// sample it contains the annotated grasp pixel and is a real crop (smaller than
/// the image, larger than a sliver).
#[test]
fn robot_aware_crop_contains_the_annotated_grasp_on_all_samples() {
    for dir in all_sample_dirs() {
        let sample = load_sample(&dir).unwrap();
        let crop = observation_crop(&sample.observation_start);
        let k = &sample.observation_start.intrinsics;
        let clicked = sample.grasp.as_ref().unwrap().annotation.clicked_point_frontal;
        assert!(crop.contains(clicked), "{}: crop {crop:?} misses the grasp {clicked:?}", sample.name);
        assert!(crop != Crop::full(k), "{}: crop fell back to the whole image", sample.name);
        assert!(crop.x1 - crop.x0 > 200 && crop.y1 - crop.y0 > 200, "{}: crop {crop:?}", sample.name);
    }
}
