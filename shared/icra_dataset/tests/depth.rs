mod common;

use common::*;
use icra_dataset::*;
use nalgebra::Vector3;

/// The surface point computed here from the raw poses, independently of
/// `Sample::grasp_surface_point_camera`.
fn surface_z_in_camera(sample: &Sample) -> f64 {
    let grasp = sample.grasp.as_ref().unwrap();
    let g = grasp.pose_in_world.to_isometry();
    let z_axis = g.rotation.to_rotation_matrix() * Vector3::z();
    let surface = g.translation.vector - grasp.annotation.grasp_depth * z_axis;
    let cam = sample.observation_start.camera_pose_in_world.to_isometry();
    let in_cam = cam.rotation.inverse() * (surface - cam.translation.vector);
    in_cam.z
}

#[test]
fn synthetic_plane_through_grasp_surface() {
    for i in [0, 3, 5, 9] {
        let sample = load_sample(&sample_dir(i)).unwrap();
        let want = surface_z_in_camera(&sample);
        let (depth, source) = load_depth(&sample, 1.0).unwrap();
        match source {
            DepthSource::SyntheticPlaneThroughGrasp { depth_m } => assert!((depth_m - want).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
        assert_eq!(depth.len(), 2208 * 1242);
        assert!(depth.iter().all(|d| d.is_finite() && *d == want as f32));
        assert!(want > 0.2 && want < 3.0, "{want}");
    }
}

#[test]
fn synthetic_fixed_plane_without_grasp() {
    let (_tmp, dir) = copy_sample(2, IMAGES);
    std::fs::remove_dir_all(dir.join("grasp")).unwrap();
    let sample = load_sample(&dir).unwrap();
    let (depth, source) = load_depth(&sample, 1.25).unwrap();
    assert_eq!(source, DepthSource::SyntheticPlaneFixed { depth_m: 1.25 });
    assert!(depth.iter().all(|&d| d == 1.25));
    let err = load_depth(&sample, f64::NAN).unwrap_err();
    assert_contains(&err.to_string(), &["fallback_depth_m", "NaN"]);
    let err = load_depth(&sample, -1.0).unwrap_err();
    assert_contains(&err.to_string(), &["fallback_depth_m", "-1"]);
}

fn write_f32_tiff(path: &std::path::Path, width: u32, height: u32, data: &[f32]) {
    let file = std::fs::File::create(path).unwrap();
    let mut enc = tiff::encoder::TiffEncoder::new(std::io::BufWriter::new(file)).unwrap();
    enc.write_image::<tiff::encoder::colortype::Gray32Float>(width, height, data).unwrap();
}

#[test]
fn real_float_tiff_is_read_back_exactly() {
    let (_tmp, dir) = copy_sample(1, IMAGES);
    let (w, h) = (2208u32, 1242u32);
    let mut data: Vec<f32> = (0..w * h).map(|i| 0.5 + (i % 9973) as f32 * 1e-4).collect();
    data[0] = f32::NAN;
    data[1] = f32::INFINITY;
    data[2] = 0.0;
    data[3] = -2.0;
    data[4] = f32::NEG_INFINITY;
    write_f32_tiff(&dir.join("observation_start/depth_map.tiff"), w, h, &data);
    let sample = load_sample(&dir).unwrap();
    let (depth, source) = load_depth(&sample, 1.0).unwrap();
    assert_eq!(source, DepthSource::DepthMapTiff);
    assert_eq!(depth.len(), data.len());
    assert!(depth[..5].iter().all(|d| d.is_nan()));
    assert!(depth[5..].iter().zip(&data[5..]).all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn wrong_size_or_type_tiff_is_an_error() {
    let (_tmp, dir) = copy_sample(1, IMAGES);
    let tiff_path = dir.join("observation_start/depth_map.tiff");
    write_f32_tiff(&tiff_path, 4, 3, &[1.0; 12]);
    let sample = load_sample(&dir).unwrap();
    let err = load_depth(&sample, 1.0).unwrap_err();
    assert_contains(&err.to_string(), &[&tiff_path.display().to_string(), "4x3", "expected 2208x1242"]);

    let file = std::fs::File::create(&tiff_path).unwrap();
    let mut enc = tiff::encoder::TiffEncoder::new(file).unwrap();
    enc.write_image::<tiff::encoder::colortype::Gray16>(2208, 1242, &vec![7u16; 2208 * 1242])
        .unwrap();
    let err = load_depth(&sample, 1.0).unwrap_err();
    assert_contains(&err.to_string(), &[&tiff_path.display().to_string(), "32-bit float"]);

    std::fs::write(&tiff_path, b"II*\0garbage").unwrap();
    let err = load_depth(&sample, 1.0).unwrap_err();
    assert_contains(&err.to_string(), &[&tiff_path.display().to_string(), "depth TIFF"]);
}
