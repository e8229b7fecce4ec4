//! Algorithm 1's choice (SPEC §1): candidates in order of confidence; drop those out
//! of reach, those without an IK solution inside the joint limits (q7 swept, the
//! solution closest to a desired configuration taken), those whose grasp or
//! approach poses collide; plan to the first that is left.
//!
//! Grasp frames follow the contract (`cell_contract::GraspCandidate`): z is the
//! approach, x the closing direction. The Franka Hand closes along its TCP y axis,
//! so the hand is the grasp frame turned -pi/2 about z; the hand is symmetric, so
//! the grasp turned +pi/2 is the same grasp and is tried as well.

use std::time::{Duration, Instant};

use cell_config::PlannerConfig;
use cell_contract::{ArmId, GraspCandidate};
use collision_world::{ClothContact, Collision, CollisionWorld};
use fr3_model::{ik_sweep, Joints};
use nalgebra::{Isometry3, Matrix4, Translation3, UnitQuaternion, Vector3};

use cell_contract::transform_conversion::transform_to_isometry;
use crate::{plan_through, MotionPlan, PlanError};

/// What Algorithm 1 moves the arm to for one candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspGoal {
    /// The arm that grasps.
    pub arm: ArmId,
    /// The grasp TCP pose in the world, already moved `grasp_depth_m` deeper.
    pub world_from_tcp: Isometry3<f64>,
    pub q_grasp: Joints,
    /// (offset back along the grasp z, configuration), farthest first.
    pub approach: Vec<(f64, Joints)>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum CandidateRejection {
    NotFinite,
    OutOfReach { distance_m: f64, reach_m: f64 },
    /// No IK solution inside the FR3 joint limits for any q7 of the sweep.
    NoIk,
    NoApproachIk { offset_m: f64 },
    GraspInCollision(Collision),
    ApproachInCollision { offset_m: f64, collision: Collision },
    NoMotion(PlanError),
    /// The selection's time budget was spent before this candidate's turn.
    NotConsidered,
}

impl std::fmt::Display for CandidateRejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use CandidateRejection::*;
        match self {
            NotFinite => write!(f, "pose not finite"),
            OutOfReach { distance_m, reach_m } => {
                write!(f, "out of reach: {distance_m:.3} m from the arm base, more than {reach_m} m")
            }
            NoIk => write!(f, "no IK solution inside the joint limits"),
            NoApproachIk { offset_m } => write!(f, "no IK solution for the approach pose {offset_m} m back"),
            GraspInCollision(c) => write!(f, "grasp pose in collision: {c}"),
            ApproachInCollision { offset_m, collision } => write!(f, "approach pose {offset_m} m back in collision: {collision}"),
            NoMotion(e) => write!(f, "no motion: {e}"),
            NotConsidered => write!(f, "not considered: the selection's time budget was spent"),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct CandidateVerdict {
    /// Position in the candidate list.
    pub index: usize,
    pub confidence: f64,
    /// `Ok` for the chosen candidate.
    pub outcome: Result<(), CandidateRejection>,
}

#[derive(Debug, Clone)]
pub struct GraspSelection {
    /// Index, goal and motion of the chosen candidate.
    pub chosen: Option<(usize, GraspGoal, MotionPlan)>,
    /// One verdict per candidate considered (candidates after the chosen one are not).
    pub verdicts: Vec<CandidateVerdict>,
    /// How many candidates were within reach.
    pub in_reach: usize,
}

fn rotation_about_z(angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle))
}

fn along_z(offset: f64) -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, offset)
}

