//! Steps i-ii on plain data: every action in order on the happy path (search,
//! motion, gripper), and the safe endings of a failed search, a failed motion and
//! a timeout.

use cell_contract::{commander_flags, ArmId, ArmMode, ArmState, MessageHeader};
use nalgebra::Isometry3;
use trial_sequencer::{Action, LocateTarget, Located, LocatedGrasp, MotionReport, MotionState, MoveGoal, Observations, Step, StepTimeouts, Trial, TrialState};

const MS: u64 = 1_000_000;
const TIMEOUTS: StepTimeouts =
    StepTimeouts { setup_ms: 5_000, pick_ms: 20_000, regrasp_ms: 30_000, grasp_ms: 20_000, close_gripper_ms: 2_000, stretch_ms: 10_000, capture_ms: 2_000 };

struct Rig {
    cfg: cell_config::CellConfig,
    arms: [ArmState; 2],
    located: Option<Located>,
    motion: Option<MotionReport>,
    now: u64,
}

impl Rig {
    fn new() -> Rig {
        let cfg = cell_config::load_embedded_default().unwrap().config;
        assert!(cfg.trial.pick.enabled, "the shipped cell runs steps i-ii");
        let arms = [ArmId::Left, ArmId::Right].map(|arm| {
            let mut s = ArmState::zeroed();
            s.mode = ArmMode::Holding as u32;
            s.commanders = commander_flags::SUPERVISOR;
            s.q = if arm == ArmId::Left { cfg.holding.q_default } else { cfg.arms.right.q_start };
            s.base_from_tcp.column_major = Isometry3::translation(0.4, 0.0, 0.5).to_homogeneous().as_slice().try_into().unwrap();
            s
        });
        Rig { cfg, arms, located: None, motion: None, now: 1_000 * MS }
    }

    /// The actions of one tick, records left out.
    fn tick(&mut self, trial: &mut Trial, dt_ms: u64) -> Vec<Action> {
        self.now += dt_ms * MS;
        for a in &mut self.arms {
            a.header = MessageHeader::new(0, self.now);
        }
        let o = Observations {
            now_ns: self.now,
            arms: [Some(&self.arms[0]), Some(&self.arms[1])],
            grasp: None,
            frame: None,
            located: self.located.as_ref(),
            motion: self.motion.as_ref(),
        };
        trial.tick(&o).into_iter().filter(|a| !matches!(a, Action::Record(_))).collect()
    }

    fn found(&mut self, request: u64, z: f64) {
        let grasp = LocatedGrasp { frame_sequence: 5, world_from_grasp: Isometry3::translation(0.0, -0.1, z), detail: "test".into() };
        self.located = Some(Located { request, result: Ok(grasp) });
    }

    fn moved(&mut self, request: u64, arm: ArmId, state: MotionState) {
        self.motion = Some(MotionReport { request, arm, state, duration_s: 1.5 });
    }
}

fn only(actions: &[Action]) -> &Action {
    assert_eq!(actions.len(), 1, "{actions:?}");
    &actions[0]
}

/// Through the setup into the pick's search; its request id.
fn start_pick(rig: &mut Rig, trial: &mut Trial) -> u64 {
    assert!(rig.tick(trial, 10).is_empty(), "the setup ends");
    let Action::Locate { request, target: LocateTarget::TableHighest, .. } = *only(&rig.tick(trial, 10)) else { panic!() };
    assert_eq!(trial.state(), &TrialState::Running(Step::Pick));
    request
}

#[test]
fn steps_i_and_ii_run_search_motion_and_grippers_in_order() {
    let mut rig = Rig::new();
    let mut trial = Trial::new(1, &rig.cfg, TIMEOUTS, rig.now);
    let search = start_pick(&mut rig, &mut trial);
    assert!(rig.tick(&mut trial, 10).is_empty(), "waits for the search");
    rig.found(search + 100, 0.1);
    assert!(rig.tick(&mut trial, 10).is_empty(), "another request's answer does not count");
    rig.found(search, 0.1);
    let Action::MoveArm { request: approach, arm: ArmId::Right, goal: MoveGoal::Grasp(pose) } = only(&rig.tick(&mut trial, 10)).clone() else { panic!() };
    assert!((pose.translation.z - 0.1).abs() < 1e-12);
    rig.moved(approach, ArmId::Right, MotionState::Moving);
    assert!(rig.tick(&mut trial, 10).is_empty());
    rig.moved(approach, ArmId::Right, MotionState::Reached);
    assert_eq!(rig.tick(&mut trial, 10), [Action::Gripper { arm: ArmId::Right, close: true }]);
    assert!(rig.tick(&mut trial, 10).is_empty(), "waits for the grasp");
    rig.arms[1].gripper_grasped = 1;
    let Action::MoveArm { request: lift, arm: ArmId::Right, goal: MoveGoal::Joints(q) } = only(&rig.tick(&mut trial, 10)).clone() else { panic!() };
    assert_eq!(q, rig.cfg.trial.pick.q_lift_right);
    rig.moved(lift, ArmId::Right, MotionState::Reached);
    assert!(rig.tick(&mut trial, 10).is_empty(), "step i ends");
    let Action::Locate { request: lowest, target: LocateTarget::HangingLowest, .. } = *only(&rig.tick(&mut trial, 10)) else { panic!() };
    assert_eq!(trial.state(), &TrialState::Running(Step::Regrasp));
    rig.found(lowest, 0.3);
    let Action::MoveArm { request: reach, arm: ArmId::Left, goal: MoveGoal::Grasp(_) } = only(&rig.tick(&mut trial, 10)).clone() else { panic!() };
    rig.moved(reach, ArmId::Left, MotionState::Reached);
    assert_eq!(rig.tick(&mut trial, 10), [Action::Gripper { arm: ArmId::Left, close: true }]);
    assert!(rig.tick(&mut trial, 10).is_empty(), "the right gripper holds on until the left one has the cloth");
    rig.arms[0].gripper_grasped = 1;
    assert_eq!(rig.tick(&mut trial, 10), [Action::Gripper { arm: ArmId::Right, close: false }]);
    assert!(rig.tick(&mut trial, 10).is_empty(), "waits for the right gripper to open");
    rig.arms[1].gripper_grasped = 0;
    let Action::MoveArm { request: home, arm: ArmId::Right, goal: MoveGoal::Joints(q) } = only(&rig.tick(&mut trial, 10)).clone() else { panic!() };
    assert_eq!(q, rig.cfg.arms.right.q_start);
    rig.moved(home, ArmId::Right, MotionState::Reached);
    let Action::MoveArm { request: up, arm: ArmId::Left, goal: MoveGoal::Joints(q) } = only(&rig.tick(&mut trial, 10)).clone() else { panic!() };
    assert_eq!(q, rig.cfg.holding.q_default);
    rig.moved(up, ArmId::Left, MotionState::Reached);
    assert_eq!(rig.tick(&mut trial, 10), [Action::StartGrasp { trial_id: 1 }]);
    let steps: Vec<_> = trial.steps().iter().map(|s| (s.step, s.ok)).collect();
    assert_eq!(steps, [("setup", true), ("pick", true), ("regrasp", true)]);
    let report = trial.report(rig.now);
    assert_eq!(report["details"]["pick_target"]["position"][2], 0.1);
    assert_eq!(report["details"]["regrasp_target"]["position"][2], 0.3);
}

