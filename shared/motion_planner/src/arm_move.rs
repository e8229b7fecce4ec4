//! One motion of steps i-ii (SPEC §1): an arm to a grasp of the cloth, through its
//! straight approach, or to a joint configuration. Unlike Algorithm 1 there is one
//! goal and no retry, and the cloth is no obstacle: it lies on the table (the table
//! is) or hangs from the gripper being moved or about to grasp it.

use std::time::{Duration, Instant};

use cell_contract::ArmId;
use collision_world::{ClothObstacle, CollisionWorld};
use fr3_model::Joints;
use nalgebra::Isometry3;

use crate::grasp_selection::{evaluate_grasp, plan_grasp, planning_world};
use crate::{plan_through, MotionPlan, PlannerConfig};

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmMoveGoal {
    /// A grasp in the candidates' convention (z the approach, x the closing
    /// direction), deepened by `grasp_depth_m` as every grasp is.
    Grasp(Isometry3<f64>),
    Joints(Joints),
}

/// The motion of `arm` from `q_actual` to `goal` in `world` (both arms at their
/// measured configurations); IK solutions closest to `desired`. The search stops
/// after the planner's `selection_budget_ms`.
pub fn plan_arm_move(
    world: &CollisionWorld,
    settings: &PlannerConfig,
    arm: ArmId,
    desired: &Joints,
    goal: &ArmMoveGoal,
    q_actual: &Joints,
) -> Result<MotionPlan, String> {
    let mut free = world.clone();
    free.set_cloth(ClothObstacle::empty());
    let deadline = Some(Instant::now() + Duration::from_millis(settings.selection_budget_ms));
    match goal {
        ArmMoveGoal::Grasp(world_from_grasp) => {
            let goal = evaluate_grasp(&planning_world(&free, settings), settings, arm, desired, world_from_grasp, q_actual).map_err(|r| r.to_string())?;
            plan_grasp(&free, settings, &goal, q_actual, deadline).map_err(|e| format!("no motion: {e}"))
        }
        ArmMoveGoal::Joints(q) => plan_through(&free, arm, q_actual, q, &[], settings, deadline).map_err(|e| format!("no motion: {e}")),
    }
}
