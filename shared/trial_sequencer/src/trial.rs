//! One unfolding trial, one event at a time (no transport: `cell demo` wires it):
//!
//! ```text
//! Setup --arms ready--> Pick (i) --lifted--> Regrasp (ii) --left arm at q_default-->
//!   Grasp (iii) --planner: succeeded--> CloseGripper --grasped--> Stretch (iv) --done--> Capture --result frame--> Succeeded
//!   \------------- any step: its timeout, a fault, a failed search, motion or planner --------------> Failed(step, reason)
//! ```
//!
//! Pick: the highest point of the cloth on the table (the runner looks in a frame),
//! a top-down grasp by the right arm, close, lift to `trial.pick.q_lift_right`.
//! Regrasp: the lowest point of the cloth hanging from the right gripper, grasped
//! by the left arm; the right gripper opens, the right arm goes home (`q_start`),
//! the left arm to `holding.q_default`. With `trial.pick.enabled = false` both are
//! skipped: the trial starts with the cloth held by the left arm at `q_default`
//! (its gripper closes on it in the setup), where the ICRA 2024 samples begin.
//!
//! A failed trial leaves the arms holding where they are (the torque loops hold on
//! their own) and the runner then sends the right arm home. In steps i-ii it opens
//! the grippers it closed (the trial is over; the cloth goes back onto the table);
//! later, the right gripper opens only if it closed on the cloth, which the left
//! arm still holds.

use cell_config::{CellConfig, TrialConfig};
use cell_contract::{arm_faults, commander_flags, ArmId, ArmMode, ArmState, GraspAttemptState, GraspAttemptStatus, HoldingPose, StretchParams};
use cell_contract::transform_conversion::transform_to_isometry;
use serde_json::{json, Value};

use crate::arm_requests::{LocateTarget, Located, MotionReport, MotionState, MoveGoal};
use crate::stretch_setup::{stretch_params, tcp_distance};

/// Arm states older than this do not count as the arm's state.
const STATE_MAX_AGE_NS: u64 = 200_000_000;
/// The left arm counts as at `q_default` within this, per joint, radians.
const AT_POSE_RAD: f64 = 0.05;
/// Planner keepalives during the stretch, at most this far apart.
const STRETCH_KEEPALIVE_NS: u64 = 50_000_000;
/// The torque loops must start the stretch within this.
const STRETCH_START_NS: u64 = 1_000_000_000;
/// The setup repeats a gripper command not yet carried out this often (a grasp
/// takes the Franka Hand about 1.5 s).
const SETUP_GRIPPER_RESEND_NS: u64 = 3_000_000_000;
/// Force and distance samples of the stretch in the record, this far apart.
const STRETCH_SAMPLE_NS: u64 = 100_000_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    Setup,
    Pick,
    Regrasp,
    Grasp,
    CloseGripper,
    Stretch,
    Capture,
}

impl Step {
    pub fn name(self) -> &'static str {
        match self {
            Step::Setup => "setup",
            Step::Pick => "pick",
            Step::Regrasp => "regrasp",
            Step::Grasp => "grasp",
            Step::CloseGripper => "close_gripper",
            Step::Stretch => "stretch",
            Step::Capture => "capture",
        }
    }
}

/// Each step's time limit, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTimeouts {
    pub setup_ms: u64,
    pub pick_ms: u64,
    pub regrasp_ms: u64,
    pub grasp_ms: u64,
    pub close_gripper_ms: u64,
    pub stretch_ms: u64,
    pub capture_ms: u64,
}

impl StepTimeouts {
    pub fn from_config(t: &TrialConfig) -> Self {
        StepTimeouts {
            setup_ms: t.setup_timeout_ms,
            pick_ms: t.pick_timeout_ms,
            regrasp_ms: t.regrasp_timeout_ms,
            grasp_ms: t.grasp_timeout_ms,
            close_gripper_ms: t.close_gripper_timeout_ms,
            stretch_ms: t.stretch_timeout_ms,
            capture_ms: t.capture_timeout_ms,
        }
    }

