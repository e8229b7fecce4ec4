//! Writes an observation directory in the dataset's format (SPEC §3), so what the
//! cell captures — a trial's result image, or frames a lab records for training —
//! is read back by the same loader and by `cell coverage`: `image_left.png`,
//! `depth_map.tiff` (float32 metres, NaN where unmeasured), the camera's intrinsics
//! and pose, both arms' base and TCP poses and, when known, their joints.

use std::io::BufWriter;
use std::path::Path;

use serde_json::{json, Value};

use crate::error::DatasetError;
use crate::layout;
use crate::observation::Observation;
use crate::pose::Pose;

/// The images of one observation, row-major, aligned.
pub struct ObservationImages<'a> {
    /// RGB8, `width * height * 3` bytes.
    pub rgb: &'a [u8],
    /// Metres along the camera axis, `width * height` values.
    pub depth: &'a [f32],
}

fn pose_json(p: &Pose) -> Value {
    let ([x, y, z], [roll, pitch, yaw]) = (p.position, p.euler_xyz);
    json!({
        "position_in_meters": { "x": x, "y": y, "z": z },
        "rotation_euler_xyz_in_radians": { "roll": roll, "pitch": pitch, "yaw": yaw },
    })
}

fn write_json(path: &Path, value: &Value) -> Result<(), DatasetError> {
    let text = serde_json::to_string_pretty(value).expect("a JSON value always serialises") + "\n";
    std::fs::write(path, text).map_err(|e| DatasetError::io(path, e))
}

