//! The trial's steps on plain data: the happy path with every action it asks for,
//! and each way it fails (planner failure, timeout, fault) with the safe ending.

use cell_contract::{commander_flags, ArmId, ArmMode, ArmState, GraspAttemptState, GraspAttemptStatus, HoldingPose, MessageHeader};
use nalgebra::Point3;
use trial_sequencer::{Action, FrameSeen, Located, MotionReport, Observations, StepTimeouts, Trial, TrialState};

const MS: u64 = 1_000_000;
const TIMEOUTS: StepTimeouts =
    StepTimeouts { setup_ms: 5_000, pick_ms: 20_000, regrasp_ms: 30_000, grasp_ms: 20_000, close_gripper_ms: 2_000, stretch_ms: 10_000, capture_ms: 2_000 };

/// The shipped cell, with steps i-ii off: the cloth starts held by the left arm
/// (`tests/steps_i_ii.rs` runs them).
fn config() -> cell_config::CellConfig {
    let mut cfg = cell_config::load_embedded_default().unwrap().config;
    cfg.trial.pick.enabled = false;
    cfg
}

/// A state of `arm` at `now` with its TCP at `tcp_world`, holding, heard by the supervisor.
fn state(cfg: &cell_config::CellConfig, arm: ArmId, tcp_world: Point3<f64>, now: u64) -> ArmState {
    let mut s = ArmState::zeroed();
    s.header = MessageHeader::new(0, now);
    s.mode = ArmMode::Holding as u32;
    s.commanders = commander_flags::SUPERVISOR;
    if arm == ArmId::Left {
        s.q = cfg.holding.q_default;
        s.gripper_grasped = 1;
    }
    let base = cfg.arms.by_name(arm.name()).unwrap().base.to_isometry();
    let in_base = base.inverse() * tcp_world;
    s.base_from_tcp.column_major = nalgebra::Isometry3::translation(in_base.x, in_base.y, in_base.z).to_homogeneous().as_slice().try_into().unwrap();
    s
}

struct Rig {
    cfg: cell_config::CellConfig,
    arms: [ArmState; 2],
    grasp: Option<GraspAttemptStatus>,
    frame: Option<FrameSeen>,
    now: u64,
}

impl Rig {
    fn new() -> Rig {
        let cfg = config();
        let now = 1_000 * MS;
        let arms = [state(&cfg, ArmId::Left, Point3::new(0.0, 0.1, 0.9), now), state(&cfg, ArmId::Right, Point3::new(0.0, -0.2, 0.9), now)];
        Rig { cfg, arms, grasp: None, frame: None, now }
    }

    fn tick(&mut self, trial: &mut Trial, dt_ms: u64) -> Vec<Action> {
        self.tick_all(trial, dt_ms).into_iter().filter(|a| !matches!(a, Action::Record(_))).collect()
    }

    /// The records of one tick.
    fn records(&mut self, trial: &mut Trial, dt_ms: u64) -> Vec<serde_json::Value> {
        self.tick_all(trial, dt_ms).into_iter().filter_map(|a| if let Action::Record(r) = a { Some(r) } else { None }).collect()
    }

    fn tick_all(&mut self, trial: &mut Trial, dt_ms: u64) -> Vec<Action> {
        self.now += dt_ms * MS;
        for a in &mut self.arms {
            a.header = MessageHeader::new(0, self.now);
        }
        let o = Observations {
            now_ns: self.now,
            arms: [Some(&self.arms[0]), Some(&self.arms[1])],
            grasp: self.grasp.as_ref(),
            frame: self.frame.as_ref(),
            located: None::<&Located>,
            motion: None::<&MotionReport>,
        };
        trial.tick(&o)
    }

    /// A trial 1 past its setup, the planner's grasp done and the gripper told to close.
    fn closing(&mut self) -> Trial {
        let mut trial = Trial::new(1, &self.cfg, TIMEOUTS, self.now);
        self.tick(&mut trial, 10);
        self.planner(1, GraspAttemptState::Succeeded, "");
        self.tick(&mut trial, 10);
        self.tick(&mut trial, 10);
        trial
    }

    fn planner(&mut self, trial_id: u64, state: GraspAttemptState, detail: &str) {
        let mut s = GraspAttemptStatus::new(MessageHeader::new(1, self.now), trial_id, state, detail);
        s.holding_pose = HoldingPose::Default as u32;
        s.confidence = 0.93;
        self.grasp = Some(s);
    }
}

