//! A simulated Franka Hand behind [`GripperInterface`]: blocking calls that take as
//! long as the fingers need to travel, command validation as strict as the real
//! backend's, and grasp detection against an optional object between the fingers.
//!
//! Model (SPEC §4 "Gripper (Franka Hand)"):
//! - Width range `0 ..= 0.08 m` ([`MAX_WIDTH_M`]). The fingers move at the commanded
//!   speed, clamped to `(0, max_speed_m_s]` (default 0.1 m/s); a motion over `Δw`
//!   blocks for `|Δw| / speed` of simulated time, slept through a [`Sleeper`] scaled
//!   by [`SimGripperConfig::time_scale`] (`0.0` = no sleeping, for tests).
//! - An object of width `o` ([`SimGripper::set_object_width`], e.g. cloth folded
//!   between the fingers, ~0.004 m) is between the fingers while they are at least
//!   `o` apart: any closing motion stops at `o`. The object stays set until the
//!   caller changes it (the sim does not decide when the cloth falls out).
//! - `grasp(width, ..)` closes towards `width`. With an object in the way it stops
//!   there; without one it closes to the mechanical stop at 0 (a force-controlled
//!   grasp only ends on contact, [`EmptyGrasp::CloseFully`], the default), or stops
//!   at `width` ([`EmptyGrasp::StopAtTarget`]). The result is the literal libfranka
//!   rule: success iff the final width `d` is in `[width - eps_inner, width + eps_outer]`
//!   (closed interval; libfranka documents the open one, which only differs on the
//!   boundary). So an empty grasp "succeeds" whenever the band contains the final
//!   width: `grasp(0.0, .., 0.005, 0.005)` on nothing succeeds at `d = 0`, and so does
//!   `grasp(0.004, .., 0.005, 0.005)`; the caller must pick `eps_inner < width` to
//!   detect a missed grasp (e.g. cloth 0.004 m: width 0.004, eps_inner 0.003).
//! - `move_to` that closes onto an object stops there and reports an error, as the
//!   real hand reports an unsuccessful move.
//! - `is_grasped` is true after a successful grasp until the next `move_to`, `stop`
//!   or `homing`; a failed grasp leaves it false.

use std::time::Duration;

use crate::gripper_interface::{GripperError, GripperInterface, GripperState};

/// The Franka Hand's stroke (SPEC §4: width 0–0.08 m).
pub const MAX_WIDTH_M: f64 = 0.08;
/// The Franka Hand's maximum finger speed.
pub const MAX_SPEED_M_S: f64 = 0.1;
/// The Franka Hand's maximum continuous grasp force.
pub const MAX_FORCE_N: f64 = 70.0;

/// Where an empty grasp (no object between the fingers) ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EmptyGrasp {
    /// The fingers keep closing to 0: the real hand only stops a grasp on contact.
    #[default]
    CloseFully,
    /// The fingers stop at the commanded width (then the band always holds).
    StopAtTarget,
}

/// Blocks the calling thread for the duration of a simulated finger motion.
pub trait Sleeper: Send {
    fn sleep(&mut self, duration: Duration);
}

/// [`std::thread::sleep`], the default.
#[derive(Debug, Clone, Copy, Default)]
pub struct ThreadSleeper;

