mod common;

use common::*;
use icra_dataset::*;

#[test]
fn png_left_image_when_present() {
    let sample = load_sample(&sample_dir(5)).unwrap();
    let (img, source) = load_left_image(&sample).unwrap();
    assert_eq!(source, ImageSource::ImageLeftPng);
    assert_eq!((img.width, img.height), (2208, 1242));
    assert_eq!(img.data.len(), 2208 * 1242 * 3);
    // A real photo, not a blank buffer.
    assert!(img.data.iter().any(|&b| b != img.data[0]));
}

#[test]
fn jpg_fallback_without_png() {
    let sample = load_sample(&sample_dir(0)).unwrap();
    let (img, source) = load_left_image(&sample).unwrap();
    assert_eq!(source, ImageSource::FrontalGraspJpgWithOverlay);
    assert_eq!((img.width, img.height), (2208, 1242));
    assert_eq!(img.data.len(), 2208 * 1242 * 3);
}

#[test]
fn truncated_png_names_the_file() {
    let (_tmp, dir) = copy_sample(5, &["image_right.png", "topdown_image_grasp.jpg", "depth_image.jpg"]);
    let png = dir.join("observation_start/image_left.png");
    let len = std::fs::metadata(&png).unwrap().len();
    std::fs::OpenOptions::new().write(true).open(&png).unwrap().set_len(len / 2).unwrap();
    let sample = load_sample(&dir).unwrap();
    let err = load_left_image(&sample).unwrap_err();
    assert!(matches!(err, DatasetError::Decode { .. }), "{err:?}");
    let msg = err.to_string();
    assert_contains(&msg, &[&png.display().to_string(), "PNG"]);
}

#[test]
fn truncated_jpg_is_an_error() {
    let (_tmp, dir) = copy_sample(0, &["topdown_image_grasp.jpg", "depth_image.jpg"]);
    let jpg = dir.join("grasp/frontal_image_grasp.jpg");
    let len = std::fs::metadata(&jpg).unwrap().len();
    std::fs::OpenOptions::new().write(true).open(&jpg).unwrap().set_len(len / 2).unwrap();
    let err = load_left_image(&load_sample(&dir).unwrap()).unwrap_err();
    assert_contains(&err.to_string(), &[&jpg.display().to_string(), "truncated"]);
}

#[test]
fn wrong_size_image_is_an_error() {
    let (_tmp, dir) = copy_sample(0, IMAGES);
    let png = dir.join("observation_start/image_left.png");
    image::RgbImage::from_pixel(64, 32, image::Rgb([1, 2, 3])).save(&png).unwrap();
    let err = load_left_image(&load_sample(&dir).unwrap()).unwrap_err();
    assert!(matches!(err, DatasetError::ImageSize { got_width: 64, got_height: 32, .. }), "{err:?}");
    assert_contains(
        &err.to_string(),
        &[&png.display().to_string(), "64x32", "expected 2208x1242", "camera_intrinsics.json"],
    );
}

#[test]
fn not_an_image_is_an_error() {
    let (_tmp, dir) = copy_sample(0, IMAGES);
    let png = dir.join("observation_start/image_left.png");
    std::fs::write(&png, b"definitely not a png").unwrap();
    let err = load_left_image(&load_sample(&dir).unwrap()).unwrap_err();
    assert_contains(&err.to_string(), &[&png.display().to_string(), "not a PNG, JPEG or TIFF"]);
}

#[test]
fn no_left_image_at_all() {
    let (_tmp, dir) = copy_sample(0, IMAGES);
    let sample = load_sample(&dir).unwrap();
    assert_eq!(left_image_source(&sample), None);
    let err = load_left_image(&sample).unwrap_err();
    assert!(matches!(err, DatasetError::MissingFile { .. }), "{err:?}");
    assert_contains(&err.to_string(), &["image_left.png", "frontal_image_grasp.jpg"]);
}
