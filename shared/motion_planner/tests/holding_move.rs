//! The supervisor's holding-arm mover, event by event, on the benchmark scene.

use cell_config::CellConfig;
use cell_contract::{arm_faults, ArmId, ArmMode, ArmState, HoldingMoveState, HoldingPose};
use collision_world::{ClothContact, CollisionWorld};
use fr3_model::limits::DQ_MAX;
use motion_planner::benchmark_scene::{scene_world, Q_BEHIND_SHEET};
use motion_planner::holding_move::{STATE_MAX_AGE_NS, STATUS_RESEND_NS};
use motion_planner::trajectory_execution::TAKE_OVER_NS;
use motion_planner::{HoldingArmMover, MoverOutput};

fn config() -> CellConfig {
    cell_config::load_embedded_default().unwrap().config
}

fn mover(cfg: &CellConfig) -> HoldingArmMover {
    HoldingArmMover::new(cfg.planner.clone(), cfg.holding.clone())
}

fn world(cfg: &CellConfig, left: &[f64; 7]) -> CollisionWorld {
    let mut w = scene_world(cfg);
    w.set_arm_configuration(ArmId::Left, left);
    w.set_arm_configuration(ArmId::Right, &Q_BEHIND_SHEET);
    w
}

/// A state of the holding arm; stamped at 0, so ticks within `STATE_MAX_AGE_NS` of it are fresh.
fn left(q: [f64; 7], active: u64, completed: u64, faults: u32) -> ArmState {
    let mut s = ArmState::zeroed();
    s.q = q;
    s.trajectory_id = active;
    s.completed_trajectory_id = completed;
    s.fault_flags = faults;
    s.mode = if active != 0 { ArmMode::Tracking as u32 } else { ArmMode::Holding as u32 };
    s
}

/// `s` as published at `t`.
fn at(mut s: ArmState, t: u64) -> ArmState {
    s.header.stamp_monotonic_ns = t;
    s
}

/// (request, state, detail) of each status in `out`.
fn statuses(out: &[MoverOutput]) -> Vec<(u64, HoldingMoveState, String)> {
    out.iter()
        .filter_map(|o| match o {
            MoverOutput::Status { request_id, state, detail, .. } => Some((*request_id, *state, detail.clone())),
            _ => None,
        })
        .collect()
}

#[test]
fn a_request_is_planned_slowly_to_the_configured_pose_and_reported_until_reached() {
    let cfg = config();
    let mut m = mover(&cfg);
    let out = m.on_request(7, HoldingPose::Near, &world(&cfg, &cfg.holding.q_default), &left(cfg.holding.q_default, 0, 0, 0), 0);
    let MoverOutput::Trajectory { id, points } = &out[0] else { panic!("{out:?}") };
    assert_eq!(*id, 7);
    assert_eq!(points[0].q, cfg.holding.q_default);
    let end = points.last().unwrap();
    assert!(end.q.iter().zip(&cfg.holding.q_near).all(|(a, b)| (a - b).abs() < 1e-9), "{:?}", end.q);
    // Within holding_limit_fraction of the velocity limits.
    for p in points {
        for (v, max) in p.dq.iter().zip(&DQ_MAX) {
            assert!(v.abs() <= cfg.planner.holding_limit_fraction * max + 1e-9, "{v} > {} x {max}", cfg.planner.holding_limit_fraction);
        }
    }
    assert_eq!(statuses(&out), vec![(7, HoldingMoveState::Moving, String::new())]);
    assert!(m.is_moving());

    // The same request again (a restarted subscriber's history) plans nothing new.
    let again = m.on_request(7, HoldingPose::Near, &world(&cfg, &cfg.holding.q_default), &left(cfg.holding.q_default, 0, 0, 0), 1);
    assert_eq!(statuses(&again), vec![(7, HoldingMoveState::Moving, String::new())]);
    assert_eq!(again.len(), 1);
    // Another request while moving is refused, the move goes on.
    let busy = m.on_request(8, HoldingPose::Far, &world(&cfg, &cfg.holding.q_default), &left(cfg.holding.q_default, 7, 0, 0), 1);
    let s = statuses(&busy);
    assert_eq!((s[0].0, s[0].1), (8, HoldingMoveState::Failed));
    assert!(s[0].2.contains("still moving to q_near for request 7"), "{}", s[0].2);

    // Running: silent until the status is due again.
    let t = STATUS_RESEND_NS;
    assert!(m.on_tick(&at(left(cfg.holding.q_default, 7, 0, 0), t / 2), t / 2).is_empty());
    assert_eq!(statuses(&m.on_tick(&at(left(cfg.holding.q_default, 7, 0, 0), t + 1), t + 1)), vec![(7, HoldingMoveState::Moving, String::new())]);
    let done = m.on_tick(&at(left(cfg.holding.q_near, 0, 7, 0), 2 * t), 2 * t);
    assert_eq!(statuses(&done), vec![(7, HoldingMoveState::Reached, String::new())]);
    assert!(!m.is_moving());
    // Asked again after the end: the final word again, no second move.
    let after = m.on_request(7, HoldingPose::Near, &world(&cfg, &cfg.holding.q_near), &left(cfg.holding.q_near, 0, 7, 0), 3 * STATUS_RESEND_NS);
    assert_eq!(statuses(&after), vec![(7, HoldingMoveState::Reached, String::new())]);
    assert_eq!(after.len(), 1);
}

