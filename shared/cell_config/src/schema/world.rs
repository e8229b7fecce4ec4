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

/// `[planner]`: grasp selection (Algorithm 1) and motion planning for the right arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerConfig {
    /// Candidates farther than this from the right arm's base are dropped, metres.
    pub reach_m: f64,
    /// The grasp is moved this far along its own z (deeper into the cloth), metres.
    pub grasp_depth_m: f64,
    /// Pre-grasp poses checked back along the grasp z-axis, metres; the approach
    /// runs from the largest through the others to the grasp.
    pub approach_offsets_m: Vec<f64>,
    /// Approach poses closer than this to the grasp may have the hand and link7 in
    /// the cloth (the fingers enter it over the last centimetres), metres.
    pub hand_in_cloth_m: f64,
    /// Step of the q7 sweep of the IK, radians.
    pub q7_step_rad: f64,
    /// Among all IK solutions the one closest to this configuration is taken.
    pub q_desired: [f64; 7],
    /// Extra clearance the planner keeps beyond `world.padding_m`, metres; it covers
    /// the motion between two checked configurations of an edge.
    pub clearance_margin_m: f64,
    /// Largest joint step (any joint) of one RRT-Connect extension, radians.
    pub rrt_step_rad: f64,
    /// RRT-Connect gives up after this many samples.
    pub rrt_max_samples: u32,
    /// Shortcutting attempts on the found path.
    pub shortcut_attempts: u32,
    /// Seed of the planner's random samples (the same seed plans the same path).
    pub seed: u64,
    /// Fraction of the FR3 velocity, acceleration and jerk limits the trajectory
    /// uses, (0, 1].
    pub limit_fraction: f64,
    /// Sampling period of the published trajectory, milliseconds.
    pub sample_period_ms: u64,
    /// Fraction of the FR3 limits for the holding arm's moves between q_default,
    /// q_near and q_far, (0, 1]: slow, the cloth hangs from it.
    pub holding_limit_fraction: f64,
}
