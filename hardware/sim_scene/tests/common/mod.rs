#![allow(dead_code)]

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use sim_scene::{Gripper, SceneCamera};

/// The cell's ZED pose and intrinsics (rt_config/cell.toml), at `scale` of the
/// 2208 x 1242 image so that tests stay fast unoptimised.
pub fn zed(scale: f64) -> SceneCamera {
    SceneCamera {
        width: (2208.0 * scale).round() as usize,
        height: (1242.0 * scale).round() as usize,
        fx: 1048.8 * scale,
        fy: 1048.8 * scale,
        cx: 1104.6 * scale,
        cy: 621.7 * scale,
        world_from_camera: Isometry3::from_parts(
            Translation3::new(-1.3044, 0.0267, 0.9267),
            UnitQuaternion::from_euler_angles(-1.9760, 0.0034, -1.5849),
        ),
    }
}

pub fn open(p: Point3<f64>) -> Gripper {
    Gripper { tcp_world: p, closed: false }
}

pub fn closed(p: Point3<f64>) -> Gripper {
    Gripper { tcp_world: p, closed: true }
}

/// Where an arm waits out of the way, open.
pub fn parked(y: f64) -> Gripper {
    open(Point3::new(0.3, y, 0.8))
}
