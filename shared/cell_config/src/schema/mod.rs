//! The typed schema of `rt_config/cell.toml`: plain data, one struct per TOML table.
//!
//! Every struct denies unknown fields, so a misspelt key is an error instead of a
//! silently ignored setting. Ranges and cross-field rules are checked afterwards by
//! [`crate::validate`]; a `CellConfig` returned by the loader has passed both.

mod arms;
mod camera;
mod inference;
mod planner;
mod pose;
mod process;
mod qos;
mod sim;
mod supervisor;
mod torque_loop;
mod trial;
mod world;

pub use arms::{ArmBackend, ArmConfig, ArmsConfig, HoldingConfig};
pub use camera::{CameraConfig, CameraSource, Intrinsics, ReplayConfig};
pub use inference::{GraspPolicy, InferenceConfig, PointCloudApproach, PointCloudPolicyConfig};
pub use pose::Pose;
pub use process::ProcessConfig;
pub use qos::{FrameQos, HealthQos, QosConfig};
pub use sim::{ClothConfig, SceneConfig, SimConfig};
pub use supervisor::SupervisorConfig;
pub use torque_loop::{RealtimeConfig, StretchConfig, TorqueLoopConfig};
pub use planner::PlannerConfig;
pub use trial::{PickConfig, TrialConfig};
pub use world::{BoxObstacle, ClothObstacleConfig, TableTop, WorldConfig, TABLE_BOX};

use serde::{Deserialize, Serialize};

/// The whole cell description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellConfig {
    pub cell: CellSection,
    pub camera: CameraConfig,
    pub arms: ArmsConfig,
    pub holding: HoldingConfig,
    pub qos: QosConfig,
    pub supervisor: SupervisorConfig,
    pub torque_loop: TorqueLoopConfig,
    pub sim: SimConfig,
    pub world: WorldConfig,
    pub planner: PlannerConfig,
    pub inference: InferenceConfig,
    pub trial: TrialConfig,
    /// The process graph, in start order (`[[process]]` tables).
    #[serde(rename = "process")]
    pub processes: Vec<ProcessConfig>,
}

/// `[cell]`: identity of the cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSection {
    /// `[A-Za-z0-9_-]`, 1..=32 characters; the prefix of every iceoryx2 service name.
    pub name: String,
}

impl CellConfig {
    /// Full iceoryx2 service name for a service suffix, e.g. `cell/camera/frame`.
    pub fn service_name(&self, suffix: &str) -> String {
        format!("{}/{}", self.cell.name, suffix)
    }

    /// The process with this name, if any.
    pub fn process(&self, name: &str) -> Option<&ProcessConfig> {
        self.processes.iter().find(|p| p.name == name)
    }

    /// The enabled processes, in start order.
    pub fn enabled_processes(&self) -> impl Iterator<Item = &ProcessConfig> {
        self.processes.iter().filter(|p| p.enabled)
    }
}
