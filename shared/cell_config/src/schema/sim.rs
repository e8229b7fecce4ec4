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