#[test]
fn a_trial_runs_every_step_and_reports_them() {
    let mut rig = Rig::new();
    let mut trial = Trial::new(7, &rig.cfg, TIMEOUTS, rig.now);
    assert_eq!(rig.tick(&mut trial, 10), [Action::StartGrasp { trial_id: 7 }]);
    // Another trial's status is not this one's.
    rig.planner(6, GraspAttemptState::Succeeded, "grasp motion completed");
    assert!(rig.tick(&mut trial, 10).is_empty());
    rig.planner(7, GraspAttemptState::Running, "executing the grasp");
    assert!(rig.tick(&mut trial, 10).is_empty());
    rig.planner(7, GraspAttemptState::Succeeded, "grasp motion completed");
    assert!(rig.tick(&mut trial, 10).is_empty());
    assert_eq!(rig.tick(&mut trial, 10), [Action::Gripper { arm: ArmId::Right, close: true }]);
    rig.arms[1].gripper_grasped = 1;
    assert!(rig.tick(&mut trial, 10).is_empty());
    // The stretch: both arms away from each other along the line between the TCPs,
    // each half of what is left to the 0.9 m limit (they start 0.3 m apart).
    let actions = rig.tick(&mut trial, 10);
    let Some(Action::Stretch { params }) = actions.iter().find(|a| matches!(a, Action::Stretch { .. })) else { panic!("{actions:?}") };
    assert!(actions.contains(&Action::Keepalive));
    for p in params {
        assert!((p.max_travel_m - 0.3).abs() < 1e-9, "{p:?}");
        assert!((p.direction_base.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-9);
    }
    for a in &mut rig.arms {
        a.mode = ArmMode::Stretching as u32;
    }
    assert_eq!(rig.tick(&mut trial, 60), [Action::Keepalive], "keepalives while the arms stretch");
    for a in &mut rig.arms {
        a.mode = ArmMode::Holding as u32;
    }
    rig.tick(&mut trial, 10);
    assert!(!trial.is_done(), "the result frame is still to come");
    rig.frame = Some(FrameSeen { sequence: 41, stamp_monotonic_ns: rig.now - 5 * MS, source: "sample_000003".into() });
    rig.tick(&mut trial, 10);
    assert!(!trial.is_done(), "a frame from before the stretch's end is no result");
    rig.frame = Some(FrameSeen { sequence: 42, stamp_monotonic_ns: rig.now + MS, source: "sample_000004".into() });
    rig.tick(&mut trial, 10);
    assert_eq!(trial.state(), &TrialState::Succeeded);
    let names: Vec<_> = trial.steps().iter().map(|s| (s.step, s.ok)).collect();
    assert_eq!(names, [("setup", true), ("grasp", true), ("close_gripper", true), ("stretch", true), ("capture", true)]);
    let report = trial.report(rig.now);
    assert_eq!(report["outcome"], "succeeded");
    assert_eq!(report["details"]["result_frame"]["frame_sequence"], 42);
    assert_eq!(report["details"]["grasp"]["holding_pose"], "q_default");
    assert!(report["timing_ms"]["total"].as_f64().unwrap() > 0.0);
}

#[test]
fn the_record_keeps_the_selection_the_ik_solution_arm_excerpts_and_stretch_forces() {
    let mut rig = Rig::new();
    let mut trial = Trial::new(3, &rig.cfg, TIMEOUTS, rig.now);
    let setup = rig.records(&mut trial, 10);
    let end = setup.iter().find(|r| r["event"] == "step_end").unwrap();
    assert_eq!(end["arms"]["left"]["q"].as_array().unwrap().len(), 7, "{end}");
    assert_eq!(end["arms"]["right"]["mode"], "holding");
    rig.planner(3, GraspAttemptState::Succeeded, "grasp motion completed");
    let status = rig.grasp.as_mut().unwrap();
    status.q_grasp = [0.1, -0.2, 0.3, -2.0, 0.1, 1.9, 0.7];
    (status.trajectory_duration_s, status.trajectory_points) = (4.25, 425);
    (status.candidates_judged, status.candidates_dropped) = (5, 2);
    status.drop_reasons = cell_contract::FixedString::new("q_default #0: no IK solution; q_default #1: link5 in collision with the cloth");
    let chosen = rig.records(&mut trial, 10);
    let grasp = &chosen.iter().find(|r| r["event"] == "grasp_chosen").unwrap()["grasp"];
    assert_eq!(grasp["ik_solution_q"][3], -2.0);
    assert_eq!(grasp["trajectory"]["points"], 425);
    assert_eq!(grasp["selection"]["candidates_dropped"], 2);
    assert!(grasp["selection"]["drop_reasons"].as_str().unwrap().contains("#1: link5 in collision"));
    rig.tick(&mut trial, 10);
    rig.arms[1].gripper_grasped = 1;
    rig.tick(&mut trial, 10);
    rig.tick(&mut trial, 10);
    for a in &mut rig.arms {
        a.mode = ArmMode::Stretching as u32;
        a.force_tcp_n = [3.0, 4.0, 0.0];
    }
    let mut samples = Vec::new();
    for _ in 0..30 {
        samples.extend(rig.records(&mut trial, 10).into_iter().filter(|r| r["event"] == "stretch_sample"));
    }
    // 300 ms of stretching, a sample every 100 ms.
    assert!((3..=4).contains(&samples.len()), "{samples:?}");
    assert_eq!(samples[0]["force_n"][0], 5.0);
    assert!(samples[0]["distance_m"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_planner_failure_keeps_the_selection_in_the_record() {
    let mut rig = Rig::new();
    let mut trial = Trial::new(1, &rig.cfg, TIMEOUTS, rig.now);
    rig.tick(&mut trial, 10);
    rig.planner(1, GraspAttemptState::Failed, "no candidate within reach at q_default");
    let status = rig.grasp.as_mut().unwrap();
    (status.candidates_judged, status.candidates_dropped) = (3, 3);
    let records = rig.records(&mut trial, 10);
    let failed = records.iter().find(|r| r["event"] == "grasp_failed").unwrap();
    assert_eq!(failed["selection"]["candidates_dropped"], 3);
    assert_eq!(trial.report(rig.now)["details"]["selection"]["candidates_judged"], 3);
}

#[test]
fn a_planner_failure_ends_the_trial_at_the_grasp_without_touching_the_grippers() {
    let mut rig = Rig::new();
    let mut trial = Trial::new(1, &rig.cfg, TIMEOUTS, rig.now);
    rig.tick(&mut trial, 10);
    rig.planner(1, GraspAttemptState::Failed, "no candidate within reach at q_default");
    let actions = rig.tick(&mut trial, 10);
    assert_eq!(actions, [Action::AbortGrasp { trial_id: 1 }]);
    assert_eq!(trial.state(), &TrialState::Failed { step: trial_sequencer::Step::Grasp, reason: "planner: no candidate within reach at q_default".into() });
}

#[test]
fn a_gripper_that_never_closes_times_out_and_opens_again() {
    let mut rig = Rig::new();
    let mut trial = rig.closing();
    let actions = rig.tick(&mut trial, 2_100);
    assert_eq!(actions, [Action::Gripper { arm: ArmId::Right, close: false }]);
    let TrialState::Failed { step, reason } = trial.state() else { panic!() };
    assert_eq!(step.name(), "close_gripper");
    assert!(reason.contains("within 2000 ms"), "{reason}");
}

#[test]
fn a_fault_during_the_stretch_fails_the_trial_and_releases_the_right_gripper() {
    let mut rig = Rig::new();
    let mut trial = rig.closing();
    rig.arms[1].gripper_grasped = 1;
    rig.tick(&mut trial, 10);
    rig.tick(&mut trial, 10);
    rig.arms[0].fault_flags = cell_contract::arm_faults::JOINT_TORQUE;
    let actions = rig.tick(&mut trial, 10);
    assert!(actions.contains(&Action::Gripper { arm: ArmId::Right, close: false }), "{actions:?}");
    let TrialState::Failed { step, reason } = trial.state() else { panic!() };
    assert_eq!(step.name(), "stretch");
    assert!(reason.starts_with("left arm faulted"), "{reason}");
}

#[test]
fn setup_waits_for_the_cloth_held_at_q_default_and_opens_a_closed_right_gripper() {
    let mut rig = Rig::new();
    rig.arms[0].q[1] += 0.3;
    rig.arms[1].gripper_grasped = 1;
    let mut trial = Trial::new(1, &rig.cfg, TIMEOUTS, rig.now);
    assert_eq!(rig.tick(&mut trial, 10), [Action::Gripper { arm: ArmId::Right, close: false }]);
    assert!(rig.tick(&mut trial, 10).is_empty());
    rig.arms[1].gripper_grasped = 0;
    assert!(rig.tick(&mut trial, 10).is_empty(), "the left arm is not at q_default");
    rig.arms[0].q = rig.cfg.holding.q_default;
    assert_eq!(rig.tick(&mut trial, 10), [Action::StartGrasp { trial_id: 1 }]);
}

#[test]
fn setup_closes_the_left_gripper_on_the_cloth_when_steps_i_ii_are_off() {
    let mut rig = Rig::new();
    rig.arms[0].gripper_grasped = 0;
    let mut trial = Trial::new(1, &rig.cfg, TIMEOUTS, rig.now);
    assert_eq!(rig.tick(&mut trial, 10), [Action::Gripper { arm: ArmId::Left, close: true }]);
    assert!(rig.tick(&mut trial, 10).is_empty(), "sent once, then waits for the grasp");
    rig.arms[0].gripper_grasped = 1;
    assert_eq!(rig.tick(&mut trial, 10), [Action::StartGrasp { trial_id: 1 }]);
}

#[test]
fn the_run_log_appends_whole_lines_and_reads_them_back() {
    let dir = std::env::temp_dir().join(format!("run-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("trials.jsonl");
    let _ = std::fs::remove_file(&path);
    let mut log = trial_sequencer::RunLog::open(&path).unwrap();
    log.append(&serde_json::json!({ "event": "a" })).unwrap();
    log.append(&serde_json::json!({ "event": "b" })).unwrap();
    drop(log);
    let records = trial_sequencer::RunLog::read(&path).unwrap();
    assert_eq!(records.iter().map(|r| r["event"].as_str().unwrap()).collect::<Vec<_>>(), ["a", "b"]);
    assert!(records[0]["unix_ms"].as_u64().unwrap() > 0);
    std::fs::write(&path, "{\"event\":\"a\"}\n{\"event\":").unwrap();
    assert!(trial_sequencer::RunLog::read(&path).unwrap_err().contains("trials.jsonl:2"));
    std::fs::remove_dir_all(&dir).unwrap();
}