    fn of(&self, step: Step) -> u64 {
        match step {
            Step::Setup => self.setup_ms,
            Step::Pick => self.pick_ms,
            Step::Regrasp => self.regrasp_ms,
            Step::Grasp => self.grasp_ms,
            Step::CloseGripper => self.close_gripper_ms,
            Step::Stretch => self.stretch_ms,
            Step::Capture => self.capture_ms,
        }
    }
}

/// The newest camera frame the caller has seen.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSeen {
    pub sequence: u64,
    pub stamp_monotonic_ns: u64,
    pub source: String,
}

/// What the trial sees at one tick.
#[derive(Debug, Clone, Copy)]
pub struct Observations<'a> {
    pub now_ns: u64,
    /// Newest state of (left, right).
    pub arms: [Option<&'a ArmState>; 2],
    /// Newest status on `planner/grasp_status`.
    pub grasp: Option<&'a GraspAttemptStatus>,
    pub frame: Option<&'a FrameSeen>,
    /// The runner's newest answers to [`Action::Locate`] and [`Action::MoveArm`].
    pub located: Option<&'a Located>,
    pub motion: Option<&'a MotionReport>,
}

/// What the caller must do.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Ask the planner for this trial's grasp attempt (`supervisor/trial`).
    StartGrasp { trial_id: u64 },
    /// Tell the planner to stop this trial's attempt.
    AbortGrasp { trial_id: u64 },
    Gripper { arm: ArmId, close: bool },
    /// Send these stretch commands (left, right), as the planner role.
    Stretch { params: [StretchParams; 2] },
    /// Planner-role keepalives to both arms (the stretch moves them).
    Keepalive,
    /// Look for `target` in the first camera frame taken after `after_ns`; answer in
    /// [`Observations::located`].
    Locate { request: u64, target: LocateTarget, after_ns: u64 },
    /// Plan and run this motion of `arm` (the runner feeds its keepalives); answer in
    /// [`Observations::motion`].
    MoveArm { request: u64, arm: ArmId, goal: MoveGoal },
    /// Append to the run's record.
    Record(Value),
}

/// How a step ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StepReport {
    pub step: &'static str,
    pub ok: bool,
    pub duration_ms: f64,
    pub detail: String,
}

#[derive(Debug, Clone, PartialEq)]
pub enum TrialState {
    Running(Step),
    Succeeded,
    Failed { step: Step, reason: String },
}

pub struct Trial {
    trial_id: u64,
    config: CellConfig,
    timeouts: StepTimeouts,
    state: TrialState,
    started_ns: u64,
    step_started_ns: u64,
    entered: bool,
    steps: Vec<StepReport>,
    /// Within steps i-ii: how far the step has come, and its pending request's id.
    phase: u32,
    request: u64,
    /// When the setup last sent each gripper's command, (left, right); 0 never.
    setup_sent_ns: [u64; 2],
    /// Grippers steps i-ii closed, (left, right).
    pick_closed: [bool; 2],
    gripper_closed: bool,
    stretch_seen: [bool; 2],
    stretch_start_distance: f64,
    stretch_ended_ns: u64,
    last_keepalive_ns: u64,
    last_stretch_sample_ns: u64,
    /// The newest fresh state of each arm, for the record's excerpts.
    arms: [Option<ArmState>; 2],
    summary: serde_json::Map<String, Value>,
}

impl Trial {
    pub fn new(trial_id: u64, config: &CellConfig, timeouts: StepTimeouts, now_ns: u64) -> Trial {
        Trial {
            trial_id,
            config: config.clone(),
            timeouts,
            state: TrialState::Running(Step::Setup),
            started_ns: now_ns,
            step_started_ns: now_ns,
            entered: false,
            steps: Vec::new(),
            phase: 0,
            // Request ids unique across trials: an answer the runner kept from the
            // trial before never counts for this one.
            request: trial_id << 32,
            setup_sent_ns: [0; 2],
            pick_closed: [false; 2],
            gripper_closed: false,
            stretch_seen: [false; 2],
            stretch_start_distance: 0.0,
            stretch_ended_ns: 0,
            last_keepalive_ns: 0,
            last_stretch_sample_ns: 0,
            arms: [None; 2],
            summary: serde_json::Map::new(),
        }
    }

