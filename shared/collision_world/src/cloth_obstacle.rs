//! The hanging cloth as an obstacle: depth pixels back-projected into the world,
//! cropped to the region where the cloth hangs, with the arms' own points removed,
//! thinned to one sphere per voxel.

use cell_config::ClothObstacleConfig;
use cell_contract::CameraIntrinsics;
use nalgebra::{Isometry3, Point3};
use parry3d::math::{Pose, Vector as PVec};
use parry3d::shape::{Ball, Compound, SharedShape};

use crate::PosedArm;

/// A depth image in metres, row-major (0 or non-finite = no reading).
#[derive(Debug, Clone, Copy)]
pub struct DepthImage<'a> {
    pub depth_m: &'a [f32],
    pub width: usize,
    pub height: usize,
    pub intrinsics: CameraIntrinsics,
    pub world_from_camera: Isometry3<f64>,
}

/// Spheres covering the cloth, with a bounding-volume tree for the queries.
#[derive(Clone)]
pub struct ClothObstacle {
    pub centres: Vec<[f32; 3]>,
    pub radius: f32,
    pub(crate) compound: Option<Compound>,
}

impl std::fmt::Debug for ClothObstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClothObstacle").field("spheres", &self.centres.len()).field("radius", &self.radius).finish()
    }
}

impl ClothObstacle {
    /// No cloth (nothing detected, or the cloth is not modelled).
    pub fn empty() -> Self {
        Self { centres: Vec::new(), radius: 0.0, compound: None }
    }

    /// Spheres of `radius` at `centres` (world frame).
    pub fn from_spheres(centres: Vec<[f32; 3]>, radius: f32) -> Self {
        let compound = (!centres.is_empty()).then(|| {
            let ball = SharedShape::new(Ball::new(radius));
            let parts: Vec<(Pose, SharedShape)> = centres
                .iter()
                .map(|c| (Pose::from_translation(PVec::new(c[0], c[1], c[2])), ball.clone()))
                .collect();
            Compound::new(parts)
        });
        Self { centres, radius, compound }
    }

    pub fn len(&self) -> usize {
        self.centres.len()
    }

    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }
}

/// Builds the cloth obstacle from one depth image: every `pixel_stride`-th pixel with
/// a depth in `depth_range_m`, inside the region box, not inside any of `arms`,
/// one sphere per `voxel_m` cube (at the mean of its points).
pub fn cloth_from_depth(image: &DepthImage<'_>, cfg: &ClothObstacleConfig, arms: &[&PosedArm]) -> ClothObstacle {
    let stride = cfg.pixel_stride.max(1) as usize;
    let [near, far] = cfg.depth_range_m;
    let k = &image.intrinsics;
    let voxel = cfg.voxel_m;
    let mut sums: std::collections::HashMap<(i32, i32, i32), ([f64; 3], u32)> = std::collections::HashMap::new();
    let mut order: Vec<(i32, i32, i32)> = Vec::new();
    let rows = image.height.min(image.depth_m.len() / image.width.max(1));
    for v in (0..rows).step_by(stride) {
        for u in (0..image.width).step_by(stride) {
            let z = image.depth_m[v * image.width + u] as f64;
            if !(z.is_finite() && z >= near && z <= far) {
                continue;
            }
            let camera_point = Point3::new((u as f64 - k.cx) * z / k.fx, (v as f64 - k.cy) * z / k.fy, z);
            let p = image.world_from_camera * camera_point;
            let inside = (0..3).all(|i| p[i] >= cfg.region_min_m[i] && p[i] <= cfg.region_max_m[i]);
            if !inside {
                continue;
            }
            let pv = PVec::new(p.x as f32, p.y as f32, p.z as f32);
            if arms.iter().any(|arm| arm.aabb.contains_local_point(pv) && arm.contains_point(pv)) {
                continue;
            }
            let key = ((p.x / voxel).floor() as i32, (p.y / voxel).floor() as i32, (p.z / voxel).floor() as i32);
            let entry = sums.entry(key).or_insert_with(|| {
                order.push(key);
                ([0.0; 3], 0)
            });
            for i in 0..3 {
                entry.0[i] += p[i];
            }
            entry.1 += 1;
        }
    }
    // Voxels in first-seen order: the same image always gives the same spheres.
    let centres = order
        .into_iter()
        .map(|key| {
            let (s, n) = sums[&key];
            [(s[0] / n as f64) as f32, (s[1] / n as f64) as f32, (s[2] / n as f64) as f32]
        })
        .collect();
    ClothObstacle::from_spheres(centres, cfg.sphere_radius_m as f32)
}
