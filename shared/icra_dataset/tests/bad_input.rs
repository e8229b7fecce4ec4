mod common;

use std::path::Path;

use common::*;
use icra_dataset::*;

fn edit_json(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{from:?} not in {}", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn missing_json_names_the_file() {
    let (_tmp, dir) = copy_sample(3, IMAGES);
    let path = dir.join("observation_start/camera_pose_in_world.json");
    std::fs::remove_file(&path).unwrap();
    let err = load_sample(&dir).unwrap_err();
    assert!(matches!(err, DatasetError::MissingFile { .. }), "{err:?}");
    assert_eq!(err.path(), Some(path.as_path()));
    assert_contains(&err.to_string(), &[&path.display().to_string(), "missing", "pose JSON"]);
}

#[test]
fn half_present_grasp_is_an_error() {
    let (_tmp, dir) = copy_sample(3, IMAGES);
    let path = dir.join("grasp/grasp_annotation.json");
    std::fs::remove_file(&path).unwrap();
    let err = load_sample(&dir).unwrap_err();
    assert_eq!(err.path(), Some(path.as_path()), "{err}");
}

#[test]
fn malformed_json_names_the_file_and_position() {
    let (_tmp, dir) = copy_sample(3, IMAGES);
    let path = dir.join("grasp/grasp_pose.json");
    std::fs::write(&path, "{\n  \"position_in_meters\": {\"x\": 1,,}\n").unwrap();
    let err = load_sample(&dir).unwrap_err();
    assert!(matches!(err, DatasetError::Json { .. }), "{err:?}");
    assert_contains(&err.to_string(), &[&path.display().to_string(), "not valid JSON", "line 2"]);
}

#[test]
fn wrong_type_names_field_and_value() {
    let (_tmp, dir) = copy_sample(3, IMAGES);
    let path = dir.join("observation_start/camera_intrinsics.json");
    edit_json(&path, "\"width\": 2208", "\"width\": \"2208px\"");
    let err = load_sample(&dir).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}: field `image_resolution.width`: expected a positive integer, got a string \"2208px\"",
            path.display()
        )
    );
}

#[test]
fn negative_focal_length_reads_like_the_spec_example() {
    let (_tmp, dir) = copy_sample(3, IMAGES);
    let path = dir.join("observation_start/camera_intrinsics.json");
    edit_json(&path, "\"fx\": 1048.80224609375", "\"fx\": -3");
    let err = read_intrinsics_json(&path).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}: field `focal_lengths_in_pixels.fx`: expected a finite number > 0, got -3",
            path.display()
        )
    );
    assert_eq!(err.reason(), "field `focal_lengths_in_pixels.fx`: expected a finite number > 0, got -3");
}

#[test]
fn non_finite_value_names_field() {
    let (_tmp, dir) = copy_sample(4, IMAGES);
    let path = dir.join("observation_start/arm_left_tcp_pose_in_world.json");
    let text = std::fs::read_to_string(&path).unwrap();
    // Python's json.dump writes NaN bare; replace whatever yaw is there.
    let start = text.find("\"yaw\":").unwrap() + "\"yaw\":".len();
    let end = start + text[start..].find(['\n', '}']).unwrap();
    std::fs::write(&path, format!("{} NaN{}", &text[..start], &text[end..])).unwrap();
    let err = load_sample(&dir).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}: field `rotation_euler_xyz_in_radians.yaw`: expected a finite number, got NaN",
            path.display()
        )
    );

    edit_json(&path, "NaN", "1e999");
    let err = read_pose_json(&path).unwrap_err();
    assert_contains(&err.to_string(), &["rotation_euler_xyz_in_radians.yaw", "got 1e999"]);
}

#[test]
fn missing_field_is_named() {
    let (_tmp, dir) = copy_sample(4, IMAGES);
    let path = dir.join("grasp/grasp_annotation.json");
    std::fs::write(&path, r#"{"clicked_point_frontal": [1, 2], "extra": true}"#).unwrap();
    let err = load_sample(&dir).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}: field `grasp_depth` is missing (expected a finite number >= 0 (metres))",
            path.display()
        )
    );
    std::fs::write(&path, r#"{"clicked_point_frontal": [1, 2, 3], "grasp_depth": 0.05}"#).unwrap();
    let err = load_sample(&dir).unwrap_err();
    assert_contains(&err.to_string(), &["field `clicked_point_frontal`", "array of 2", "[1,2,3]"]);
}

#[test]
fn broken_joints_file_is_an_error_but_absent_is_none() {
    let (_tmp, dir) = copy_sample(6, IMAGES);
    let path = dir.join("observation_start/arm_right_joints.json");
    std::fs::write(&path, r#"{"values": [0.1, null, 0.3]}"#).unwrap();
    let err = load_sample(&dir).unwrap_err();
    assert_contains(&err.to_string(), &[&path.display().to_string(), "field `values[1]`", "got null"]);
    std::fs::remove_file(&path).unwrap();
    let sample = load_sample(&dir).unwrap();
    assert_eq!(sample.observation_start.arm_right_joints, None);
    assert!(sample.observation_start.arm_left_joints.is_some());
}

#[test]
fn not_a_sample_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let err = load_sample(tmp.path()).unwrap_err();
    assert!(matches!(err, DatasetError::NotASample { .. }), "{err:?}");
    assert_contains(&err.to_string(), &["observation_start"]);
    let err = load_sample(&tmp.path().join("absent")).unwrap_err();
    assert!(matches!(err, DatasetError::MissingFile { .. }), "{err:?}");
}