impl Sleeper for ThreadSleeper {
    fn sleep(&mut self, duration: Duration) {
        std::thread::sleep(duration);
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimGripperConfig {
    /// Finger opening at start, m (0 ..= 0.08).
    pub initial_width_m: f64,
    /// Commanded speeds are clamped to `(0, max_speed_m_s]`; at most 0.1 m/s.
    pub max_speed_m_s: f64,
    /// Wall-clock seconds slept per simulated second of motion; 0 = never sleep.
    pub time_scale: f64,
    pub empty_grasp: EmptyGrasp,
}

impl Default for SimGripperConfig {
    fn default() -> Self {
        Self { initial_width_m: MAX_WIDTH_M, max_speed_m_s: MAX_SPEED_M_S, time_scale: 1.0, empty_grasp: EmptyGrasp::default() }
    }
}

pub struct SimGripper {
    config: SimGripperConfig,
    sleeper: Box<dyn Sleeper>,
    width_m: f64,
    object_width_m: Option<f64>,
    is_grasped: bool,
    simulated_time: Duration,
}

impl std::fmt::Debug for SimGripper {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimGripper")
            .field("config", &self.config)
            .field("width_m", &self.width_m)
            .field("object_width_m", &self.object_width_m)
            .field("is_grasped", &self.is_grasped)
            .field("simulated_time", &self.simulated_time)
            .finish_non_exhaustive()
    }
}

impl SimGripper {
    /// A simulated hand that sleeps with [`std::thread::sleep`].
    ///
    /// # Panics
    /// If the config is invalid: `initial_width_m` outside `0 ..= 0.08`,
    /// `max_speed_m_s` outside `(0, 0.1]`, or `time_scale` negative or not finite.
    pub fn new(config: SimGripperConfig) -> Self {
        Self::with_sleeper(config, Box::new(ThreadSleeper))
    }

    /// Same as [`SimGripper::new`] with an injected sleeper (tests, virtual clocks).
    pub fn with_sleeper(config: SimGripperConfig, sleeper: Box<dyn Sleeper>) -> Self {
        assert!(
            (0.0..=MAX_WIDTH_M).contains(&config.initial_width_m),
            "SimGripperConfig::initial_width_m = {} outside 0 ..= {MAX_WIDTH_M} m",
            config.initial_width_m
        );
        assert!(
            config.max_speed_m_s > 0.0 && config.max_speed_m_s <= MAX_SPEED_M_S,
            "SimGripperConfig::max_speed_m_s = {} outside (0, {MAX_SPEED_M_S}] m/s",
            config.max_speed_m_s
        );
        assert!(
            config.time_scale.is_finite() && config.time_scale >= 0.0,
            "SimGripperConfig::time_scale = {} must be finite and >= 0",
            config.time_scale
        );
        Self {
            width_m: config.initial_width_m,
            config,
            sleeper,
            object_width_m: None,
            is_grasped: false,
            simulated_time: Duration::ZERO,
        }
    }

    /// Puts an object of this width between the fingers (`None`: nothing there).
    ///
    /// # Panics
    /// If the width is not within `0 ..= 0.08 m`.
    pub fn set_object_width(&mut self, width_m: Option<f64>) {
        if let Some(w) = width_m {
            assert!((0.0..=MAX_WIDTH_M).contains(&w), "object width {w} m outside 0 ..= {MAX_WIDTH_M} m");
        }
        self.object_width_m = width_m;
    }

    pub fn object_width(&self) -> Option<f64> {
        self.object_width_m
    }

    /// Total simulated motion time of all calls so far (unscaled).
    pub fn simulated_time(&self) -> Duration {
        self.simulated_time
    }

    /// The width where a motion from the current width towards `target` ends: an
    /// object between the fingers blocks closing past it.
    fn blocked_at(&self, target: f64) -> f64 {
        match self.object_width_m {
            Some(object) if target < object && self.width_m >= object => object,
            _ => target,
        }
    }

    /// Moves the fingers to `to` at `speed` (already validated and clamped), blocking.
    fn travel(&mut self, to: f64, speed: f64) {
        let seconds = (to - self.width_m).abs() / speed;
        self.width_m = to;
        let simulated = Duration::from_secs_f64(seconds);
        self.simulated_time += simulated;
        if self.config.time_scale > 0.0 && seconds > 0.0 {
            self.sleeper.sleep(Duration::from_secs_f64(seconds * self.config.time_scale));
        }
    }