#[test]
fn faults_a_move_never_taken_and_a_stopped_move_fail_with_their_reason() {
    let cfg = config();
    let w = world(&cfg, &cfg.holding.q_default);
    let q = cfg.holding.q_default;

    let mut m = mover(&cfg);
    let out = m.on_request(1, HoldingPose::Far, &w, &left(q, 0, 0, arm_faults::TRACKING_ERROR), 0);
    let s = statuses(&out);
    assert_eq!(s[0].1, HoldingMoveState::Failed);
    assert!(s[0].2.contains("latched faults") && s[0].2.contains("tracking"), "{}", s[0].2);
    assert!(!m.is_moving());

    m.on_request(2, HoldingPose::Far, &w, &left(q, 0, 0, 0), 0);
    let s = statuses(&m.on_tick(&left(q, 2, 0, arm_faults::TRACKING_ERROR), 10));
    assert_eq!(s[0].1, HoldingMoveState::Failed);
    assert!(s[0].2.contains("faulted moving to q_far"), "{}", s[0].2);

    m.on_request(3, HoldingPose::Far, &w, &left(q, 0, 0, 0), 0);
    let fresh_at = |t: u64| at(left(q, 0, 0, 0), t);
    assert!(statuses(&m.on_tick(&fresh_at(TAKE_OVER_NS / 2), TAKE_OVER_NS / 2)).iter().all(|s| s.1 == HoldingMoveState::Moving));
    let s = statuses(&m.on_tick(&fresh_at(TAKE_OVER_NS + 1), TAKE_OVER_NS + 1));
    assert_eq!(s[0].1, HoldingMoveState::Failed);
    assert!(s[0].2.contains("did not start"), "{}", s[0].2);

    m.on_request(4, HoldingPose::Far, &w, &left(q, 0, 0, 0), 0);
    m.on_tick(&left(q, 4, 0, 0), 10);
    let mut stopped = left(q, 0, 0, 0);
    stopped.mode = ArmMode::Stopping as u32;
    let s = statuses(&m.on_tick(&stopped, 20));
    assert_eq!(s[0].1, HoldingMoveState::Failed);
    assert!(s[0].2.contains("stopped before reaching q_far (now stopping)"), "{}", s[0].2);

    // The torque loop falls silent mid-move.
    m.on_request(5, HoldingPose::Far, &w, &left(q, 0, 0, 0), 0);
    m.on_tick(&left(q, 5, 0, 0), 10);
    let s = statuses(&m.on_tick(&left(q, 5, 0, 0), STATE_MAX_AGE_NS + 1));
    assert_eq!(s[0].1, HoldingMoveState::Failed);
    assert!(s[0].2.contains("no state from the holding arm's torque loop"), "{}", s[0].2);
}

#[test]
fn an_arm_already_there_is_reached_at_once_and_an_unreachable_pose_fails() {
    let cfg = config();
    let mut m = mover(&cfg);
    let out = m.on_request(1, HoldingPose::Default, &world(&cfg, &cfg.holding.q_default), &left(cfg.holding.q_default, 0, 0, 0), 0);
    assert_eq!(out.len(), 1);
    assert_eq!(statuses(&out)[0].1, HoldingMoveState::Reached);

    // A configured pose in collision (into the table, found by the world's own
    // check): no plan.
    let w = world(&cfg, &cfg.holding.q_default);
    let blocked = (0..20)
        .map(|i| [0.0, 1.0 + 0.04 * i as f64, 0.0, -0.2, 0.0, 1.6, 0.785])
        .find(|q| w.check(ArmId::Left, q, ClothContact::Forbidden).is_err())
        .expect("some forward-pitched arm hits the table");
    let mut cfg_blocked = cfg.clone();
    cfg_blocked.holding.q_near = blocked;
    let mut m = mover(&cfg_blocked);
    let out = m.on_request(2, HoldingPose::Near, &w, &left(cfg.holding.q_default, 0, 0, 0), 0);
    let s = statuses(&out);
    assert_eq!(s[0].1, HoldingMoveState::Failed);
    assert!(s[0].2.contains("no motion of the holding arm to q_near"), "{}", s[0].2);
}
