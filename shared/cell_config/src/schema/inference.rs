use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// `inference.policy`: how grasp candidates are found (the paper's comparisons).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspPolicy {
    /// CeDiRNet-6DoF: the model's full grasp pose.
    #[default]
    #[serde(rename = "cedirnet_6dof")]
    Cedirnet6dof,
    /// The paper's 3-DoF baseline: the model's point and in-image yaw only, the
    /// approach parallel to the table.
    #[serde(rename = "cedirnet_3dof_baseline")]
    Cedirnet3dofBaseline,
    /// No model: the lowest edge point of the hanging cloth's point cloud
    /// (`[inference.point_cloud]`).
    PointCloudHeuristic,
}

impl GraspPolicy {
    pub const ALL: [GraspPolicy; 3] = [GraspPolicy::Cedirnet6dof, GraspPolicy::Cedirnet3dofBaseline, GraspPolicy::PointCloudHeuristic];

    pub fn name(self) -> &'static str {
        match self {
            GraspPolicy::Cedirnet6dof => "cedirnet_6dof",
            GraspPolicy::Cedirnet3dofBaseline => "cedirnet_3dof_baseline",
            GraspPolicy::PointCloudHeuristic => "point_cloud_heuristic",
        }
    }

    /// Whether the policy runs the grasp model.
    pub fn uses_model(self) -> bool {
        self != GraspPolicy::PointCloudHeuristic
    }
}

impl std::str::FromStr for GraspPolicy {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        GraspPolicy::ALL.into_iter().find(|p| p.name() == s).ok_or_else(|| {
            let names: Vec<&str> = GraspPolicy::ALL.iter().map(|p| p.name()).collect();
            format!("grasp policy `{s}`: expected one of {}", names.join(", "))
        })
    }
}

/// `inference.point_cloud.approach`: the heuristic's approach direction.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointCloudApproach {
    /// Horizontally into the cloth, against the surface normal's horizontal part,
    /// the fingers closing vertically across the edge.
    #[default]
    HorizontalNormal,
    /// In the cloth's plane from the edge towards the neighbourhood's mean, the
    /// fingers closing across the cloth.
    NeighbourhoodMean,
}

/// `[inference.point_cloud]`: the model-free heuristic in the manner of the ICRA
/// 2024 competition's third-placed entry. The cloth's points are those of
/// `[world.cloth]`'s depth range and region (the planner's cloth obstacle).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointCloudPolicyConfig {
    /// Every n-th pixel of the crop in each direction is a point, 1..=16.
    pub pixel_stride: u32,
    /// Radius of a point's neighbourhood (surface variation, normal), metres, 0.005..=0.2.
    pub neighbourhood_m: f64,
    /// Surface variation lambda_min / (lambda_0 + lambda_1 + lambda_2) from which a
    /// point is an edge, 0.001..=0.333 (the silhouette of the cloth is edge too).
    pub edge_variation: f64,
    /// Edge points within this height of the lowest one are taken nearest the camera
    /// first, metres, 0.005..=0.5.
    pub lowest_band_m: f64,
    /// Candidates at least this far apart, metres, 0..=0.5.
    pub min_separation_m: f64,
    pub approach: PointCloudApproach,
}

impl Default for PointCloudPolicyConfig {
    fn default() -> Self {
        PointCloudPolicyConfig {
            pixel_stride: 4,
            neighbourhood_m: 0.03,
            edge_variation: 0.05,
            lowest_band_m: 0.05,
            min_separation_m: 0.04,
            approach: PointCloudApproach::HorizontalNormal,
        }
    }
}

/// `[inference]`: the grasp model the inference process runs on each frame it takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InferenceConfig {
    /// Dense CeDiRNet ONNX file (its model card beside it); relative to the config
    /// file's directory. Checked against its card by the inference process at start.
    pub dense_model: PathBuf,
    /// LocNet ONNX file (its card beside it).
    pub locnet_model: PathBuf,
    /// `cpu`, `cuda[:N]` or `tensorrt[:N]`.
    pub execution_provider: String,
    /// Threads ONNX Runtime uses within one operator, 0..=64; 0 = one per core.
    pub intra_threads: u32,
    /// Peak threshold on LocNet's heat, 0..=10; absent: the LocNet card's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_threshold: Option<f64>,
    /// Candidates published per frame, 1..=64.
    pub max_candidates: u32,
    /// Side of the square window whose valid depths' median is a candidate's depth,
    /// pixels, odd, 1..=31.
    pub depth_window_px: u32,
    /// Valid depths, metres, 0.05..=20, increasing.
    pub depth_range_m: [f64; 2],
    /// One frame taking longer than this stops the process's heartbeats, so the
    /// supervisor restarts a hung model, milliseconds, 100..=600000.
    pub frame_timeout_ms: u64,
    /// `cedirnet_6dof` (default), `cedirnet_3dof_baseline` or `point_cloud_heuristic`.
    #[serde(default)]
    pub policy: GraspPolicy,
    #[serde(default)]
    pub point_cloud: PointCloudPolicyConfig,
}