/// Every IK solution of the q7 sweep for the hand at `base_from_tcp` or its
/// symmetric twin, closest to `desired` first.
fn ik_by_distance(base_from_tcp: &Isometry3<f64>, settings: &PlannerConfig, q_actual: &Joints, desired: &Joints) -> Vec<Joints> {
    let mut found: Vec<(f64, Joints)> = Vec::new();
    for twin in [0.0, std::f64::consts::PI] {
        let pose: Matrix4<f64> = (base_from_tcp * rotation_about_z(twin)).to_homogeneous();
        ik_sweep(&pose, settings.q7_step_rad, q_actual, |q| {
            found.push(((0..7).map(|j| (q[j] - desired[j]).powi(2)).sum(), q));
        });
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    found.into_iter().map(|(_, q)| q).collect()
}

/// The solution closest to `desired` that `world` accepts for `arm`: the
/// paper takes the closest outright; going down the list instead keeps a grasp
/// whose closest solution happens to put the elbow into the cloth. `Err(None)`: no
/// IK solution at all; `Err(Some(c))`: every one collides, the closest with `c`.
pub fn closest_free_ik(
    world: &CollisionWorld,
    arm: ArmId,
    base_from_tcp: &Isometry3<f64>,
    settings: &PlannerConfig,
    q_actual: &Joints,
    desired: &Joints,
    cloth: ClothContact,
) -> Result<Joints, Option<Collision>> {
    let solutions = ik_by_distance(base_from_tcp, settings, q_actual, desired);
    let mut first_collision = None;
    for q in solutions {
        match world.check(arm, &q, cloth) {
            Ok(()) => return Ok(q),
            Err(c) => {
                first_collision.get_or_insert(c);
            }
        }
    }
    Err(first_collision)
}

/// Reach, IK and collision checks of one grasp (`world_from_grasp` in the contract's
/// convention) for the right arm at `q_actual`. `world` should carry the planner's
/// clearance margin in its padding ([`planning_world`]), so that what passes here
/// also passes the motion planner.
pub fn evaluate_candidate(
    world: &CollisionWorld,
    settings: &PlannerConfig,
    world_from_grasp: &Isometry3<f64>,
    q_actual: &Joints,
) -> Result<GraspGoal, CandidateRejection> {
    evaluate_grasp(world, settings, ArmId::Right, &settings.q_desired, world_from_grasp, q_actual)
}

/// [`evaluate_candidate`] for either arm, with the IK solution closest to `desired`
/// (steps i-ii grasp with both arms: the left arm's posture is its own).
pub fn evaluate_grasp(
    world: &CollisionWorld,
    settings: &PlannerConfig,
    arm: ArmId,
    desired: &Joints,
    world_from_grasp: &Isometry3<f64>,
    q_actual: &Joints,
) -> Result<GraspGoal, CandidateRejection> {
    let world_from_tcp = world_from_grasp * rotation_about_z(-std::f64::consts::FRAC_PI_2) * along_z(settings.grasp_depth_m);
    if !world_from_tcp.translation.vector.iter().all(|v| v.is_finite()) {
        return Err(CandidateRejection::NotFinite);
    }
    let base = world.base(arm);
    let base_from_tcp = base.inverse() * world_from_tcp;
    let distance_m = base_from_tcp.translation.vector.norm();
    if distance_m > settings.reach_m {
        return Err(CandidateRejection::OutOfReach { distance_m, reach_m: settings.reach_m });
    }
    let q_grasp = closest_free_ik(world, arm, &base_from_tcp, settings, q_actual, desired, ClothContact::HandAllowed)
        .map_err(|c| c.map_or(CandidateRejection::NoIk, CandidateRejection::GraspInCollision))?;
    let mut approach = Vec::with_capacity(settings.approach_offsets_m.len());
    // Nearest first, each closest to the one before: the arm slides in without
    // changing its posture.
    let mut previous = q_grasp;
    for &offset_m in settings.approach_offsets_m.iter() {
        let pose = base_from_tcp * along_z(-offset_m);
        let cloth = if offset_m < settings.hand_in_cloth_m { ClothContact::HandAllowed } else { ClothContact::Forbidden };
        let q = closest_free_ik(world, arm, &pose, settings, q_actual, &previous, cloth).map_err(|c| match c {
            None => CandidateRejection::NoApproachIk { offset_m },
            Some(collision) => CandidateRejection::ApproachInCollision { offset_m, collision },
        })?;
        approach.push((offset_m, q));
        previous = q;
    }
    approach.reverse();
    Ok(GraspGoal { arm, world_from_tcp, q_grasp, approach })
}

/// The motion to a grasp goal: RRT-Connect to the farthest approach pose, then
/// straight in: to the nearest approach pose the whole arm must keep clear of the
/// cloth from, then to the grasp with the hand allowed in the cloth. The approach
/// poses between were checked by [`evaluate_candidate`]; the motion does not stop
/// at them.
pub fn plan_grasp(
    world: &CollisionWorld,
    settings: &PlannerConfig,
    goal: &GraspGoal,
    q_actual: &Joints,
    deadline: Option<Instant>,
) -> Result<MotionPlan, PlanError> {
    let Some(((_, first), rest)) = goal.approach.split_first() else {
        return plan_through(world, goal.arm, q_actual, &goal.q_grasp, &[], settings, deadline);
    };
    let mut legs: Vec<(Joints, ClothContact)> = Vec::new();
    if let Some((_, q)) = rest.iter().rev().find(|(offset, _)| *offset >= settings.hand_in_cloth_m) {
        legs.push((*q, ClothContact::Forbidden));
    }
    legs.push((goal.q_grasp, ClothContact::HandAllowed));
    plan_through(world, goal.arm, q_actual, first, &legs, settings, deadline)
}

/// `world` with the planner's clearance margin added to the padding: the world the
/// motion planner checks in.
pub fn planning_world(world: &CollisionWorld, settings: &PlannerConfig) -> CollisionWorld {
    world.with_padding(world.padding_m() + settings.clearance_margin_m)
}

/// Algorithm 1's selection over `candidates` (sorted by descending confidence) for
/// the right arm at `q_actual`, in `world` (holding arm and cloth as they are now).
pub fn select_grasp(world: &CollisionWorld, settings: &PlannerConfig, candidates: &[GraspCandidate], q_actual: &Joints) -> GraspSelection {
    let mut verdicts = Vec::with_capacity(candidates.len());
    let mut in_reach = 0;
    let checked = planning_world(world, settings);
    let deadline = Instant::now() + Duration::from_millis(settings.selection_budget_ms);
    for (index, c) in candidates.iter().enumerate() {
        let pose = transform_to_isometry(&c.world_from_grasp.column_major);
        let outcome = if Instant::now() >= deadline {
            Err(CandidateRejection::NotConsidered)
        } else {
            evaluate_candidate(&checked, settings, &pose, q_actual).and_then(|goal| {
                plan_grasp(world, settings, &goal, q_actual, Some(deadline)).map(|plan| (goal, plan)).map_err(CandidateRejection::NoMotion)
            })
        };
        if !matches!(outcome, Err(CandidateRejection::OutOfReach { .. } | CandidateRejection::NotFinite | CandidateRejection::NotConsidered)) {
            in_reach += 1;
        }
        match outcome {
            Ok((goal, plan)) => {
                verdicts.push(CandidateVerdict { index, confidence: c.confidence, outcome: Ok(()) });
                return GraspSelection { chosen: Some((index, goal, plan)), verdicts, in_reach };
            }
            Err(reason) => verdicts.push(CandidateVerdict { index, confidence: c.confidence, outcome: Err(reason) }),
        }
    }
    GraspSelection { chosen: None, verdicts, in_reach }
}
