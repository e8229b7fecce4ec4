use serde::{Deserialize, Serialize};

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
    /// Milliseconds one grasp selection (all candidates of a list, their plans
    /// included) or one holding-arm plan may take; candidates left when it is spent
    /// are dropped as not considered. Keeps the planner's heartbeats flowing.
    pub selection_budget_ms: u64,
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
    /// Milliseconds, 300..=10000: a requested holding-arm move fails when the
    /// supervisor has said nothing about it for this long (it re-sends its status
    /// every 100 ms while the arm moves).
    pub holding_status_timeout_ms: u64,
}

impl PlannerConfig {
    /// [`Self::sample_period_ms`] in seconds.
    pub fn sample_period_s(&self) -> f64 {
        self.sample_period_ms as f64 / 1000.0
    }
    /// [`Self::holding_status_timeout_ms`] in nanoseconds (the unit of the contract's stamps).
    pub fn holding_status_timeout_ns(&self) -> u64 {
        self.holding_status_timeout_ms.saturating_mul(1_000_000)
    }
}