    fn clamp_speed(&self, speed_m_s: f64) -> f64 {
        speed_m_s.min(self.config.max_speed_m_s)
    }
}

/// Width in `0 ..= 0.08 m`.
pub(crate) fn check_width(width_m: f64) -> Result<(), GripperError> {
    if (0.0..=MAX_WIDTH_M).contains(&width_m) {
        Ok(())
    } else {
        Err(GripperError::InvalidCommand { field: "width_m", value: width_m, expected: "a width in 0 ..= 0.08 m" })
    }
}

/// Speed `> 0` (NaN rejected); callers clamp it to the maximum speed.
pub(crate) fn check_speed(speed_m_s: f64) -> Result<(), GripperError> {
    if speed_m_s > 0.0 {
        Ok(())
    } else {
        Err(GripperError::InvalidCommand {
            field: "speed_m_s",
            value: speed_m_s,
            expected: "a speed > 0 m/s (clamped to at most 0.1 m/s)",
        })
    }
}

/// Force in `0 ..= 70 N`.
pub(crate) fn check_force(force_n: f64) -> Result<(), GripperError> {
    if (0.0..=MAX_FORCE_N).contains(&force_n) {
        Ok(())
    } else {
        Err(GripperError::InvalidCommand { field: "force_n", value: force_n, expected: "a force in 0 ..= 70 N" })
    }
}

/// Grasp tolerances `>= 0` (NaN rejected).
pub(crate) fn check_epsilons(epsilon_inner_m: f64, epsilon_outer_m: f64) -> Result<(), GripperError> {
    if epsilon_inner_m.is_nan() || epsilon_inner_m < 0.0 {
        return Err(GripperError::InvalidCommand { field: "epsilon_inner_m", value: epsilon_inner_m, expected: "a tolerance >= 0 m" });
    }
    if epsilon_outer_m.is_nan() || epsilon_outer_m < 0.0 {
        return Err(GripperError::InvalidCommand { field: "epsilon_outer_m", value: epsilon_outer_m, expected: "a tolerance >= 0 m" });
    }
    Ok(())
}

/// All checks of a grasp command, in argument order.
pub(crate) fn check_grasp(width_m: f64, speed_m_s: f64, force_n: f64, epsilon_inner_m: f64, epsilon_outer_m: f64) -> Result<(), GripperError> {
    check_width(width_m)?;
    check_speed(speed_m_s)?;
    check_force(force_n)?;
    check_epsilons(epsilon_inner_m, epsilon_outer_m)
}

impl GripperInterface for SimGripper {
    /// Opens fully, closes (onto the object if there is one, else to 0) and opens
    /// fully again at the maximum speed; ends at 0.08 m with nothing grasped.
    fn homing(&mut self) -> Result<(), GripperError> {
        let speed = self.config.max_speed_m_s;
        self.is_grasped = false;
        self.travel(MAX_WIDTH_M, speed);
        let closed = self.blocked_at(0.0);
        self.travel(closed, speed);
        self.travel(MAX_WIDTH_M, speed);
        Ok(())
    }

    fn move_to(&mut self, width_m: f64, speed_m_s: f64) -> Result<(), GripperError> {
        check_width(width_m)?;
        check_speed(speed_m_s)?;
        let speed = self.clamp_speed(speed_m_s);
        self.is_grasped = false;
        let end = self.blocked_at(width_m);
        self.travel(end, speed);
        if end == width_m {
            Ok(())
        } else {
            Err(GripperError::Backend(format!(
                "move to {width_m} m unsuccessful: the fingers are blocked by an object at {end} m"
            )))
        }
    }

    fn grasp(&mut self, width_m: f64, speed_m_s: f64, force_n: f64, epsilon_inner_m: f64, epsilon_outer_m: f64) -> Result<bool, GripperError> {
        check_grasp(width_m, speed_m_s, force_n, epsilon_inner_m, epsilon_outer_m)?;
        let speed = self.clamp_speed(speed_m_s);
        // A grasp wider than the fingers first opens to `width` (no contact on the way).
        let target = if width_m > self.width_m {
            width_m
        } else {
            match self.config.empty_grasp {
                EmptyGrasp::CloseFully => 0.0,
                EmptyGrasp::StopAtTarget => width_m,
            }
        };
        let end = self.blocked_at(target);
        self.travel(end, speed);
        self.is_grasped = end >= width_m - epsilon_inner_m && end <= width_m + epsilon_outer_m;
        Ok(self.is_grasped)
    }

