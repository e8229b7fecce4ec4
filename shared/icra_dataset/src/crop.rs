//! The robot-aware crop of the grasp model's input (SPEC §2): left, right and lower
//! borders from the two arm bases projected into the image, upper border 5 cm above
//! the left (holding) gripper's TCP. The training package computes the same crop
//! (`training/cedirnet/crop.py`); a test compares both on the shared samples.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::intrinsics::CameraIntrinsics;
use crate::observation::Observation;

/// Height of the upper border above the holding gripper's TCP, metres.
pub const ABOVE_GRIPPER_M: f64 = 0.05;

/// Pixel bounds `[x0, y0, x1, y1)` (x column, y row) within the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Crop {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Crop {
    pub fn full(k: &CameraIntrinsics) -> Self {
        Crop { x0: 0, y0: 0, x1: k.width, y1: k.height }
    }

    pub fn as_array(&self) -> [u32; 4] {
        [self.x0, self.y0, self.x1, self.y1]
    }

    /// Whether pixel `[u, v]` lies inside.
    pub fn contains(&self, pixel: [f64; 2]) -> bool {
        pixel[0] >= self.x0 as f64 && pixel[0] < self.x1 as f64 && pixel[1] >= self.y0 as f64 && pixel[1] < self.y1 as f64
    }
}

/// The crop for a camera at `world_from_camera` and the arms' base and holding-TCP
/// positions (world frame). A point behind the camera or an empty result (a camera
/// that sees the arms from an unexpected side) gives the whole image.
pub fn robot_aware_crop(
    k: &CameraIntrinsics,
    world_from_camera: &Isometry3<f64>,
    left_base: &Point3<f64>,
    right_base: &Point3<f64>,
    left_tcp: &Point3<f64>,
) -> Crop {
    let camera_from_world = world_from_camera.inverse();
    let top = left_tcp + Vector3::new(0.0, 0.0, ABOVE_GRIPPER_M);
    let project = |p: &Point3<f64>| k.project(&(camera_from_world * p));
    let (Some([ul, vl]), Some([ur, vr]), Some([_, v_top])) = (project(left_base), project(right_base), project(&top)) else {
        return Crop::full(k);
    };
    let clamp = |v: f64, hi: u32| v.clamp(0.0, hi as f64) as u32;
    let crop = Crop {
        x0: clamp(ul.min(ur).floor(), k.width),
        x1: clamp(ul.max(ur).ceil(), k.width),
        y0: clamp(v_top.floor(), k.height),
        y1: clamp(vl.max(vr).ceil(), k.height),
    };
    if crop.x1 <= crop.x0 || crop.y1 <= crop.y0 {
        return Crop::full(k);
    }
    crop
}

/// The crop of an observation from its recorded camera and arm poses.
pub fn observation_crop(o: &Observation) -> Crop {
    let position = |p: &crate::Pose| Point3::from(p.position);
    robot_aware_crop(
        &o.intrinsics,
        &o.camera_pose_in_world.to_isometry(),
        &position(&o.arm_left_pose_in_world),
        &position(&o.arm_right_pose_in_world),
        &position(&o.arm_left_tcp_pose_in_world),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn intrinsics() -> CameraIntrinsics {
        CameraIntrinsics { width: 2208, height: 1242, fx: 1000.0, fy: 1000.0, cx: 1104.0, cy: 621.0 }
    }

    /// Camera at the origin looking along world +x (camera Z), image right = world -y, down = world -z.
    fn camera() -> Isometry3<f64> {
        let r = nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0));
        Isometry3::from_parts(nalgebra::Translation3::identity(), nalgebra::UnitQuaternion::from_rotation_matrix(&r))
    }

    #[test]
    fn borders_come_from_the_projected_bases_and_the_point_above_the_gripper() {
        let k = intrinsics();
        // Bases 2 m ahead, 0.5 m either side, 0.6 m below; the TCP 0.3 m above the camera axis.
        let crop = robot_aware_crop(&k, &camera(), &Point3::new(2.0, 0.5, -0.6), &Point3::new(2.0, -0.5, -0.6), &Point3::new(2.0, 0.0, 0.25));
        // u = 1104 -/+ 1000 * 0.5 / 2, v_base = 621 + 1000 * 0.6 / 2, v_top = 621 - 1000 * 0.3 / 2.
        assert_eq!(crop, Crop { x0: 854, y0: 471, x1: 1354, y1: 921 });
        assert!(crop.contains([1104.0, 621.0]) && !crop.contains([1354.0, 621.0]));
    }

    #[test]
    fn bounds_are_clamped_and_a_point_behind_the_camera_gives_the_whole_image() {
        let k = intrinsics();
        let wide = robot_aware_crop(&k, &camera(), &Point3::new(1.0, 3.0, -3.0), &Point3::new(1.0, -3.0, -3.0), &Point3::new(1.0, 0.0, 3.0));
        assert_eq!(wide, Crop::full(&k));
        let behind = robot_aware_crop(&k, &camera(), &Point3::new(-1.0, 0.5, 0.0), &Point3::new(2.0, -0.5, -0.6), &Point3::new(2.0, 0.0, 0.25));
        assert_eq!(behind, Crop::full(&k));
    }
}
