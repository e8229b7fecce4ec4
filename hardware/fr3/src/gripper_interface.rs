//! The Franka Hand's blocking interface (libfranka `Gripper`): each call returns when
//! the motion ends, so it never runs on the real-time thread.

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GripperState {
    pub width_m: f64,
    pub max_width_m: f64,
    /// An object is held between the fingers (the last grasp succeeded).
    pub is_grasped: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum GripperError {
    #[error("gripper: {0}")]
    Backend(String),
    #[error("gripper command rejected: {field} = {value}: expected {expected}")]
    InvalidCommand { field: &'static str, value: f64, expected: &'static str },
}

pub trait GripperInterface: Send {
    /// Calibrates the maximum width by opening and closing the fingers.
    fn homing(&mut self) -> Result<(), GripperError>;
    /// Moves the fingers to `width_m` at `speed_m_s`.
    fn move_to(&mut self, width_m: f64, speed_m_s: f64) -> Result<(), GripperError>;
    /// Closes to `width_m` at `speed_m_s` with `force_n`; true when an object's width
    /// ended within `width_m - epsilon_inner ..= width_m + epsilon_outer`.
    fn grasp(&mut self, width_m: f64, speed_m_s: f64, force_n: f64, epsilon_inner_m: f64, epsilon_outer_m: f64) -> Result<bool, GripperError>;
    /// Stops the current motion (releases a grasp).
    fn stop(&mut self) -> Result<(), GripperError>;
    fn read_state(&mut self) -> Result<GripperState, GripperError>;
}
