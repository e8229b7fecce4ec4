//! [`FciGripper`]: the Franka Hand through franka-rs's `Gripper` (its own blocking TCP
//! session on port 1338, SPEC §4). Never call it from the real-time thread.
//!
//! Commands are validated exactly like [`crate::SimGripper`]'s (width 0 ..= 0.08 m,
//! speed > 0 clamped to 0.1 m/s, force 0 ..= 70 N, tolerances >= 0) before anything is
//! sent. The hand answers each command with success, "unsuccessful" (franka-rs
//! `Ok(false)`), failed or aborted: an unsuccessful `homing`/`move_to`/`stop` and every
//! failure are [`GripperError::Backend`]; an unsuccessful `grasp` is `Ok(false)`.

use franka::{FrankaError, Gripper};

use crate::gripper_interface::{GripperError, GripperInterface, GripperState};
use crate::sim_gripper::{check_grasp, check_speed, check_width, MAX_SPEED_M_S};

pub struct FciGripper {
    gripper: Gripper,
}

impl std::fmt::Debug for FciGripper {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FciGripper").field("server_version", &self.gripper.server_version()).finish()
    }
}

// `GripperInterface: Send`: franka-rs's `Gripper` must stay `Send`.
const _: fn() = || {
    fn assert_send<T: Send>() {}
    assert_send::<FciGripper>();
};

impl FciGripper {
    /// Connects to the hand of the robot at `address` (e.g. `"172.16.0.2"`).
    pub fn connect(address: &str) -> Result<Self, GripperError> {
        let gripper = Gripper::new(address).map_err(|e| gripper_error(&format!("connect to {address}"), e))?;
        Ok(Self { gripper })
    }
}

fn gripper_error(context: &str, e: FrankaError) -> GripperError {
    GripperError::Backend(format!("{context}: {e}"))
}

fn expect_success(command: &str, result: Result<bool, FrankaError>) -> Result<(), GripperError> {
    match result {
        Ok(true) => Ok(()),
        Ok(false) => Err(GripperError::Backend(format!("{command} unsuccessful"))),
        Err(e) => Err(gripper_error(command, e)),
    }
}

impl GripperInterface for FciGripper {
    fn homing(&mut self) -> Result<(), GripperError> {
        expect_success("homing", self.gripper.homing())
    }

    fn move_to(&mut self, width_m: f64, speed_m_s: f64) -> Result<(), GripperError> {
        check_width(width_m)?;
        check_speed(speed_m_s)?;
        let speed = speed_m_s.min(MAX_SPEED_M_S);
        expect_success(&format!("move to {width_m} m"), self.gripper.move_gripper(width_m, speed))
    }

    fn grasp(&mut self, width_m: f64, speed_m_s: f64, force_n: f64, epsilon_inner_m: f64, epsilon_outer_m: f64) -> Result<bool, GripperError> {
        check_grasp(width_m, speed_m_s, force_n, epsilon_inner_m, epsilon_outer_m)?;
        let speed = speed_m_s.min(MAX_SPEED_M_S);
        self.gripper
            .grasp(width_m, speed, force_n, epsilon_inner_m, epsilon_outer_m)
            .map_err(|e| gripper_error(&format!("grasp at {width_m} m"), e))
    }

    fn stop(&mut self) -> Result<(), GripperError> {
        expect_success("stop", self.gripper.stop())
    }

    /// Waits for the hand's next state datagram (franka-rs drains stale ones first).
    fn read_state(&mut self) -> Result<GripperState, GripperError> {
        let state = self.gripper.read_once().map_err(|e| gripper_error("read state", e))?;
        Ok(GripperState { width_m: state.width, max_width_m: state.max_width, is_grasped: state.is_grasped })
    }
}
