use serde::{Deserialize, Serialize};

use super::Pose;

/// `[arms]`: exactly the two FR3 arms, `left` (holding) and `right` (grasping).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmsConfig {
    pub left: ArmConfig,
    pub right: ArmConfig,
}

impl ArmsConfig {
    /// The arm called `name` ("left" or "right").
    pub fn by_name(&self, name: &str) -> Option<&ArmConfig> {
        match name {
            "left" => Some(&self.left),
            "right" => Some(&self.right),
            _ => None,
        }
    }
}

/// `[arms.<side>]`: one arm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// What drives the arm (default: [`ArmBackend::Sim`]).
    #[serde(default)]
    pub backend: ArmBackend,
    /// IPv4 address of the arm's control unit; required when `backend = "fci"`, and
    /// checked to be an IPv4 address wherever it is given. Use [`ArmConfig::robot_addr`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_ip: Option<String>,
    /// Joint configuration (radians, joints 1..=7) the simulated arm starts in; also the
    /// arm's home. Inside [`crate::FR3_Q_LOWER`]..=[`crate::FR3_Q_UPPER`].
    pub q_start: [f64; 7],
    /// Pose of the arm's base (link0) in the world frame.
    pub base: Pose,
}

impl ArmConfig {
    /// [`Self::robot_ip`] parsed; `None` when absent or not an IPv4 address (a
    /// validated config with `backend = "fci"` always has one).
    pub fn robot_addr(&self) -> Option<std::net::Ipv4Addr> {
        self.robot_ip.as_deref().and_then(|s| s.parse().ok())
    }
}

/// `arms.<side>.backend`: what drives an arm.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ArmBackend {
    /// The simulated arm (configured by `[sim]`); needs no hardware.
    #[default]
    Sim,
    /// The real FR3 through the Franka Control Interface at `robot_ip`.
    Fci,
}

impl ArmBackend {
    /// The TOML spelling: `"sim"` or `"fci"`.
    pub fn as_str(self) -> &'static str {
        match self {
            ArmBackend::Sim => "sim",
            ArmBackend::Fci => "fci",
        }
    }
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