    pub fn trial_id(&self) -> u64 {
        self.trial_id
    }

    pub fn state(&self) -> &TrialState {
        &self.state
    }

    pub fn is_done(&self) -> bool {
        !matches!(self.state, TrialState::Running(_))
    }

    pub fn steps(&self) -> &[StepReport] {
        &self.steps
    }

    /// The trial's result as one JSON object (outcome, steps, timing, grasp, stretch).
    pub fn report(&self, now_ns: u64) -> Value {
        let (outcome, failed_step, reason) = match &self.state {
            TrialState::Succeeded => ("succeeded", None, None),
            TrialState::Failed { step, reason } => ("failed", Some(step.name()), Some(reason.clone())),
            TrialState::Running(step) => ("running", Some(step.name()), None),
        };
        let timing: serde_json::Map<String, Value> = self.steps.iter().map(|s| (s.step.to_owned(), json!(s.duration_ms))).collect();
        json!({
            "trial": self.trial_id,
            "outcome": outcome,
            "failed_step": failed_step,
            "reason": reason,
            "steps": self.steps,
            "timing_ms": Value::Object(timing.into_iter().chain([("total".to_owned(), json!(ms(now_ns.saturating_sub(self.started_ns))))]).collect()),
            "details": Value::Object(self.summary.clone()),
        })
    }

    pub fn tick(&mut self, o: &Observations<'_>) -> Vec<Action> {
        let mut out = Vec::new();
        let TrialState::Running(step) = self.state.clone() else { return out };
        let fresh = |i: usize| o.arms[i].filter(|s| s.header.age_ns(o.now_ns) <= STATE_MAX_AGE_NS);
        let (left, right) = (fresh(0), fresh(1));
        for (slot, s) in self.arms.iter_mut().zip([left, right]) {
            if let Some(s) = s {
                *slot = Some(*s);
            }
        }
        // A latched fault ends any step but the setup (which waits for it to clear).
        if step != Step::Setup {
            for (arm, s) in [(ArmId::Left, left), (ArmId::Right, right)] {
                if let Some(s) = s.filter(|s| s.fault_flags != 0) {
                    let names: Vec<_> = arm_faults::names(s.fault_flags).collect();
                    self.fail(step, format!("{} arm faulted: {}", arm.name(), names.join(", ")), o.now_ns, &mut out);
                    return out;
                }
            }
        }
        if o.now_ns.saturating_sub(self.step_started_ns) > self.timeouts.of(step) * 1_000_000 {
            let reason = format!("{} did not finish within {} ms", step.name(), self.timeouts.of(step));
            self.fail(step, reason, o.now_ns, &mut out);
            return out;
        }
        let first = !self.entered;
        self.entered = true;
        match step {
            Step::Setup => self.setup(left, right, o, &mut out),
            Step::Pick => self.pick(right, first, o, &mut out),
            Step::Regrasp => self.regrasp(left, right, first, o, &mut out),
            Step::Grasp => self.grasp(o, &mut out),
            Step::CloseGripper => self.close_gripper(right, first, o, &mut out),
            Step::Stretch => self.stretch(left, right, first, o, &mut out),
            Step::Capture => self.capture(o, &mut out),
        }
        out
    }

