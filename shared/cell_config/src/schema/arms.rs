use serde::{Deserialize, Serialize};

use super::Pose;

/// `[arms]`: exactly the two FR3 arms, `left` (holding) and `right` (grasping).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmsConfig {
    pub left: ArmConfig,
    pub right: ArmConfig,
}

/// `[arms.<side>]`: one arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// Pose of the arm's base (link0) in the world frame.
    pub base: Pose,
}

/// `[holding]`: the left (holding) arm's joint configurations of Algorithm 1, radians,
/// 7 FR3 joints each, inside [`crate::FR3_Q_LOWER`]..=[`crate::FR3_Q_UPPER`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoldingConfig {
    pub q_default: [f64; 7],
    pub q_near: [f64; 7],
    pub q_far: [f64; 7],
}

impl HoldingConfig {
    /// The configurations in the order Algorithm 1 tries them, with their key names.
    pub fn in_order(&self) -> [(&'static str, &[f64; 7]); 3] {
        [
            ("q_default", &self.q_default),
            ("q_near", &self.q_near),
            ("q_far", &self.q_far),
        ]
    }
}