#[test]
fn setup_opens_both_grippers_before_step_i() {
    let mut rig = Rig::new();
    rig.arms[0].gripper_grasped = 1;
    let mut trial = Trial::new(1, &rig.cfg, TIMEOUTS, rig.now);
    assert_eq!(rig.tick(&mut trial, 10), [Action::Gripper { arm: ArmId::Left, close: false }]);
    assert!(rig.tick(&mut trial, 10).is_empty());
    rig.arms[0].gripper_grasped = 0;
    start_pick(&mut rig, &mut trial);
}

#[test]
fn a_failed_search_ends_the_trial_at_its_step_with_the_reason() {
    let mut rig = Rig::new();
    let mut trial = Trial::new(1, &rig.cfg, TIMEOUTS, rig.now);
    let search = start_pick(&mut rig, &mut trial);
    rig.located = Some(Located { request: search, result: Err("no cloth on the table: 3 points".into()) });
    assert!(rig.tick(&mut trial, 10).is_empty(), "nothing closed, nothing to open");
    assert_eq!(trial.state(), &TrialState::Failed { step: Step::Pick, reason: "no cloth on the table: 3 points".into() });
}

#[test]
fn a_failed_motion_in_step_ii_opens_the_grippers_the_trial_closed() {
    let mut rig = Rig::new();
    let mut trial = Trial::new(1, &rig.cfg, TIMEOUTS, rig.now);
    let search = start_pick(&mut rig, &mut trial);
    rig.found(search, 0.1);
    let Action::MoveArm { request, .. } = only(&rig.tick(&mut trial, 10)).clone() else { panic!() };
    rig.moved(request, ArmId::Right, MotionState::Reached);
    rig.tick(&mut trial, 10);
    rig.arms[1].gripper_grasped = 1;
    let Action::MoveArm { request, .. } = only(&rig.tick(&mut trial, 10)).clone() else { panic!() };
    rig.moved(request, ArmId::Right, MotionState::Reached);
    rig.tick(&mut trial, 10);
    let Action::Locate { request, .. } = *only(&rig.tick(&mut trial, 10)) else { panic!() };
    rig.found(request, 0.3);
    let Action::MoveArm { request, .. } = only(&rig.tick(&mut trial, 10)).clone() else { panic!() };
    rig.moved(request, ArmId::Left, MotionState::Failed("no IK solution inside the joint limits".into()));
    assert_eq!(rig.tick(&mut trial, 10), [Action::Gripper { arm: ArmId::Right, close: false }]);
    let TrialState::Failed { step: Step::Regrasp, reason } = trial.state() else { panic!("{:?}", trial.state()) };
    assert_eq!(reason, "the left arm's move to the lowest point: no IK solution inside the joint limits");
}

#[test]
fn a_step_i_motion_that_never_ends_times_out() {
    let mut rig = Rig::new();
    let mut trial = Trial::new(1, &rig.cfg, TIMEOUTS, rig.now);
    let search = start_pick(&mut rig, &mut trial);
    rig.found(search, 0.1);
    let Action::MoveArm { request, .. } = only(&rig.tick(&mut trial, 10)).clone() else { panic!() };
    rig.moved(request, ArmId::Right, MotionState::Moving);
    rig.tick(&mut trial, 20_100);
    let TrialState::Failed { step: Step::Pick, reason } = trial.state() else { panic!("{:?}", trial.state()) };
    assert!(reason.contains("pick did not finish within 20000 ms"), "{reason}");
}

#[test]
fn an_answer_kept_from_the_trial_before_does_not_count() {
    let mut rig = Rig::new();
    let mut first = Trial::new(1, &rig.cfg, TIMEOUTS, rig.now);
    let old = start_pick(&mut rig, &mut first);
    rig.found(old, 0.1);
    let mut second = Trial::new(2, &rig.cfg, TIMEOUTS, rig.now);
    let new = start_pick(&mut rig, &mut second);
    assert_ne!(new, old);
    assert!(rig.tick(&mut second, 10).is_empty(), "trial 1's search result is not trial 2's");
}
