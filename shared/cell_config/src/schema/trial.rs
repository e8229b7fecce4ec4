use serde::{Deserialize, Serialize};

/// `[trial]`: the time limits of the steps of one unfolding trial (`cell demo`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialConfig {
    /// Each 100..=600000 milliseconds.
    pub setup_timeout_ms: u64,
    pub grasp_timeout_ms: u64,
    pub close_gripper_timeout_ms: u64,
    pub stretch_timeout_ms: u64,
    pub capture_timeout_ms: u64,
}
