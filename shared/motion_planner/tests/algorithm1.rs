//! Algorithm 1 (SPEC §1) end to end on the benchmark scene, with the detection and
//! the holding-arm moves as recorded callbacks.

use cell_config::CellConfig;
use cell_contract::{ArmId, GraspCandidate, HoldingPose};
use motion_planner::benchmark_scene::{candidate, scene_world, sheet_grasp, standard_grasps, Q_BEHIND_SHEET};
use motion_planner::holding_sequence::run_algorithm1;
use motion_planner::{CandidateRejection, GraspFailure};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

fn config() -> CellConfig {
    cell_config::load_embedded_default().unwrap().config
}

/// A grasp far outside the right arm's reach (next to the left arm's base).
fn out_of_reach() -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(0.0, 0.9, 0.3), UnitQuaternion::identity())
}

/// In reach, but the hand would be inside the table.
fn in_the_table() -> Isometry3<f64> {
    sheet_grasp(-0.1, 0.0, -std::f64::consts::FRAC_PI_2)
}

struct Run {
    attempt: motion_planner::GraspAttempt,
    moves: Vec<HoldingPose>,
}

fn run(candidates: Vec<GraspCandidate>) -> Run {
    let cfg = config();
    let settings = cfg.planner.clone();
    let mut moves = Vec::new();
    let attempt = run_algorithm1(
        scene_world(&cfg),
        &settings,
        &cfg.holding,
        &Q_BEHIND_SHEET,
        |_, _| candidates.clone(),
        |step, q, mut world| {
            moves.push(step);
            world.set_arm_configuration(ArmId::Left, q);
            Ok(world)
        },
    );
    Run { attempt, moves }
}

#[test]
fn the_first_candidate_is_taken_when_feasible() {
    let grasps = standard_grasps();
    let r = run(vec![candidate(&grasps[0], 0.9), candidate(&grasps[1], 0.8)]);
    let (index, plan) = r.attempt.result.unwrap();
    assert_eq!(index, 0);
    assert!(r.moves.is_empty());
    assert_eq!(r.attempt.steps.len(), 1);
    assert_eq!(r.attempt.steps[0].1.verdicts.len(), 1, "the second candidate is never needed");
    assert!(plan.duration_s > 0.0);
}

#[test]
fn an_infeasible_first_candidate_is_dropped_with_its_reason_and_the_second_taken() {
    let grasps = standard_grasps();
    let r = run(vec![candidate(&in_the_table(), 0.95), candidate(&out_of_reach(), 0.9), candidate(&grasps[2], 0.5)]);
    assert_eq!(r.attempt.result.as_ref().unwrap().0, 2);
    let verdicts = &r.attempt.steps[0].1.verdicts;
    match &verdicts[0].outcome {
        Err(CandidateRejection::GraspInCollision(c)) => assert!(c.to_string().contains("table"), "{c}"),
        other => panic!("{other:?}"),
    }
    assert!(matches!(verdicts[1].outcome, Err(CandidateRejection::OutOfReach { .. })), "{:?}", verdicts[1]);
    assert_eq!(verdicts[2].outcome, Ok(()));
}

#[test]
fn nothing_feasible_tries_q_near_then_q_far_then_fails() {
    let r = run(vec![candidate(&in_the_table(), 0.9)]);
    assert_eq!(r.attempt.result.unwrap_err(), GraspFailure::NoFeasibleCandidate);
    assert_eq!(r.moves, vec![HoldingPose::Near, HoldingPose::Far]);
    let visited: Vec<HoldingPose> = r.attempt.steps.iter().map(|(s, _)| *s).collect();
    assert_eq!(visited, vec![HoldingPose::Default, HoldingPose::Near, HoldingPose::Far]);
}

#[test]
fn nothing_within_reach_fails_at_once() {
    let r = run(vec![candidate(&out_of_reach(), 0.9)]);
    assert_eq!(r.attempt.result.unwrap_err(), GraspFailure::NothingInReach);
    assert!(r.moves.is_empty());
    assert_eq!(r.attempt.steps.len(), 1);
    // No candidates at all is the same: nothing within reach.
    let r = run(Vec::new());
    assert_eq!(r.attempt.result.unwrap_err(), GraspFailure::NothingInReach);
}

#[test]
fn fresh_candidates_after_moving_the_holding_arm_are_used() {
    let cfg = config();
    let settings = cfg.planner.clone();
    let grasps = standard_grasps();
    let attempt = run_algorithm1(
        scene_world(&cfg),
        &settings,
        &cfg.holding,
        &Q_BEHIND_SHEET,
        |step, world| {
            // The detector sees the world with the holding arm where it was moved.
            assert_eq!(world.arm_configuration(ArmId::Left), &match step {
                HoldingPose::Default => cfg.holding.q_default,
                HoldingPose::Near => cfg.holding.q_near,
                HoldingPose::Far => cfg.holding.q_far,
            });
            match step {
                HoldingPose::Default => vec![candidate(&in_the_table(), 0.9)],
                _ => vec![candidate(&grasps[0], 0.7)],
            }
        },
        |_, q, mut world| {
            world.set_arm_configuration(ArmId::Left, q);
            Ok(world)
        },
    );
    assert_eq!(attempt.result.unwrap().0, 0);
    assert_eq!(attempt.steps.iter().map(|(s, _)| *s).collect::<Vec<_>>(), vec![HoldingPose::Default, HoldingPose::Near]);
}

#[test]
fn a_spent_time_budget_ends_the_search_and_drops_the_rest_as_not_considered() {
    let cfg = config();
    // Millimetre steps and a million samples: unbounded, the first search would run
    // for seconds.
    let settings = cell_config::PlannerConfig { rrt_step_rad: 0.001, rrt_max_samples: 1_000_000, selection_budget_ms: 20, ..cfg.planner.clone() };
    let grasps = standard_grasps();
    let list: Vec<_> = grasps.iter().take(4).enumerate().map(|(i, g)| candidate(g, 0.9 - 0.1 * i as f64)).collect();
    let selection = motion_planner::select_grasp(&scene_world(&cfg), &settings, &list, &Q_BEHIND_SHEET);
    assert!(selection.chosen.is_none());
    match &selection.verdicts[0].outcome {
        Err(CandidateRejection::NoMotion(motion_planner::PlanError::NoPath(e))) => assert!(e.to_string().contains("ran out of time"), "{e}"),
        other => panic!("{other:?}"),
    }
    assert!(selection.verdicts[1..].iter().all(|v| v.outcome == Err(CandidateRejection::NotConsidered)), "{:?}", selection.verdicts);
    // Candidates not considered do not count as in reach.
    assert_eq!(selection.in_reach, 1);
}
