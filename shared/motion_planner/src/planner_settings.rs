//! The planner's settings, from `[planner]` and `[world]` of the cell description.

use cell_config::CellConfig;
use fr3_model::Joints;

#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSettings {
    pub reach_m: f64,
    pub grasp_depth_m: f64,
    /// Increasing offsets back along the grasp z-axis, metres.
    pub approach_offsets_m: Vec<f64>,
    pub q7_step_rad: f64,
    pub q_desired: Joints,
    pub clearance_margin_m: f64,
    pub rrt_step_rad: f64,
    pub rrt_max_samples: u32,
    pub shortcut_attempts: u32,
    pub seed: u64,
    pub limit_fraction: f64,
    /// Fraction of the limits for the holding arm's moves.
    pub holding_limit_fraction: f64,
    pub sample_period_s: f64,
    /// Approach poses closer than this to the grasp may have the hand in the cloth.
    pub hand_in_cloth_m: f64,
}

impl PlannerSettings {
    pub fn from_config(cfg: &CellConfig) -> Self {
        let p = &cfg.planner;
        Self {
            reach_m: p.reach_m,
            grasp_depth_m: p.grasp_depth_m,
            approach_offsets_m: p.approach_offsets_m.clone(),
            q7_step_rad: p.q7_step_rad,
            q_desired: p.q_desired,
            clearance_margin_m: p.clearance_margin_m,
            rrt_step_rad: p.rrt_step_rad,
            rrt_max_samples: p.rrt_max_samples,
            shortcut_attempts: p.shortcut_attempts,
            seed: p.seed,
            limit_fraction: p.limit_fraction,
            holding_limit_fraction: p.holding_limit_fraction,
            sample_period_s: p.sample_period_ms as f64 / 1000.0,
            hand_in_cloth_m: p.hand_in_cloth_m,
        }
    }
}