/// Writes `geometry` (its `dir` is ignored) and `images` into `dir`, creating it.
pub fn write_observation(dir: &Path, geometry: &Observation, images: &ObservationImages<'_>) -> Result<(), DatasetError> {
    let k = &geometry.intrinsics;
    let pixels = k.width as usize * k.height as usize;
    if images.rgb.len() != pixels * 3 || images.depth.len() != pixels {
        return Err(DatasetError::InvalidField {
            path: dir.to_path_buf(),
            field: "images".to_owned(),
            got: format!("{} RGB bytes and {} depth values", images.rgb.len(), images.depth.len()),
            expected: format!("{} and {} for {}x{}", pixels * 3, pixels, k.width, k.height),
        });
    }
    std::fs::create_dir_all(dir).map_err(|e| DatasetError::io(dir, e))?;
    write_json(
        &dir.join(layout::CAMERA_INTRINSICS),
        &json!({
            "image_resolution": { "width": k.width, "height": k.height },
            "focal_lengths_in_pixels": { "fx": k.fx, "fy": k.fy },
            "principal_point_in_pixels": { "cx": k.cx, "cy": k.cy },
        }),
    )?;
    for (name, pose) in [
        (layout::CAMERA_POSE, &geometry.camera_pose_in_world),
        (layout::ARM_LEFT_POSE, &geometry.arm_left_pose_in_world),
        (layout::ARM_RIGHT_POSE, &geometry.arm_right_pose_in_world),
        (layout::ARM_LEFT_TCP_POSE, &geometry.arm_left_tcp_pose_in_world),
        (layout::ARM_RIGHT_TCP_POSE, &geometry.arm_right_tcp_pose_in_world),
    ] {
        write_json(&dir.join(name), &pose_json(pose))?;
    }
    for (name, joints) in [(layout::ARM_LEFT_JOINTS, &geometry.arm_left_joints), (layout::ARM_RIGHT_JOINTS, &geometry.arm_right_joints)] {
        if let Some(q) = joints {
            write_json(&dir.join(name), &json!({ "values": q }))?;
        }
    }
    let image_path = dir.join(layout::IMAGE_LEFT);
    image::save_buffer(&image_path, images.rgb, k.width, k.height, image::ColorType::Rgb8).map_err(|e| DatasetError::Decode {
        path: image_path.clone(),
        format: "PNG".to_owned(),
        message: format!("writing: {e}"),
    })?;
    let depth_path = dir.join(layout::DEPTH_MAP);
    let file = std::fs::File::create(&depth_path).map_err(|e| DatasetError::io(&depth_path, e))?;
    let encode_error = |e: tiff::TiffError| DatasetError::Decode { path: depth_path.clone(), format: "depth TIFF".to_owned(), message: format!("writing: {e}") };
    let mut encoder = tiff::encoder::TiffEncoder::new(BufWriter::new(file)).map_err(encode_error)?;
    encoder.write_image::<tiff::encoder::colortype::Gray32Float>(k.width, k.height, images.depth).map_err(encode_error)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{load_observation, read_depth_tiff, CameraIntrinsics};

    fn pose(x: f64, yaw: f64) -> Pose {
        Pose { position: [x, 0.25, 0.9266801808276479], euler_xyz: [-1.9760258764979506, 0.003, yaw] }
    }

    #[test]
    fn a_written_observation_reads_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let (w, h) = (8u32, 6u32);
        let geometry = Observation {
            dir: dir.path().to_path_buf(),
            intrinsics: CameraIntrinsics { width: w, height: h, fx: 1048.80224609375, fy: 1048.5, cx: 4.25, cy: 3.0 },
            camera_pose_in_world: pose(-1.3044313379641588, -1.5848662024427904),
            arm_left_pose_in_world: pose(0.0, 0.1),
            arm_right_pose_in_world: pose(0.1, 0.2),
            arm_left_tcp_pose_in_world: pose(0.2, 0.3),
            arm_right_tcp_pose_in_world: pose(0.3, 0.4),
            arm_left_joints: Some(vec![0.1, -0.2, 0.3, -2.0, 0.0, 1.9, 0.7]),
            arm_right_joints: None,
        };
        let rgb: Vec<u8> = (0..w * h * 3).map(|i| (i * 7 % 256) as u8).collect();
        let mut depth: Vec<f32> = (0..w * h).map(|i| 0.5 + i as f32 * 0.01).collect();
        depth[5] = f32::NAN;
        let out = dir.path().join("observation_result");
        write_observation(&out, &geometry, &ObservationImages { rgb: &rgb, depth: &depth }).unwrap();
        let back = load_observation(&out).unwrap();
        assert_eq!(back.intrinsics, geometry.intrinsics);
        assert_eq!(back.camera_pose_in_world, geometry.camera_pose_in_world);
        assert_eq!(back.arm_right_tcp_pose_in_world, geometry.arm_right_tcp_pose_in_world);
        assert_eq!(back.arm_left_joints, geometry.arm_left_joints);
        assert_eq!(back.arm_right_joints, None);
        let d = read_depth_tiff(&out.join(layout::DEPTH_MAP)).unwrap();
        assert!(d.values[5].is_nan());
        assert_eq!(d.values[6], depth[6]);
        assert_eq!(image::open(out.join(layout::IMAGE_LEFT)).unwrap().into_rgb8().into_raw(), rgb);
    }

    #[test]
    fn images_of_the_wrong_size_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let geometry = Observation {
            dir: dir.path().to_path_buf(),
            intrinsics: CameraIntrinsics { width: 4, height: 2, fx: 1.0, fy: 1.0, cx: 2.0, cy: 1.0 },
            camera_pose_in_world: pose(0.0, 0.0),
            arm_left_pose_in_world: pose(0.0, 0.0),
            arm_right_pose_in_world: pose(0.0, 0.0),
            arm_left_tcp_pose_in_world: pose(0.0, 0.0),
            arm_right_tcp_pose_in_world: pose(0.0, 0.0),
            arm_left_joints: None,
            arm_right_joints: None,
        };
        let e = write_observation(dir.path(), &geometry, &ObservationImages { rgb: &[0; 24], depth: &[0.0; 7] }).unwrap_err();
        assert!(e.to_string().contains("24 RGB bytes and 7 depth values"), "{e}");
    }
}