    /// Stops the fingers where they are and releases the grasp (no motion).
    fn stop(&mut self) -> Result<(), GripperError> {
        self.is_grasped = false;
        Ok(())
    }

    fn read_state(&mut self) -> Result<GripperState, GripperError> {
        Ok(GripperState { width_m: self.width_m, max_width_m: MAX_WIDTH_M, is_grasped: self.is_grasped })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    /// Records every requested sleep instead of sleeping.
    #[derive(Clone, Default)]
    struct Recorder(Arc<Mutex<Vec<Duration>>>);

    impl Sleeper for Recorder {
        fn sleep(&mut self, duration: Duration) {
            self.0.lock().unwrap().push(duration);
        }
    }

    impl Recorder {
        fn take(&self) -> Vec<Duration> {
            std::mem::take(&mut self.0.lock().unwrap())
        }
    }

    fn gripper(initial_width_m: f64) -> (SimGripper, Recorder) {
        let recorder = Recorder::default();
        let config = SimGripperConfig { initial_width_m, ..SimGripperConfig::default() };
        (SimGripper::with_sleeper(config, Box::new(recorder.clone())), recorder)
    }

    fn secs(d: &[Duration]) -> Vec<f64> {
        d.iter().map(Duration::as_secs_f64).collect()
    }

    fn state(g: &mut SimGripper) -> GripperState {
        g.read_state().unwrap()
    }

    fn assert_close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-9, "{a} != {b}");
    }

    #[test]
    fn gripper_is_send() {
        fn assert_send<T: Send>() {}
        assert_send::<SimGripper>();
        let boxed: Box<dyn GripperInterface> = Box::new(SimGripper::new(SimGripperConfig { time_scale: 0.0, ..Default::default() }));
        drop(boxed);
    }

    #[test]
    fn initial_state() {
        let (mut g, rec) = gripper(0.05);
        assert_eq!(state(&mut g), GripperState { width_m: 0.05, max_width_m: 0.08, is_grasped: false });
        assert!(rec.take().is_empty());
    }

    #[test]
    fn motion_time_is_distance_over_speed() {
        let (mut g, rec) = gripper(0.08);
        g.move_to(0.04, 0.05).unwrap(); // 0.04 m at 0.05 m/s
        g.move_to(0.07, 0.01).unwrap(); // 0.03 m at 0.01 m/s
        g.move_to(0.07, 0.1).unwrap(); // no motion, no sleep
        let slept = secs(&rec.take());
        assert_eq!(slept.len(), 2);
        assert_close(slept[0], 0.8);
        assert_close(slept[1], 3.0);
        assert_close(g.simulated_time().as_secs_f64(), 3.8);
        assert_eq!(state(&mut g), GripperState { width_m: 0.07, max_width_m: 0.08, is_grasped: false });
    }

    #[test]
    fn speed_is_clamped_to_the_maximum() {
        let (mut g, rec) = gripper(0.08);
        g.move_to(0.0, 5.0).unwrap(); // 0.08 m at 0.1 m/s, not 5 m/s
        assert_close(secs(&rec.take())[0], 0.8);
        g.move_to(0.08, f64::INFINITY).unwrap();
        assert_close(secs(&rec.take())[0], 0.8);
    }

    #[test]
    fn configured_max_speed_and_time_scale() {
        let rec = Recorder::default();
        let config = SimGripperConfig { max_speed_m_s: 0.05, time_scale: 0.5, ..SimGripperConfig::default() };
        let mut g = SimGripper::with_sleeper(config, Box::new(rec.clone()));
        g.move_to(0.03, 0.1).unwrap(); // 0.05 m at 0.05 m/s = 1 s simulated, 0.5 s slept
        assert_close(secs(&rec.take())[0], 0.5);
        assert_close(g.simulated_time().as_secs_f64(), 1.0);
    }