    fn setup(&mut self, left: Option<&ArmState>, right: Option<&ArmState>, o: &Observations<'_>, out: &mut Vec<Action>) {
        let (Some(left), Some(right)) = (left, right) else { return };
        let ready = |s: &ArmState| s.fault_flags == 0 && s.mode == ArmMode::Holding as u32 && s.commanders & commander_flags::SUPERVISOR != 0;
        if !(ready(left) && ready(right)) {
            return;
        }
        let pick = self.config.trial.pick.enabled;
        // Steps i-ii start with both grippers open; without them the left one holds the cloth.
        let wanted = [!pick, false];
        let mut waiting = false;
        for (arm, s) in [(ArmId::Left, left), (ArmId::Right, right)] {
            let close = wanted[arm.index()];
            if (s.gripper_grasped != 0) != close {
                // Again now and then: a gripper process that was still starting missed it.
                let sent = &mut self.setup_sent_ns[arm.index()];
                if *sent == 0 || o.now_ns.saturating_sub(*sent) >= SETUP_GRIPPER_RESEND_NS {
                    *sent = o.now_ns;
                    out.push(Action::Gripper { arm, close });
                }
                waiting = true;
            }
        }
        let q_default = &self.config.holding.q_default;
        if waiting || (0..7).any(|j| (left.q[j] - q_default[j]).abs() > AT_POSE_RAD) {
            return;
        }
        if pick {
            self.next(Step::Pick, "both arms ready, grippers open".into(), o.now_ns, out);
        } else {
            let detail = "trial.pick.enabled = false: the cloth starts held by the left arm at holding.q_default, where the replayed samples begin";
            self.next(Step::Grasp, detail.into(), o.now_ns, out);
            out.push(Action::StartGrasp { trial_id: self.trial_id });
        }
    }

    /// Step i: the highest point on the table, grasped from above by the right arm, lifted.
    fn pick(&mut self, right: Option<&ArmState>, first: bool, o: &Observations<'_>, out: &mut Vec<Action>) {
        if first {
            self.locate(LocateTarget::TableHighest, o.now_ns, out);
            return;
        }
        match self.phase {
            0 => {
                if let Some(grasp) = self.located(o, Step::Pick, out) {
                    self.move_arm(ArmId::Right, MoveGoal::Grasp(grasp), out);
                }
            }
            1 => {
                if self.reached(o, Step::Pick, "the right arm's move to the pick", out) {
                    self.close(ArmId::Right, out);
                }
            }
            2 => {
                if right.is_some_and(|r| r.gripper_grasped != 0) {
                    self.move_arm(ArmId::Right, MoveGoal::Joints(self.config.trial.pick.q_lift_right), out);
                }
            }
            _ => {
                if self.reached(o, Step::Pick, "the right arm's lift", out) {
                    self.next(Step::Regrasp, "picked at the highest point and lifted to trial.pick.q_lift_right".into(), o.now_ns, out);
                }
            }
        }
    }

    /// Step ii: the lowest point of the hanging cloth into the left gripper, the right
    /// gripper open and home, the left arm up at `q_default`.
    fn regrasp(&mut self, left: Option<&ArmState>, right: Option<&ArmState>, first: bool, o: &Observations<'_>, out: &mut Vec<Action>) {
        if first {
            self.locate(LocateTarget::HangingLowest, o.now_ns, out);
            return;
        }
        match self.phase {
            0 => {
                if let Some(grasp) = self.located(o, Step::Regrasp, out) {
                    self.move_arm(ArmId::Left, MoveGoal::Grasp(grasp), out);
                }
            }
            1 => {
                if self.reached(o, Step::Regrasp, "the left arm's move to the lowest point", out) {
                    self.close(ArmId::Left, out);
                }
            }
            2 => {
                if left.is_some_and(|l| l.gripper_grasped != 0) {
                    // The left gripper holds the cloth: the right one may let go.
                    out.push(Action::Gripper { arm: ArmId::Right, close: false });
                    self.pick_closed[ArmId::Right.index()] = false;
                    self.phase = 3;
                }
            }
            3 => {
                if right.is_some_and(|r| r.gripper_grasped == 0) {
                    self.move_arm(ArmId::Right, MoveGoal::Joints(self.config.arms.right.q_start), out);
                }
            }
            4 => {
                if self.reached(o, Step::Regrasp, "the right arm's move home", out) {
                    self.move_arm(ArmId::Left, MoveGoal::Joints(self.config.holding.q_default), out);
                }
            }
            _ => {
                if self.reached(o, Step::Regrasp, "the left arm's lift to holding.q_default", out) {
                    self.next(Step::Grasp, "the lowest point held by the left arm at holding.q_default".into(), o.now_ns, out);
                    out.push(Action::StartGrasp { trial_id: self.trial_id });
                }
            }
        }
    }

