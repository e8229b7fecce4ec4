//! One motion of one arm: RRT-Connect to the goal, shortcutting, then (for a
//! grasp) the straight approach legs, timed within the FR3 limits.

use cell_config::PlannerConfig;
use std::time::Instant;

use arm_safety::TrajectoryCheck;
use cell_contract::{ArmId, TrajectoryPoint};
use collision_world::{ClothContact, Collision, CollisionWorld};
use fr3_model::Joints;
use seeded_rng::SplitMix64;

use crate::rrt_connect::{rrt_connect, RrtFailure, RrtParams};
use crate::shortcut::shortcut;
use crate::time_parameterization::{limit_usage, time_parameterize, LimitUsage, TimingFailure};
use crate::MotionChecker;

#[derive(Debug, Clone)]
pub struct MotionPlan {
    /// Joint-space waypoints, start first; the arm stops at each.
    pub waypoints: Vec<Joints>,
    /// Waypoints RRT-Connect found before shortcutting.
    pub rrt_waypoints: usize,
    /// The trajectory, sampled every `sample_period_s`, starting at rest at the start.
    pub points: Vec<TrajectoryPoint>,
    /// Per point, the waypoint edge it lies on.
    pub point_edges: Vec<usize>,
    /// Per waypoint edge, whether the hand may touch the cloth there.
    pub edge_contacts: Vec<ClothContact>,
    pub duration_s: f64,
    /// Largest fraction of the FR3 limits used.
    pub usage: LimitUsage,
    /// Configurations checked for collisions while planning.
    pub collision_checks: u64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum PlanError {
    StartInCollision(Collision),
    GoalInCollision(Collision),
    NoPath(RrtFailure),
    /// The straight approach leg `leg` (0 = the first after the free motion) hits something.
    ApproachBlocked { leg: usize, collision: Collision },
    Timing(TimingFailure),
}

impl std::fmt::Display for PlanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanError::StartInCollision(c) => write!(f, "the start configuration is in collision ({c})"),
            PlanError::GoalInCollision(c) => write!(f, "the goal configuration is in collision ({c})"),
            PlanError::NoPath(e) => write!(f, "{e}"),
            PlanError::ApproachBlocked { leg, collision } => write!(f, "approach leg {leg} is blocked ({collision})"),
            PlanError::Timing(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for PlanError {}

/// A free motion `from` → `to` for `arm` in `world`.
pub fn plan_motion(
    world: &CollisionWorld,
    arm: ArmId,
    from: &Joints,
    to: &Joints,
    settings: &PlannerConfig,
) -> Result<MotionPlan, PlanError> {
    plan_through(world, arm, from, to, &[], settings, None)
}

/// A free motion `from` → `to`, then straight legs through `approach` (each
/// configuration with what it may touch; a leg may touch what its end may); the
/// search gives up at `deadline`.
pub fn plan_through(
    world: &CollisionWorld,
    arm: ArmId,
    from: &Joints,
    to: &Joints,
    approach: &[(Joints, ClothContact)],
    settings: &PlannerConfig,
    deadline: Option<Instant>,
) -> Result<MotionPlan, PlanError> {
    let checker = MotionChecker::new(world, arm, settings.clearance_margin_m);
    checker.check(from, ClothContact::Forbidden).map_err(PlanError::StartInCollision)?;
    checker.check(to, ClothContact::Forbidden).map_err(PlanError::GoalInCollision)?;
    let mut previous = *to;
    for (leg, (q, cloth)) in approach.iter().enumerate() {
        checker.check_edge(&previous, q, *cloth).map_err(|collision| PlanError::ApproachBlocked { leg, collision })?;
        previous = *q;
    }
    let mut rng = SplitMix64::new(settings.seed);
    let params = RrtParams { step_rad: settings.rrt_step_rad, max_samples: settings.rrt_max_samples, deadline };
    let raw = rrt_connect(from, to, &checker, &params, &mut rng).map_err(PlanError::NoPath)?;
    let mut waypoints = shortcut(&raw, &checker, settings.shortcut_attempts, &mut rng);
    let mut edge_contacts = vec![ClothContact::Forbidden; waypoints.len() - 1];
    waypoints.extend(approach.iter().map(|(q, _)| *q));
    edge_contacts.extend(approach.iter().map(|(_, c)| *c));
    let (points, point_edges) = time_parameterize(&waypoints, settings.limit_fraction, settings.sample_period_s(), &TrajectoryCheck::default())
        .map_err(PlanError::Timing)?;
    Ok(MotionPlan {
        rrt_waypoints: raw.len(),
        duration_s: points.last().map_or(0.0, |p| p.time_from_start_s),
        usage: limit_usage(&points),
        points,
        point_edges,
        edge_contacts,
        waypoints,
        collision_checks: checker.checks(),
    })
}