    #[test]
    fn time_scale_zero_never_sleeps() {
        let rec = Recorder::default();
        let config = SimGripperConfig { time_scale: 0.0, ..SimGripperConfig::default() };
        let mut g = SimGripper::with_sleeper(config, Box::new(rec.clone()));
        g.homing().unwrap();
        g.move_to(0.0, 0.1).unwrap();
        assert!(rec.take().is_empty());
        assert_close(g.simulated_time().as_secs_f64(), 2.4);
    }

    #[test]
    fn real_sleeper_takes_wall_time() {
        let config = SimGripperConfig { time_scale: 0.1, ..SimGripperConfig::default() };
        let mut g = SimGripper::new(config);
        let start = std::time::Instant::now();
        g.move_to(0.06, 0.1).unwrap(); // 0.2 s simulated, 20 ms slept
        assert!(start.elapsed() >= Duration::from_millis(20));
    }

    #[test]
    fn homing_opens_closes_and_opens() {
        let (mut g, rec) = gripper(0.03);
        g.set_object_width(None);
        assert!(g.grasp(0.0, 0.1, 20.0, 0.005, 0.005).unwrap());
        rec.take();
        g.homing().unwrap();
        // 0 -> 0.08 -> 0 -> 0.08 at 0.1 m/s
        assert_eq!(secs(&rec.take()).len(), 3);
        assert_close(g.simulated_time().as_secs_f64(), 0.3 + 2.4);
        assert_eq!(state(&mut g), GripperState { width_m: 0.08, max_width_m: 0.08, is_grasped: false });
    }

    #[test]
    fn homing_closes_onto_an_object() {
        let (mut g, rec) = gripper(0.08);
        g.set_object_width(Some(0.02));
        g.homing().unwrap();
        let slept = secs(&rec.take());
        assert_eq!(slept.len(), 2); // already open: close to 0.02, open again
        assert_close(slept[0], 0.6);
        assert_close(slept[1], 0.6);
        assert_close(state(&mut g).width_m, 0.08);
    }

    #[test]
    fn grasp_on_cloth_succeeds_and_stops_at_the_object() {
        let (mut g, rec) = gripper(0.08);
        g.set_object_width(Some(0.004));
        assert!(g.grasp(0.004, 0.05, 40.0, 0.003, 0.005).unwrap());
        assert_close(secs(&rec.take())[0], 0.076 / 0.05);
        assert_eq!(state(&mut g), GripperState { width_m: 0.004, max_width_m: 0.08, is_grasped: true });
    }

    #[test]
    fn grasp_fails_on_an_object_outside_the_band() {
        // Too wide: the fingers stop at 0.02, band [0.001, 0.009].
        let (mut g, _rec) = gripper(0.08);
        g.set_object_width(Some(0.02));
        assert!(!g.grasp(0.004, 0.1, 40.0, 0.003, 0.005).unwrap());
        let s = state(&mut g);
        assert_close(s.width_m, 0.02);
        assert!(!s.is_grasped);

        // Too thin: band [0.03, 0.04], object 0.01.
        let (mut g, _rec) = gripper(0.08);
        g.set_object_width(Some(0.01));
        assert!(!g.grasp(0.035, 0.1, 40.0, 0.005, 0.005).unwrap());
        assert_close(state(&mut g).width_m, 0.01);
        assert!(!state(&mut g).is_grasped);
    }

    #[test]
    fn empty_grasp_closes_fully_and_follows_the_band_rule() {
        let (mut g, rec) = gripper(0.08);
        // Missed cloth: closes to 0, outside [0.001, 0.009].
        assert!(!g.grasp(0.004, 0.1, 40.0, 0.003, 0.005).unwrap());
        assert_close(secs(&rec.take())[0], 0.8);
        assert_eq!(state(&mut g), GripperState { width_m: 0.0, max_width_m: 0.08, is_grasped: false });
        // The literal rule: 0 lies in [-0.001, 0.009], so an empty grasp "succeeds".
        g.move_to(0.08, 0.1).unwrap();
        assert!(g.grasp(0.004, 0.1, 40.0, 0.005, 0.005).unwrap());
        assert!(state(&mut g).is_grasped);
        g.move_to(0.08, 0.1).unwrap();
        assert!(g.grasp(0.0, 0.1, 40.0, 0.005, 0.005).unwrap());
        assert_eq!(state(&mut g).width_m, 0.0);
    }