    fn new_request(&mut self) -> u64 {
        self.request += 1;
        self.request
    }

    fn locate(&mut self, target: LocateTarget, now_ns: u64, out: &mut Vec<Action>) {
        let request = self.new_request();
        out.push(Action::Locate { request, target, after_ns: now_ns });
        self.phase = 0;
    }

    /// The pending search's grasp, once the runner found it; a failed search fails `step`.
    fn located(&mut self, o: &Observations<'_>, step: Step, out: &mut Vec<Action>) -> Option<nalgebra::Isometry3<f64>> {
        let answer = o.located.filter(|l| l.request == self.request)?;
        match &answer.result {
            Ok(grasp) => {
                let t = grasp.world_from_grasp.translation.vector;
                let (roll, pitch, yaw) = grasp.world_from_grasp.rotation.euler_angles();
                let found = json!({ "frame_sequence": grasp.frame_sequence, "position": [t.x, t.y, t.z], "euler_xyz": [roll, pitch, yaw], "detail": grasp.detail });
                self.summary.insert(format!("{}_target", step.name()), found.clone());
                out.push(Action::Record(json!({ "event": "located", "trial": self.trial_id, "step": step.name(), "target": found })));
                Some(grasp.world_from_grasp)
            }
            Err(reason) => {
                self.fail(step, reason.clone(), o.now_ns, out);
                None
            }
        }
    }

    fn move_arm(&mut self, arm: ArmId, goal: MoveGoal, out: &mut Vec<Action>) {
        let request = self.new_request();
        out.push(Action::MoveArm { request, arm, goal });
        self.phase += 1;
    }

    /// Whether the pending motion has reached its goal; a failed one fails `step`.
    fn reached(&mut self, o: &Observations<'_>, step: Step, what: &str, out: &mut Vec<Action>) -> bool {
        let Some(report) = o.motion.filter(|m| m.request == self.request) else { return false };
        match &report.state {
            MotionState::Moving => false,
            MotionState::Reached => {
                out.push(Action::Record(json!({ "event": "motion_done", "trial": self.trial_id, "step": step.name(), "arm": report.arm.name(), "motion": what, "duration_s": report.duration_s })));
                true
            }
            MotionState::Failed(reason) => {
                self.fail(step, format!("{what}: {reason}"), o.now_ns, out);
                false
            }
        }
    }

    fn close(&mut self, arm: ArmId, out: &mut Vec<Action>) {
        out.push(Action::Gripper { arm, close: true });
        self.pick_closed[arm.index()] = true;
        self.phase += 1;
    }

    fn grasp(&mut self, o: &Observations<'_>, out: &mut Vec<Action>) {
        let Some(status) = o.grasp.filter(|s| s.trial_id == self.trial_id) else { return };
        match GraspAttemptState::from_raw(status.state) {
            Some(GraspAttemptState::Succeeded) => {
                let pose = transform_to_isometry(&status.world_from_grasp.column_major);
                let (roll, pitch, yaw) = pose.rotation.euler_angles();
                let holding = HoldingPose::from_raw(status.holding_pose).map_or("unknown", HoldingPose::name);
                let grasp = json!({
                    "frame_sequence": status.frame_sequence,
                    "candidate_rank": status.candidate_rank,
                    "confidence": status.confidence,
                    "holding_pose": holding,
                    "trajectory_id": status.trajectory_id,
                    "pose_world": { "position": [pose.translation.x, pose.translation.y, pose.translation.z], "euler_xyz": [roll, pitch, yaw] },
                    "ik_solution_q": status.q_grasp,
                    "trajectory": { "duration_s": status.trajectory_duration_s, "points": status.trajectory_points },
                    "selection": selection(status),
                });
                self.summary.insert("grasp".into(), grasp.clone());
                out.push(Action::Record(json!({ "event": "grasp_chosen", "trial": self.trial_id, "grasp": grasp })));
                let detail = format!("candidate {} (confidence {:.3}) at {holding}", status.candidate_rank, status.confidence);
                self.next(Step::CloseGripper, detail, o.now_ns, out);
            }
            Some(GraspAttemptState::Failed) => {
                self.summary.insert("selection".into(), selection(status));
                out.push(Action::Record(json!({ "event": "grasp_failed", "trial": self.trial_id, "selection": selection(status) })));
                self.fail(Step::Grasp, format!("planner: {}", status.detail.as_str()), o.now_ns, out)
            }
            _ => {}
        }
    }

