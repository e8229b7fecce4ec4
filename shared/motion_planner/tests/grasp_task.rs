//! The planner process's state machine, event by event, on the benchmark scene.

use cell_config::CellConfig;
use cell_contract::{arm_faults, commander_flags, ArmId, ArmState, GraspCandidates, HoldingMoveState, HoldingMoveStatus, HoldingPose, MessageHeader};
use collision_world::CollisionWorld;
use motion_planner::benchmark_scene::{candidate, scene_world, sheet_grasp, standard_grasps, Q_BEHIND_SHEET};
use motion_planner::{GraspTask, TaskOutput, TaskState};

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

/// A state whose torque loop hears the supervisor.
fn state(q: [f64; 7], completed: u64, faults: u32) -> ArmState {
    let mut s = ArmState::zeroed();
    s.commanders = commander_flags::SUPERVISOR;
    s.q = q;
    s.completed_trajectory_id = completed;
    s.fault_flags = faults;
    s
}

/// A task that has seen both arms, their torque loops hearing the supervisor.
fn ready_task(cfg: &CellConfig, first_id: u64) -> GraspTask {
    let mut task = GraspTask::new(cfg.planner.clone(), &cfg.holding, first_id);
    task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, 0), 0);
    task
}

/// (id, points) of each grasping-arm trajectory in `out`.
fn trajectories(out: &[TaskOutput]) -> Vec<(u64, usize)> {
    out.iter()
        .filter_map(|o| match o {
            TaskOutput::Trajectory { id, points } => Some((*id, points.len())),
            _ => None,
        })
        .collect()
}

/// (request, pose) of each holding-arm request in `out`.
fn holding_requests(out: &[TaskOutput]) -> Vec<(u64, HoldingPose)> {
    out.iter()
        .filter_map(|o| match o {
            TaskOutput::HoldingMove { request_id, pose } => Some((*request_id, *pose)),
            _ => None,
        })
        .collect()
}

fn holding_status(request_id: u64, pose: HoldingPose, state: HoldingMoveState, detail: &str) -> HoldingMoveStatus {
    HoldingMoveStatus::new(MessageHeader::new(1, 0), request_id, pose, state, 4.0, detail)
}

const S: u64 = 1_000_000_000;

#[test]
fn a_feasible_candidate_is_executed_and_completion_finishes_the_task() {
    let cfg = config();
    let mut task = ready_task(&cfg, 100);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(5, &[standard_grasps()[0]]), 5 * S);
    let t = trajectories(&out);
    assert_eq!(t.len(), 1);
    assert_eq!(t[0].0, 100);
    assert!(task.executing_grasp());
    // Still running: nothing happens.
    assert!(task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, 0), 6_000_000_000).is_empty());
    let done = task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 100, 0), 7_000_000_000);
    assert_eq!(task.state(), &TaskState::Finished(Ok(0)));
    assert!(matches!(&done[0], TaskOutput::Report { warning: false, message } if message.contains("complete")));
    assert!(!task.executing_grasp());
    // A finished task ignores further candidates.
    assert!(task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(9, &[standard_grasps()[1]]), 9 * S).is_empty());
}