    #[test]
    fn empty_grasp_stop_at_target() {
        let rec = Recorder::default();
        let config = SimGripperConfig { empty_grasp: EmptyGrasp::StopAtTarget, ..SimGripperConfig::default() };
        let mut g = SimGripper::with_sleeper(config, Box::new(rec.clone()));
        assert!(g.grasp(0.03, 0.1, 40.0, 0.0, 0.0).unwrap());
        assert_close(secs(&rec.take())[0], 0.5);
        assert_eq!(state(&mut g), GripperState { width_m: 0.03, max_width_m: 0.08, is_grasped: true });
        // An object still stops the fingers first.
        g.move_to(0.08, 0.1).unwrap();
        g.set_object_width(Some(0.05));
        assert!(!g.grasp(0.03, 0.1, 40.0, 0.005, 0.005).unwrap());
        assert_close(state(&mut g).width_m, 0.05);
    }

    #[test]
    fn grasp_wider_than_the_fingers_opens() {
        let (mut g, _rec) = gripper(0.01);
        g.set_object_width(Some(0.004)); // inside the fingers, not in the way of opening
        assert!(g.grasp(0.05, 0.1, 10.0, 0.0, 0.0).unwrap());
        assert_close(state(&mut g).width_m, 0.05);
    }

    #[test]
    fn an_object_wider_than_the_fingers_is_not_between_them() {
        let (mut g, _rec) = gripper(0.01);
        g.set_object_width(Some(0.03));
        assert!(g.grasp(0.0, 0.1, 10.0, 0.0, 0.001).unwrap());
        assert_eq!(state(&mut g).width_m, 0.0);
    }

    #[test]
    fn is_grasped_until_move_stop_or_homing() {
        let (mut g, _rec) = gripper(0.08);
        g.set_object_width(Some(0.004));
        let grasp = |g: &mut SimGripper| assert!(g.grasp(0.004, 0.1, 40.0, 0.003, 0.003).unwrap());

        grasp(&mut g);
        assert!(state(&mut g).is_grasped);
        assert!(state(&mut g).is_grasped, "reading the state keeps the grasp");
        g.stop().unwrap();
        assert_eq!(state(&mut g), GripperState { width_m: 0.004, max_width_m: 0.08, is_grasped: false });

        grasp(&mut g);
        g.move_to(0.06, 0.1).unwrap();
        assert_eq!(state(&mut g), GripperState { width_m: 0.06, max_width_m: 0.08, is_grasped: false });

        grasp(&mut g);
        g.homing().unwrap();
        assert_eq!(state(&mut g), GripperState { width_m: 0.08, max_width_m: 0.08, is_grasped: false });

        // A failed grasp clears a previous success.
        grasp(&mut g);
        g.set_object_width(Some(0.03));
        g.move_to(0.08, 0.1).unwrap();
        assert!(!g.grasp(0.004, 0.1, 40.0, 0.003, 0.003).unwrap());
        assert!(!state(&mut g).is_grasped);
    }

    #[test]
    fn move_closing_onto_an_object_is_unsuccessful() {
        let (mut g, rec) = gripper(0.08);
        g.set_object_width(Some(0.02));
        let err = g.move_to(0.0, 0.1).unwrap_err();
        assert_eq!(
            err.to_string(),
            "gripper: move to 0 m unsuccessful: the fingers are blocked by an object at 0.02 m"
        );
        assert_close(secs(&rec.take())[0], 0.6);
        assert_eq!(state(&mut g), GripperState { width_m: 0.02, max_width_m: 0.08, is_grasped: false });
        // Opening away from it is fine.
        g.move_to(0.07, 0.1).unwrap();
    }