    fn close_gripper(&mut self, right: Option<&ArmState>, first: bool, o: &Observations<'_>, out: &mut Vec<Action>) {
        if first {
            out.push(Action::Gripper { arm: ArmId::Right, close: true });
            self.gripper_closed = true;
            return;
        }
        if let Some(r) = right.filter(|r| r.gripper_grasped != 0) {
            let detail = format!("closed at {:.4} m", r.gripper_width_m);
            self.next(Step::Stretch, detail, o.now_ns, out);
        }
    }

    fn stretch(&mut self, left: Option<&ArmState>, right: Option<&ArmState>, first: bool, o: &Observations<'_>, out: &mut Vec<Action>) {
        let (Some(left), Some(right)) = (left, right) else { return };
        if first {
            match stretch_params(&self.config, left, right) {
                Ok(params) => {
                    self.stretch_start_distance = tcp_distance(&self.config, left, right);
                    out.push(Action::Keepalive);
                    out.push(Action::Stretch { params });
                    self.last_keepalive_ns = o.now_ns;
                }
                Err(reason) => self.fail(Step::Stretch, reason, o.now_ns, out),
            }
            return;
        }
        if o.now_ns.saturating_sub(self.last_keepalive_ns) >= STRETCH_KEEPALIVE_NS {
            out.push(Action::Keepalive);
            self.last_keepalive_ns = o.now_ns;
        }
        for (seen, s) in self.stretch_seen.iter_mut().zip([left, right]) {
            *seen |= s.mode == ArmMode::Stretching as u32;
        }
        if !self.stretch_seen.iter().all(|s| *s) {
            if o.now_ns.saturating_sub(self.step_started_ns) > STRETCH_START_NS {
                self.fail(Step::Stretch, "the torque loops did not start the stretch within 1 s".into(), o.now_ns, out);
            }
            return;
        }
        let force = |s: &ArmState| (s.force_tcp_n[0].powi(2) + s.force_tcp_n[1].powi(2) + s.force_tcp_n[2].powi(2)).sqrt();
        if [left, right].iter().any(|s| s.mode == ArmMode::Stretching as u32) {
            if o.now_ns.saturating_sub(self.last_stretch_sample_ns) >= STRETCH_SAMPLE_NS {
                self.last_stretch_sample_ns = o.now_ns;
                out.push(Action::Record(json!({
                    "event": "stretch_sample",
                    "trial": self.trial_id,
                    "t_ms": ms(o.now_ns.saturating_sub(self.step_started_ns)),
                    "distance_m": tcp_distance(&self.config, left, right),
                    "force_n": [force(left), force(right)],
                })));
            }
            return;
        }
        let distance = tcp_distance(&self.config, left, right);
        let stretch = json!({
            "start_distance_m": self.stretch_start_distance,
            "final_distance_m": distance,
            "force_n": [force(left), force(right)],
            "limit": { "force_threshold_n": self.config.torque_loop.stretch.force_threshold_n, "max_distance_m": self.config.torque_loop.stretch.max_distance_m },
        });
        self.summary.insert("stretch".into(), stretch.clone());
        out.push(Action::Record(json!({ "event": "stretched", "trial": self.trial_id, "stretch": stretch })));
        self.stretch_ended_ns = o.now_ns;
        let detail = format!("{:.3} m -> {distance:.3} m, force {:.1} / {:.1} N", self.stretch_start_distance, force(left), force(right));
        self.next(Step::Capture, detail, o.now_ns, out);
    }

