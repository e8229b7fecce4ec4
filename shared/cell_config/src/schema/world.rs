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
