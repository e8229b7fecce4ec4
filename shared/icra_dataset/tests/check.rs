mod common;

use common::*;
use icra_dataset::*;

#[test]
fn two_broken_files_are_both_listed() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    let keep_frontal: &[&str] = &["topdown_image_grasp.jpg", "depth_image.jpg", "image_right.png"];
    let bad = copy_sample_into(2, root, keep_frontal);
    copy_sample_into(7, root, keep_frontal);

    let intrinsics = bad.join("observation_start/camera_intrinsics.json");
    std::fs::write(&intrinsics, "{ not json").unwrap();
    let annotation = bad.join("grasp/grasp_annotation.json");
    std::fs::write(&annotation, r#"{"clicked_point_frontal": [1, "x"], "grasp_depth": 0.05}"#).unwrap();

    let report = check_dataset(root).unwrap();
    assert_eq!(report.samples, 2);
    assert_eq!(report.samples_ok, 1, "{report:#?}");
    let files: Vec<&str> = report.problems.iter().map(|p| p.file.as_str()).collect();
    assert!(files.contains(&intrinsics.display().to_string().as_str()), "{report:#?}");
    assert!(files.contains(&annotation.display().to_string().as_str()), "{report:#?}");
    let ann = report.problems.iter().find(|p| p.file == annotation.display().to_string()).unwrap();
    assert_eq!(ann.reason, "field `clicked_point_frontal[1]`: expected a finite number, got a string \"x\"");
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["problems"].as_array().unwrap().len(), report.problems.len());
}

#[test]
fn truncated_png_missing_images_and_bad_grasp_pixel() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    let s5 = copy_sample_into(5, root, &["image_right.png", "topdown_image_grasp.jpg", "depth_image.jpg"]);
    let png = s5.join("observation_start/image_left.png");
    let len = std::fs::metadata(&png).unwrap().len();
    std::fs::OpenOptions::new().write(true).open(&png).unwrap().set_len(len / 2).unwrap();

    let no_images = copy_sample_into(0, root, IMAGES);

    // Move the grasp far to the side so that it projects outside the image.
    let off_image = copy_sample_into(8, root, IMAGES);
    let pose = off_image.join("grasp/grasp_pose.json");
    let text = std::fs::read_to_string(&pose).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut v = v;
    v["position_in_meters"]["y"] = serde_json::json!(5.0);
    std::fs::write(&pose, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    // Keep a frontal image so that only the projection is wrong.
    std::fs::copy(
        sample_dir(8).join("grasp/frontal_image_grasp.jpg"),
        off_image.join("grasp/frontal_image_grasp.jpg"),
    )
    .unwrap();

    let report = check_dataset(root).unwrap();
    assert_eq!(report.samples, 3);
    assert_eq!(report.samples_ok, 0, "{report:#?}");
    let find = |path: &std::path::Path| {
        report
            .problems
            .iter()
            .find(|p| p.file == path.display().to_string())
            .unwrap_or_else(|| panic!("no problem for {}: {report:#?}", path.display()))
    };
    assert_contains(&find(&png).reason, &["PNG"]);
    assert_contains(
        &find(&no_images.join("observation_start/image_left.png")).reason,
        &["no left image", "frontal_image_grasp.jpg"],
    );
    assert_contains(&find(&pose).reason, &["outside the 2208x1242 image"]);
    assert_eq!(report.problems.len(), 3, "{report:#?}");
}

#[test]
fn clean_copy_has_no_problems_and_empty_root_has_one() {
    let tmp = tempfile::tempdir().unwrap();
    copy_sample_into(9, tmp.path(), &["topdown_image_grasp.jpg", "depth_image.jpg"]);
    let report = check_dataset(tmp.path()).unwrap();
    assert_eq!((report.samples, report.samples_ok), (1, 1), "{report:#?}");
    assert!(report.problems.is_empty());
    // A sample directory works as the root too.
    let single = check_dataset(&tmp.path().join("sample_000009")).unwrap();
    assert_eq!(single.samples, 1);

    let empty = tempfile::tempdir().unwrap();
    let report = check_dataset(empty.path()).unwrap();
    assert_eq!(report.samples, 0);
    assert_eq!(report.problems.len(), 1);
}

/// No false positives on the real (trimmed) dataset: every shipped file is
/// valid and the missing large files are not problems.
#[test]
fn real_dataset_is_clean() {
    let report = check_dataset(&data_root()).unwrap();
    assert_eq!(report.samples, 10);
    assert!(report.problems.is_empty(), "{report:#?}");
    assert_eq!(report.samples_ok, 10);
}
