use serde::{Deserialize, Serialize};

/// `[sim]`: the simulated arms (`backend = "sim"`) and the cloth between them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// Seed of the simulation's random numbers; the same seed gives the same run.
    pub seed: u64,
    /// Nm, 0..=1: standard deviation of the noise added to each measured joint torque.
    pub torque_noise_std_nm: f64,
    /// 0..=1: relative error of the friction compensation the simulated arm applies.
    pub friction_compensation_error: f64,
    /// Integration substeps per 1 ms control cycle, 1..=32.
    pub substeps: u32,
    /// 1..=1000: consecutive control cycles without a command after which the
    /// simulated arm faults with communication_constraints_violation (libfranka: 20).
    pub max_consecutive_lost: u32,
    pub cloth: ClothConfig,
    pub scene: SceneConfig,
}

/// `[sim.cloth]`: the simulated cloth held between the two grippers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClothConfig {
    /// Metres, 0.05..=2: gripper distance up to which the cloth hangs slack (no force).
    pub slack_length_m: f64,
    /// N/m, 1..=10000: spring constant of the cloth once it is taut.
    pub stiffness_n_m: f64,
    /// Metres, 0..=0.08: the width the simulated gripper closes on when it grasps.
    pub thickness_m: f64,
}

/// `[sim.scene]`: the simulated cloth as the simulated camera (`camera.source =
/// "sim"`) sees it: a crumpled pile on the table, then hanging from a gripper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    /// Metres, each 0.1..=1.5: the cloth's side lengths.
    pub cloth_size_m: [f64; 2],
    /// Particles along the longer side, 8..=200.
    pub particles: u32,
    /// Metres: the pile's footprint on the table (x, y), min < max.
    pub pile_min_m: [f64; 2],
    pub pile_max_m: [f64; 2],
    /// Metres, 0.02..=0.5, min <= max: height of the pile's top above the table.
    pub pile_height_m: [f64; 2],
    /// Metres, 0.005..=0.1: a gripper closing this near the cloth takes hold of it.
    pub grasp_radius_m: f64,
}