    fn rejected(result: Result<impl std::fmt::Debug, GripperError>) -> (&'static str, f64, String) {
        match result.unwrap_err() {
            e @ GripperError::InvalidCommand { field, value, .. } => (field, value, e.to_string()),
            other => panic!("expected InvalidCommand, got {other:?}"),
        }
    }

    #[test]
    fn invalid_commands_are_rejected_with_precise_messages() {
        let (mut g, rec) = gripper(0.05);

        let (field, value, msg) = rejected(g.move_to(0.09, 0.1));
        assert_eq!((field, value), ("width_m", 0.09));
        assert_eq!(msg, "gripper command rejected: width_m = 0.09: expected a width in 0 ..= 0.08 m");

        let (field, value, _) = rejected(g.move_to(-0.001, 0.1));
        assert_eq!((field, value), ("width_m", -0.001));

        let (field, value, _) = rejected(g.move_to(f64::NAN, 0.1));
        assert_eq!(field, "width_m");
        assert!(value.is_nan());

        let (field, value, msg) = rejected(g.move_to(0.04, 0.0));
        assert_eq!((field, value), ("speed_m_s", 0.0));
        assert_eq!(msg, "gripper command rejected: speed_m_s = 0: expected a speed > 0 m/s (clamped to at most 0.1 m/s)");
        let (field, _, _) = rejected(g.move_to(0.04, -0.1));
        assert_eq!(field, "speed_m_s");
        let (field, _, _) = rejected(g.move_to(0.04, f64::NAN));
        assert_eq!(field, "speed_m_s");

        let (field, value, msg) = rejected(g.grasp(0.004, 0.1, 71.0, 0.005, 0.005));
        assert_eq!((field, value), ("force_n", 71.0));
        assert_eq!(msg, "gripper command rejected: force_n = 71: expected a force in 0 ..= 70 N");
        let (field, _, _) = rejected(g.grasp(0.004, 0.1, -1.0, 0.005, 0.005));
        assert_eq!(field, "force_n");
        let (field, _, _) = rejected(g.grasp(0.004, 0.1, f64::NAN, 0.005, 0.005));
        assert_eq!(field, "force_n");

        let (field, value, msg) = rejected(g.grasp(0.004, 0.1, 40.0, -0.001, 0.005));
        assert_eq!((field, value), ("epsilon_inner_m", -0.001));
        assert_eq!(msg, "gripper command rejected: epsilon_inner_m = -0.001: expected a tolerance >= 0 m");
        let (field, _, _) = rejected(g.grasp(0.004, 0.1, 40.0, 0.005, f64::NAN));
        assert_eq!(field, "epsilon_outer_m");

        // Argument order decides which field is named first.
        let (field, _, _) = rejected(g.grasp(0.1, -1.0, 100.0, -1.0, -1.0));
        assert_eq!(field, "width_m");
        let (field, _, _) = rejected(g.grasp(0.01, 0.0, 100.0, -1.0, -1.0));
        assert_eq!(field, "speed_m_s");

        // Boundaries are accepted; nothing moved or slept on the rejected calls.
        assert!(rec.take().is_empty());
        assert_eq!(state(&mut g), GripperState { width_m: 0.05, max_width_m: 0.08, is_grasped: false });
        g.move_to(0.08, 0.1).unwrap();
        g.move_to(0.0, 1e-3).unwrap();
        g.grasp(0.0, 0.1, 70.0, 0.0, 0.0).unwrap();
        g.grasp(0.08, 0.1, 0.0, 0.0, 0.0).unwrap();
    }

    #[test]
    #[should_panic(expected = "max_speed_m_s")]
    fn invalid_config_panics() {
        let _ = SimGripper::new(SimGripperConfig { max_speed_m_s: 0.2, ..SimGripperConfig::default() });
    }
}
