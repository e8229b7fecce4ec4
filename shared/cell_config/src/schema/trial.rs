use serde::{Deserialize, Serialize};

/// `[trial]`: the steps of one unfolding trial (`cell demo`) and their time limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialConfig {
    /// Each 100..=600000 milliseconds.
    pub setup_timeout_ms: u64,
    pub pick_timeout_ms: u64,
    pub regrasp_timeout_ms: u64,
    pub grasp_timeout_ms: u64,
    pub close_gripper_timeout_ms: u64,
    pub stretch_timeout_ms: u64,
    pub capture_timeout_ms: u64,
    pub pick: PickConfig,
}

/// `[trial.pick]`: steps i-ii, the cloth from the table into the left gripper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PickConfig {
    /// Run steps i-ii (the cloth starts on the table; needs a camera that sees the
    /// table: `camera.source = "sim"`), or start each trial with the cloth held by
    /// the left arm at `holding.q_default`, where the ICRA 2024 samples begin.
    pub enabled: bool,
    /// Metres, world (x, y, z), min < max: where the cloth is looked for on the table.
    pub table_region_min_m: [f64; 3],
    pub table_region_max_m: [f64; 3],
    /// Metres, 0.002..=0.1: depth points lower than this above the table are table.
    pub min_height_m: f64,
    /// Radians: the right arm holding the picked cloth up, clear of the table (step
    /// i's lift); inside the FR3 limits.
    pub q_lift_right: [f64; 7],
    /// Metres, 0.05..=1: the hanging cloth is looked for within this horizontal
    /// distance of the right gripper (step ii).
    pub hanging_radius_m: f64,
    /// Metres, 0.02..=0.5: in step ii, points lower than this above the table are
    /// the table or cloth lying on it, not the hanging cloth's lowest point.
    pub hanging_min_height_m: f64,
    /// Every n-th pixel of the frame is looked at, 1..=16.
    pub pixel_stride: u32,
}