    fn capture(&mut self, o: &Observations<'_>, out: &mut Vec<Action>) {
        let Some(frame) = o.frame.filter(|f| f.stamp_monotonic_ns > self.stretch_ended_ns) else { return };
        let result = json!({ "frame_sequence": frame.sequence, "source": frame.source });
        self.summary.insert("result_frame".into(), result.clone());
        out.push(Action::Record(json!({ "event": "result_frame", "trial": self.trial_id, "frame": result })));
        self.finish_step(true, format!("frame {} ({})", frame.sequence, frame.source), o.now_ns, out);
        self.state = TrialState::Succeeded;
        out.push(Action::Record(json!({ "event": "trial_end", "report": self.report(o.now_ns) })));
    }

    fn next(&mut self, step: Step, detail: String, now_ns: u64, out: &mut Vec<Action>) {
        self.finish_step(true, detail, now_ns, out);
        self.state = TrialState::Running(step);
        self.step_started_ns = now_ns;
        self.entered = false;
        self.phase = 0;
        out.push(Action::Record(json!({ "event": "step_start", "trial": self.trial_id, "step": step.name() })));
    }

    fn finish_step(&mut self, ok: bool, detail: String, now_ns: u64, out: &mut Vec<Action>) {
        let TrialState::Running(step) = self.state else { return };
        let report = StepReport { step: step.name(), ok, duration_ms: ms(now_ns.saturating_sub(self.step_started_ns)), detail };
        let arms: serde_json::Map<String, Value> =
            [ArmId::Left, ArmId::Right].iter().map(|a| (a.name().to_owned(), self.arms[a.index()].as_ref().map_or(Value::Null, arm_excerpt))).collect();
        out.push(Action::Record(json!({ "event": "step_end", "trial": self.trial_id, "report": report, "arms": arms })));
        self.steps.push(report);
    }

    fn fail(&mut self, step: Step, reason: String, now_ns: u64, out: &mut Vec<Action>) {
        self.finish_step(false, reason.clone(), now_ns, out);
        if step == Step::Grasp {
            out.push(Action::AbortGrasp { trial_id: self.trial_id });
        }
        // The left arm still holds the cloth: the right gripper may let go of it.
        if self.gripper_closed {
            out.push(Action::Gripper { arm: ArmId::Right, close: false });
        }
        // Steps i-ii end the trial with what they closed open again.
        for arm in [ArmId::Left, ArmId::Right] {
            if std::mem::take(&mut self.pick_closed[arm.index()]) {
                out.push(Action::Gripper { arm, close: false });
            }
        }
        self.state = TrialState::Failed { step, reason };
        out.push(Action::Record(json!({ "event": "trial_end", "report": self.report(now_ns) })));
    }
}

/// What the planner's selections judged and why they dropped candidates.
fn selection(status: &GraspAttemptStatus) -> Value {
    json!({ "candidates_judged": status.candidates_judged, "candidates_dropped": status.candidates_dropped, "drop_reasons": status.drop_reasons.as_str() })
}

/// An arm's state as the record keeps it at a step's end.
fn arm_excerpt(s: &ArmState) -> Value {
    let mode = ArmMode::from_raw(s.mode).map_or("unknown", ArmMode::name);
    json!({
        "tick": s.tick,
        "mode": mode,
        "q": s.q,
        "dq": s.dq,
        "tau_measured": s.tau_measured,
        "force_tcp_n": s.force_tcp_n,
        "gripper_width_m": s.gripper_width_m,
        "gripper_grasped": s.gripper_grasped != 0,
        "faults": arm_faults::names(s.fault_flags).collect::<Vec<_>>(),
    })
}

fn ms(ns: u64) -> f64 {
    ns as f64 / 1e6
}
