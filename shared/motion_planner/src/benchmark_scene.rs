//! The fixed scene that the planner's tests, benchmarks and the OMPL comparison
//! share: the shipped cell description, the left arm holding a 40 x 55 cm sheet by
//! its corner at `q_default`, the sheet seen by the configured camera as a depth
//! image, and 20 grasps spread over the sheet, approached from the camera side as
//! in the ICRA 2024 data (gripper z along world +x).

use cell_config::CellConfig;
use cell_contract::{ArmId, CameraIntrinsics, GraspCandidate, Transform};
use collision_world::{cloth_from_depth, CollisionWorld, DepthImage};

use cell_contract::transform_conversion::isometry_to_transform;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// The sheet: the plane x = SHEET_X, y in SHEET_Y, z in SHEET_Z (world, metres).
pub const SHEET_X: f64 = 0.0;
pub const SHEET_Y: [f64; 2] = [-0.25, 0.15];
pub const SHEET_Z: [f64; 2] = [0.33, 0.88];

/// Depth image of the sheet from the configured camera (metres; 0 where the ray
/// misses it).
pub fn sheet_depth(cfg: &CellConfig) -> (Vec<f32>, CameraIntrinsics) {
    let (w, h) = (cfg.camera.width as usize, cfg.camera.height as usize);
    let i = &cfg.camera.intrinsics;
    let k = CameraIntrinsics { fx: i.fx, fy: i.fy, cx: i.cx, cy: i.cy };
    let world_from_camera = cfg.camera.pose_in_world.to_isometry();
    let origin = world_from_camera.translation.vector;
    let mut depth = vec![0.0f32; w * h];
    for v in 0..h {
        for u in 0..w {
            let ray_camera = Vector3::new((u as f64 - k.cx) / k.fx, (v as f64 - k.cy) / k.fy, 1.0);
            let ray = world_from_camera.rotation * ray_camera;
            if ray.x.abs() < 1e-9 {
                continue;
            }
            // Camera z of the hit = the ray parameter, since the ray has z = 1 in the camera.
            let t = (SHEET_X - origin.x) / ray.x;
            let hit = origin + ray * t;
            if t > 0.0 && (SHEET_Y[0]..=SHEET_Y[1]).contains(&hit.y) && (SHEET_Z[0]..=SHEET_Z[1]).contains(&hit.z) {
                depth[v * w + u] = t as f32;
            }
        }
    }
    (depth, k)
}

/// Start of the planning benchmark: the right arm behind the sheet (away from the
/// camera), so that every grasp needs a way around the sheet's edge.
pub const Q_BEHIND_SHEET: [f64; 7] = [-1.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// The collision world of the scene: left arm at `q_default`, the sheet as cloth.
pub fn scene_world(cfg: &CellConfig) -> CollisionWorld {
    let mut world = CollisionWorld::from_config(cfg);
    world.set_arm_configuration(ArmId::Left, &cfg.holding.q_default);
    let (depth, intrinsics) = sheet_depth(cfg);
    let image = DepthImage {
        depth_m: &depth,
        width: cfg.camera.width as usize,
        height: cfg.camera.height as usize,
        intrinsics,
        world_from_camera: cfg.camera.pose_in_world.to_isometry(),
    };
    let cloth = cloth_from_depth(&image, &cfg.world.cloth, &[world.posed_arm(ArmId::Left), world.posed_arm(ArmId::Right)]);
    world.set_cloth(cloth);
    world
}

/// A grasp on the sheet's front face at (y, z), gripper z along world +x, closing
/// direction turned `yaw` about the approach from world -z (the data set's grasps
/// have roll -pi/2 and yaw near -pi/2: R = Rz(yaw) Rx(-pi/2)).
pub fn sheet_grasp(y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
    Isometry3::from_parts(Translation3::new(SHEET_X, y, z), r)
}

/// The 20 standard grasps: a 5 x 4 grid over the sheet, yaw varied per grasp.
pub fn standard_grasps() -> Vec<Isometry3<f64>> {
    let mut out = Vec::new();
    for row in 0..4 {
        for col in 0..5 {
            let y = SHEET_Y[0] + 0.04 + col as f64 * (SHEET_Y[1] - SHEET_Y[0] - 0.08) / 4.0;
            let z = SHEET_Z[0] + 0.05 + row as f64 * 0.1;
            let yaw = -std::f64::consts::FRAC_PI_2 + 0.3 * (((row * 5 + col) % 5) as f64 - 2.0) / 2.0;
            out.push(sheet_grasp(y, z, yaw));
        }
    }
    out
}

/// `pose` as a contract candidate with `confidence` (camera pose left at identity).
pub fn candidate(pose: &Isometry3<f64>, confidence: f64) -> GraspCandidate {
    let p = Point3::from(pose.translation.vector);
    GraspCandidate::new([p.y, p.z], confidence, Transform::IDENTITY, isometry_to_transform(pose), true)
}
