//! The RGB-D model's fourth input channel (SPEC §2): each pixel's point, from its
//! depth, as its signed distance to the world XZ-plane through the holding gripper,
//! [-0.5, 0.5] m mapped to [-1, 1]; 0 where there is no depth (non-finite or <= 0,
//! the ZED's "no measurement"). The arithmetic is the training package's
//! (`cedirnet.icra_dataset.depth_encoding`): float32 throughout.

use cell_contract::CameraIntrinsics;
use grasp_inference::CropRect;
use nalgebra::{Isometry3, Point3};

/// Half the encoded range, metres: +-0.5 m maps to +-1.
const HALF_RANGE_M: f32 = 0.5;

/// Writes the encoding of the pixels of `crop` of the row-major `depth`
/// (`width` wide) into the same pixels of `out`; the rest of `out` is left alone
/// (the model reads only the crop).
pub fn encode_depth(depth: &[f32], width: usize, crop: CropRect, k: &CameraIntrinsics, world_from_camera: &Isometry3<f64>, left_tcp: &Point3<f64>, out: &mut [f32]) {
    let r = world_from_camera.rotation.to_rotation_matrix();
    let row = r.matrix().row(1);
    let (r0, r1, r2) = (row[0] as f32, row[1] as f32, row[2] as f32);
    let ty = world_from_camera.translation.vector.y as f32;
    let tcp_y = left_tcp.y as f32;
    let (fx, fy, cx, cy) = (k.fx as f32, k.fy as f32, k.cx as f32, k.cy as f32);
    for v in crop.y0..crop.y1 {
        let line = v * width;
        let y_ray = (v as f32 - cy) / fy;
        for u in crop.x0..crop.x1 {
            let z = depth[line + u];
            out[line + u] = if z.is_finite() && z > 0.0 {
                let (x, y) = ((u as f32 - cx) / fx * z, y_ray * z);
                let world_y = x * r0 + y * r1 + z * r2 + ty;
                ((world_y - tcp_y) / HALF_RANGE_M).clamp(-1.0, 1.0)
            } else {
                0.0
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion, Vector3};

    #[test]
    fn distance_to_the_gripper_plane_clipped_at_half_a_metre() {
        // A camera at the world origin looking along world +y (its z): depth is world y.
        let look = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
        let camera = Isometry3::from_parts(Translation3::identity(), look);
        let k = CameraIntrinsics { fx: 100.0, fy: 100.0, cx: 1.0, cy: 0.0 };
        let tcp = Point3::new(0.0, 1.0, 0.0);
        let depth = [1.0f32, 1.25, 0.6, 3.0, f32::NAN, 0.0];
        let mut out = [9.0f32; 6];
        encode_depth(&depth, 3, CropRect::full(3, 2), &k, &camera, &tcp, &mut out);
        let expected = [0.0, 0.5, -0.8, 1.0, 0.0, 0.0];
        for (o, e) in out.iter().zip(expected) {
            assert!((o - e).abs() < 1e-6, "{out:?}");
        }
        // Only the crop is written.
        let mut out = [9.0f32; 6];
        encode_depth(&depth, 3, CropRect::new(1, 0, 2, 1), &k, &camera, &tcp, &mut out);
        assert_eq!(out[0], 9.0);
        assert!((out[1] - 0.5).abs() < 1e-6);
    }
}
