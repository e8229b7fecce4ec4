//! A grasp's pose from what the model says at its pixel: the point back-projected
//! at its depth, the orientation from the camera-frame Euler angles (SPEC §2:
//! extrinsic XYZ, R = Rz(yaw) Ry(pitch) Rx(roll), the data set's convention), and,
//! for the 3-DoF model, the approach levelled to the table.

use cell_contract::CameraIntrinsics;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The point at `depth_m` along the camera axis behind pixel [u, v] (pixel indices
/// as coordinates, the pinhole model of the intrinsics).
pub fn back_project(k: &CameraIntrinsics, pixel: [f64; 2], depth_m: f64) -> Point3<f64> {
    Point3::new((pixel[0] - k.cx) / k.fx * depth_m, (pixel[1] - k.cy) / k.fy * depth_m, depth_m)
}

/// The grasp in the camera frame: at `point`, turned by `euler` [roll, pitch, yaw].
pub fn camera_from_grasp(point: Point3<f64>, euler: [f64; 3]) -> Isometry3<f64> {
    let rotation = UnitQuaternion::from_euler_angles(euler[0], euler[1], euler[2]);
    Isometry3::from_parts(Translation3::from(point.coords), rotation)
}

/// The 3-DoF model's grasp (SPEC §2: "yaw only ..., approach parallel to the
/// table"): its predicted rotation about the camera axis is kept as the turn about
/// the approach, and the approach (gripper z) is the camera-frame grasp's z
/// projected onto the horizontal plane of the world. `None` when that projection
/// vanishes (a camera looking straight down gives no horizontal approach).
pub fn level_approach(world_from_grasp: &Isometry3<f64>) -> Option<Isometry3<f64>> {
    let r = world_from_grasp.rotation.to_rotation_matrix();
    let z = r.matrix().column(2).into_owned();
    let z = Vector3::new(z.x, z.y, 0.0);
    if z.norm() < 1e-3 {
        return None;
    }
    let z = z.normalize();
    let x = r.matrix().column(0).into_owned();
    let x = x - z * x.dot(&z);
    // x was orthogonal to the original z; it is parallel to the levelled z only
    // when the original closing direction was vertical and z nearly so, which the
    // norm check above already excludes, except for exact degeneracies.
    if x.norm() < 1e-6 {
        return None;
    }
    let x = x.normalize();
    let y = z.cross(&x);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Some(Isometry3::from_parts(world_from_grasp.translation, UnitQuaternion::from_rotation_matrix(&rotation)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn k() -> CameraIntrinsics {
        CameraIntrinsics { fx: 1000.0, fy: 1000.0, cx: 1104.0, cy: 621.0 }
    }

    #[test]
    fn back_projection_inverts_the_pinhole_projection() {
        let p = back_project(&k(), [1304.0, 421.0], 1.5);
        assert!((p - Point3::new(0.3, -0.3, 1.5)).norm() < 1e-12);
        let (u, v) = (k().fx * p.x / p.z + k().cx, k().fy * p.y / p.z + k().cy);
        assert!((u - 1304.0).abs() < 1e-9 && (v - 421.0).abs() < 1e-9);
    }

    #[test]
    fn euler_angles_compose_as_rz_ry_rx() {
        let (roll, pitch, yaw) = (0.3, -0.7, 2.1);
        let pose = camera_from_grasp(Point3::origin(), [roll, pitch, yaw]);
        let (c, s) = (f64::cos, f64::sin);
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, c(roll), -s(roll), 0.0, s(roll), c(roll));
        let ry = Matrix3::new(c(pitch), 0.0, s(pitch), 0.0, 1.0, 0.0, -s(pitch), 0.0, c(pitch));
        let rz = Matrix3::new(c(yaw), -s(yaw), 0.0, s(yaw), c(yaw), 0.0, 0.0, 0.0, 1.0);
        assert!((pose.rotation.to_rotation_matrix().matrix() - rz * ry * rx).abs().max() < 1e-12);
    }

    #[test]
    fn levelling_keeps_a_horizontal_approach_and_makes_a_tilted_one_horizontal() {
        // A grasp approaching along world +x, closing along world -y: already level.
        let level = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[-Vector3::y(), -Vector3::z(), Vector3::x()]));
        let pose = Isometry3::from_parts(Translation3::new(0.1, 0.2, 0.9), UnitQuaternion::from_rotation_matrix(&level));
        let out = level_approach(&pose).unwrap();
        assert!((out.to_homogeneous() - pose.to_homogeneous()).abs().max() < 1e-12);
        // Tilted 20 degrees down about the closing axis: the approach becomes +x again,
        // the closing axis stays, the position does not move.
        let tilted = Isometry3::from_parts(pose.translation, pose.rotation * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.35));
        let out = level_approach(&tilted).unwrap();
        let r = out.rotation.to_rotation_matrix();
        assert!((r.matrix().column(2) - Vector3::x()).norm() < 1e-9);
        assert!((r.matrix().column(0) + Vector3::y()).norm() < 1e-9);
        assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
        assert_eq!(out.translation, pose.translation);
    }

    #[test]
    fn a_vertical_approach_cannot_be_levelled() {
        let down = Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
        assert!(level_approach(&down).is_none());
    }
}
