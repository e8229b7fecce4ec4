use serde::{Deserialize, Serialize};

use super::Pose;

/// `[world]`: what the planner must not hit, besides the two arms themselves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldConfig {
    /// Metres added to the radius of every arm and hand capsule (a safety distance).
    pub padding_m: f64,
    /// Fixed boxes: the table, the virtual boundary walls, anything bolted down
    /// (`[[world.box]]`).
    #[serde(rename = "box")]
    pub boxes: Vec<BoxObstacle>,
    /// Size of the box around the camera, metres; placed at `camera.pose_in_world`.
    pub camera_size_m: [f64; 3],
    pub cloth: ClothObstacleConfig,
}

/// `[[world.box]]`: an oriented box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxObstacle {
    /// Used in collision reports; `[a-z0-9_]`, unique.
    pub name: String,
    /// Pose of the box centre in the world.
    pub pose: Pose,
    /// Full edge lengths along the box's own x, y, z, metres.
    pub size_m: [f64; 3],
}

/// `[world.cloth]`: the hanging cloth as an obstacle, from the depth image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClothObstacleConfig {
    /// Edge of the voxels that the cloth's points are thinned to, metres.
    pub voxel_m: f64,
    /// Radius of the sphere placed at each kept voxel, metres (>= voxel_m / 2 so
    /// neighbouring spheres leave no gap).
    pub sphere_radius_m: f64,
    /// Only depth readings in this range count as cloth, metres.
    pub depth_range_m: [f64; 2],
    /// Only points inside this world box count as cloth (the region in front of
    /// the arms where the held cloth hangs): minimum and maximum corners, metres.
    pub region_min_m: [f64; 3],
    pub region_max_m: [f64; 3],
    /// Every n-th pixel in each direction is back-projected, 1..=32.
    pub pixel_stride: u32,
}

/// The name of the `[[world.box]]` the arms stand on; steps i-ii search the cloth
/// on its top face and the simulated scene lays the cloth there.
pub const TABLE_BOX: &str = "table";

/// The top face of the `table` box in the world: its height and the x, y bounds of
/// its footprint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableTop {
    pub z_m: f64,
    pub min_xy_m: [f64; 2],
    pub max_xy_m: [f64; 2],
}

impl WorldConfig {
    /// The `table` box's top face, if the box is there and level (roll = pitch = 0;
    /// validation asks for both when steps i-ii run). A yawed table's footprint is
    /// the x, y bounds of its four top corners.
    pub fn table_top(&self) -> Option<TableTop> {
        let b = self.boxes.iter().find(|b| b.name == TABLE_BOX)?;
        let [roll, pitch, yaw] = b.pose.euler_xyz;
        if roll != 0.0 || pitch != 0.0 {
            return None;
        }
        let [cx, cy, cz] = b.pose.position;
        let [hx, hy, hz] = b.size_m.map(|s| s / 2.0);
        let (ex, ey) = ((hx * yaw.cos()).abs() + (hy * yaw.sin()).abs(), (hx * yaw.sin()).abs() + (hy * yaw.cos()).abs());
        Some(TableTop { z_m: cz + hz, min_xy_m: [cx - ex, cy - ey], max_xy_m: [cx + ex, cy + ey] })
    }
}
