//! The planner process's state machine, event by event, on the benchmark scene.

use cell_config::CellConfig;
use cell_contract::{arm_faults, ArmId, ArmState, GraspCandidates, MessageHeader};
use collision_world::CollisionWorld;
use motion_planner::benchmark_scene::{candidate, scene_world, sheet_grasp, standard_grasps, Q_BEHIND_SHEET};
use motion_planner::{GraspTask, HoldingStep, TaskOutput, TaskState};

fn config() -> CellConfig {
    cell_config::load_embedded_default().unwrap().config
}

fn world(cfg: &CellConfig, left: &[f64; 7]) -> CollisionWorld {
    let mut w = scene_world(cfg);
    w.set_arm_configuration(ArmId::Left, left);
    w.set_arm_configuration(ArmId::Right, &Q_BEHIND_SHEET);
    w
}

/// Candidates from frame `frame`, taken at `frame` seconds.
fn list(frame: u64, poses: &[nalgebra::Isometry3<f64>]) -> GraspCandidates {
    let mut c = GraspCandidates::new(MessageHeader::new(frame, 0), frame, frame * 1_000_000_000);
    for (i, p) in poses.iter().enumerate() {
        c.push(candidate(p, 1.0 - i as f64 * 0.1));
    }
    c
}

fn state(q: [f64; 7], completed: u64, faults: u32) -> ArmState {
    let mut s = ArmState::zeroed();
    s.q = q;
    s.completed_trajectory_id = completed;
    s.fault_flags = faults;
    s
}

fn trajectories(out: &[TaskOutput]) -> Vec<(ArmId, u64, usize)> {
    out.iter()
        .filter_map(|o| match o {
            TaskOutput::Trajectory { arm, id, points } => Some((*arm, *id, points.len())),
            _ => None,
        })
        .collect()
}

#[test]
fn a_feasible_candidate_is_executed_and_completion_finishes_the_task() {
    let cfg = config();
    let mut task = GraspTask::new(cfg.planner.clone(), &cfg.holding, 100);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(5, &[standard_grasps()[0]]));
    let t = trajectories(&out);
    assert_eq!(t.len(), 1);
    assert_eq!((t[0].0, t[0].1), (ArmId::Right, 100));
    assert_eq!(task.moving_arm(), Some(ArmId::Right));
    // Still running: nothing happens.
    assert!(task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, 0), 6_000_000_000).is_empty());
    let done = task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 100, 0), 7_000_000_000);
    assert_eq!(task.state(), &TaskState::Finished(Ok(0)));
    assert!(matches!(&done[0], TaskOutput::Report { warning: false, message } if message.contains("complete")));
    assert_eq!(task.moving_arm(), None);
    // A finished task ignores further candidates.
    assert!(task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(9, &[standard_grasps()[1]])).is_empty());
}

#[test]
fn infeasible_candidates_move_the_holding_arm_and_only_fresh_candidates_count() {
    let cfg = config();
    let mut task = GraspTask::new(cfg.planner.clone(), &cfg.holding, 1);
    let in_table = sheet_grasp(-0.1, 0.0, -std::f64::consts::FRAC_PI_2);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(5, &[in_table]));
    assert!(out.iter().any(|o| matches!(o, TaskOutput::Report { message, .. } if message.contains("candidate 0") && message.contains("table"))), "{out:?}");
    assert_eq!(trajectories(&out), vec![(ArmId::Left, 1, trajectories(&out)[0].2)]);
    assert_eq!(task.state(), &TaskState::MovingHoldingArm { step: HoldingStep::Near, id: 1 });
    // Candidates while the holding arm moves are ignored.
    assert!(task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(6, &[standard_grasps()[0]])).is_empty());
    task.on_arm_states(&state(cfg.holding.q_near, 1, 0), &state(Q_BEHIND_SHEET, 0, 0), 12_000_000_000);
    assert_eq!(task.state(), &TaskState::AwaitingCandidates { step: HoldingStep::Near, after_ns: Some(12_000_000_000) });
    // A list from a frame taken before the move completed is stale, however late it arrives.
    assert!(task.on_candidates(&world(&cfg, &cfg.holding.q_near), &list(12, &[in_table])).is_empty());
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_near), &list(13, &[in_table]));
    assert_eq!(trajectories(&out)[0].0, ArmId::Left);
    task.on_arm_states(&state(cfg.holding.q_far, 2, 0), &state(Q_BEHIND_SHEET, 0, 0), 20_000_000_000);
    task.on_candidates(&world(&cfg, &cfg.holding.q_far), &list(21, &[in_table]));
    match task.state() {
        TaskState::Finished(Err(e)) => assert!(e.contains("q_default, q_near or q_far"), "{e}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn nothing_in_reach_fails_at_once_and_a_fault_ends_the_attempt() {
    let cfg = config();
    let far = nalgebra::Isometry3::translation(0.0, 0.9, 0.3);
    let mut task = GraspTask::new(cfg.planner.clone(), &cfg.holding, 1);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(1, &[far]));
    assert!(trajectories(&out).is_empty());
    assert!(matches!(task.state(), TaskState::Finished(Err(e)) if e.contains("within reach")));

    let mut task = GraspTask::new(cfg.planner.clone(), &cfg.holding, 1);
    task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(1, &[standard_grasps()[0]]));
    let out = task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, arm_faults::TRACKING_ERROR), 0);
    assert!(matches!(&out[0], TaskOutput::Report { warning: true, .. }));
    assert!(matches!(task.state(), TaskState::Finished(Err(e)) if e.contains("tracking")), "{:?}", task.state());
}

#[test]
fn candidates_wait_while_an_arm_has_latched_faults() {
    let cfg = config();
    let mut task = GraspTask::new(cfg.planner.clone(), &cfg.holding, 1);
    task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, arm_faults::COMMAND_TIMEOUT), 0);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(1, &[standard_grasps()[0]]));
    assert!(trajectories(&out).is_empty());
    assert!(matches!(&out[0], TaskOutput::Report { warning: true, message } if message.contains("command_timeout")), "{out:?}");
    // Reported once, not for every list.
    assert!(task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(2, &[standard_grasps()[0]])).is_empty());
    // Cleared: the next list is planned.
    task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, 0), 0);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(3, &[standard_grasps()[0]]));
    assert_eq!(trajectories(&out).len(), 1);
}