#[test]
fn infeasible_candidates_ask_the_supervisor_to_move_the_holding_arm_and_only_fresh_candidates_count() {
    let cfg = config();
    let mut task = ready_task(&cfg, 1);
    let in_table = sheet_grasp(-0.1, 0.0, -std::f64::consts::FRAC_PI_2);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(5, &[in_table]), 5 * S);
    assert!(out.iter().any(|o| matches!(o, TaskOutput::Dropped { step: HoldingPose::Default, index: 0, reason, .. } if reason.contains("table"))), "{out:?}");
    assert!(trajectories(&out).is_empty(), "the planner never moves the holding arm itself");
    assert_eq!(holding_requests(&out), vec![(1, HoldingPose::Near)]);
    assert_eq!(task.state(), &TaskState::MovingHoldingArm { step: HoldingPose::Near, request_id: 1, heard_ns: 5 * S });
    // Candidates while the holding arm moves are ignored.
    assert!(task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(6, &[standard_grasps()[0]]), 6 * S).is_empty());
    // A status of another request (an earlier planner's) changes nothing.
    assert!(task.on_holding_status(&holding_status(99, HoldingPose::Near, HoldingMoveState::Reached, ""), 7 * S).is_empty());
    task.on_holding_status(&holding_status(1, HoldingPose::Near, HoldingMoveState::Moving, ""), 8 * S);
    assert_eq!(task.state(), &TaskState::MovingHoldingArm { step: HoldingPose::Near, request_id: 1, heard_ns: 8 * S });
    task.on_holding_status(&holding_status(1, HoldingPose::Near, HoldingMoveState::Reached, ""), 12 * S);
    assert_eq!(task.state(), &TaskState::AwaitingCandidates { step: HoldingPose::Near, after_ns: Some(12 * S) });
    // A list from a frame taken before the move completed is stale, however late it arrives.
    assert!(task.on_candidates(&world(&cfg, &cfg.holding.q_near), &list(12, &[in_table]), 13 * S).is_empty());
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_near), &list(13, &[in_table]), 13 * S);
    assert_eq!(holding_requests(&out), vec![(2, HoldingPose::Far)]);
    task.on_holding_status(&holding_status(2, HoldingPose::Far, HoldingMoveState::Reached, ""), 20 * S);
    task.on_candidates(&world(&cfg, &cfg.holding.q_far), &list(21, &[in_table]), 21 * S);
    match task.state() {
        TaskState::Finished(Err(e)) => assert!(e.contains("q_default, q_near or q_far"), "{e}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_failed_or_unanswered_holding_move_ends_the_attempt() {
    let cfg = config();
    let in_table = sheet_grasp(-0.1, 0.0, -std::f64::consts::FRAC_PI_2);
    let mut task = ready_task(&cfg, 1);
    task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(5, &[in_table]), 5 * S);
    let out = task.on_holding_status(&holding_status(1, HoldingPose::Near, HoldingMoveState::Failed, "the holding arm faulted moving to q_near: tracking_error"), 6 * S);
    assert!(matches!(&out[0], TaskOutput::Report { warning: true, .. }));
    assert!(matches!(task.state(), TaskState::Finished(Err(e)) if e.contains("could not move the holding arm to q_near") && e.contains("tracking_error")), "{:?}", task.state());

    let mut task = ready_task(&cfg, 1);
    task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(5, &[in_table]), 5 * S);
    let timeout = cfg.planner.holding_status_timeout_ns();
    let states = (state(cfg.holding.q_default, 0, 0), state(Q_BEHIND_SHEET, 0, 0));
    assert!(task.on_arm_states(&states.0, &states.1, 5 * S + timeout).is_empty());
    task.on_arm_states(&states.0, &states.1, 5 * S + timeout + 1);
    assert!(matches!(task.state(), TaskState::Finished(Err(e)) if e.contains("no word from the supervisor") && e.contains("q_near")), "{:?}", task.state());
}

#[test]
fn nothing_in_reach_fails_at_once_and_a_fault_ends_the_attempt() {
    let cfg = config();
    let far = nalgebra::Isometry3::translation(0.0, 0.9, 0.3);
    let mut task = ready_task(&cfg, 1);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(1, &[far]), S);
    assert!(trajectories(&out).is_empty());
    assert!(matches!(task.state(), TaskState::Finished(Err(e)) if e.contains("within reach")));

    let mut task = ready_task(&cfg, 1);
    task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(1, &[standard_grasps()[0]]), S);
    let out = task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, arm_faults::TRACKING_ERROR), 0);
    assert!(matches!(&out[0], TaskOutput::Report { warning: true, .. }));
    assert!(matches!(task.state(), TaskState::Finished(Err(e)) if e.contains("tracking")), "{:?}", task.state());
}

#[test]
fn candidates_wait_while_an_arm_has_latched_faults() {
    let cfg = config();
    let mut task = ready_task(&cfg, 1);
    task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, arm_faults::COMMAND_TIMEOUT), 0);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(1, &[standard_grasps()[0]]), S);
    assert!(trajectories(&out).is_empty());
    assert!(matches!(&out[0], TaskOutput::Report { warning: true, message } if message.contains("command_timeout")), "{out:?}");
    // Reported once, not for every list.
    assert!(task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(2, &[standard_grasps()[0]]), 2 * S).is_empty());
    // Cleared: the next list is planned.
    task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, 0), 0);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(3, &[standard_grasps()[0]]), 3 * S);
    assert_eq!(trajectories(&out).len(), 1);
}


#[test]
fn candidates_wait_until_the_grasping_arm_hears_the_supervisor() {
    // A cell still starting: the torque loop would reject a trajectory without the
    // supervisor's keepalives, and the task would wait for it forever.
    let cfg = config();
    let mut task = GraspTask::new(cfg.planner.clone(), &cfg.holding, 1);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(1, &[standard_grasps()[0]]), S);
    assert!(trajectories(&out).is_empty());
    assert!(matches!(&out[0], TaskOutput::Report { warning: true, message } if message.contains("supervisor's keepalives")), "{out:?}");
    let mut silent = state(Q_BEHIND_SHEET, 0, 0);
    silent.commanders = 0;
    task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &silent, S);
    assert!(task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(2, &[standard_grasps()[0]]), 2 * S).is_empty(), "reported once");
    task.on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, 0), 3 * S);
    let out = task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(3, &[standard_grasps()[0]]), 3 * S);
    assert_eq!(trajectories(&out).len(), 1);
}


#[test]
fn a_grasp_the_torque_loop_never_starts_or_stops_early_ends_the_attempt() {
    use motion_planner::trajectory_execution::TAKE_OVER_NS;
    let cfg = config();
    let left = state(cfg.holding.q_default, 0, 0);
    // Rejected: never reported as the active trajectory.
    let mut task = ready_task(&cfg, 100);
    task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(5, &[standard_grasps()[0]]), 5 * S);
    assert!(task.on_arm_states(&left, &state(Q_BEHIND_SHEET, 0, 0), 5 * S + TAKE_OVER_NS).is_empty());
    task.on_arm_states(&left, &state(Q_BEHIND_SHEET, 0, 0), 5 * S + TAKE_OVER_NS + 1);
    assert!(matches!(task.state(), TaskState::Finished(Err(e)) if e.contains("did not start the grasp")), "{:?}", task.state());
    // Taken, then gone without completing (an operator's stop).
    let mut task = ready_task(&cfg, 100);
    task.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(5, &[standard_grasps()[0]]), 5 * S);
    let mut running = state(Q_BEHIND_SHEET, 0, 0);
    running.trajectory_id = 100;
    task.on_arm_states(&left, &running, 6 * S);
    assert!(task.executing_grasp());
    let mut stopping = state(Q_BEHIND_SHEET, 0, 0);
    stopping.mode = cell_contract::ArmMode::Stopping as u32;
    task.on_arm_states(&left, &stopping, 7 * S);
    assert!(matches!(task.state(), TaskState::Finished(Err(e)) if e.contains("stopped before the end of the grasp (now stopping)")), "{:?}", task.state());
}

#[test]
fn a_trial_attempt_reports_the_chosen_ik_solution_the_motion_and_the_drops() {
    let cfg = config();
    // Requested at 4.5 s: the list of frame 4 (taken at 4 s) is from before the step.
    let mut attempt = motion_planner::TrialAttempt::new(4, cfg.planner.clone(), &cfg.holding, 300, 4 * S + S / 2);
    attempt.task().on_arm_states(&state(cfg.holding.q_default, 0, 0), &state(Q_BEHIND_SHEET, 0, 0), 0);
    assert!(attempt.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(4, &[standard_grasps()[0]]), 5 * S).is_empty(), "a frame from before the request");
    assert!(attempt.chosen().is_none() && matches!(attempt.state(), TaskState::AwaitingCandidates { .. }));
    let in_table = sheet_grasp(-0.1, 0.0, -std::f64::consts::FRAC_PI_2);
    let out = attempt.on_candidates(&world(&cfg, &cfg.holding.q_default), &list(5, &[in_table, standard_grasps()[0]]), 5 * S);
    let last = out
        .iter()
        .find_map(|o| match o {
            TaskOutput::Trajectory { points, .. } => points.last().copied(),
            _ => None,
        })
        .expect("the second candidate is executed");
    let status = attempt.status(MessageHeader::new(1, 0));
    status.validate().unwrap();
    assert_eq!((status.candidate_rank, status.trajectory_id), (1, 300));
    assert_eq!(status.q_grasp, last.q);
    assert!((status.trajectory_duration_s - last.time_from_start_s).abs() < 1e-12 && status.trajectory_duration_s > 0.0);
    assert!(status.trajectory_points > 2);
    assert_eq!((status.candidates_judged, status.candidates_dropped), (2, 1));
    assert!(status.drop_reasons.as_str().starts_with("q_default #0: ") && status.drop_reasons.as_str().contains("table"), "{:?}", status.drop_reasons);
}
