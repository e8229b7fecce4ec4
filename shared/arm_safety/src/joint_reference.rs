//! The desired joint state handed to the torque controller each tick.

use cell_contract::TrajectoryPoint;

/// Desired joint position (rad), velocity (rad/s) and acceleration (rad/s²), joint 1
/// first. Produced by [`crate::TrajectorySampler`] and [`crate::StopRamp`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointReference {
    /// Desired joint positions, rad.
    pub q: [f64; 7],
    /// Desired joint velocities, rad/s.
    pub dq: [f64; 7],
    /// Desired joint accelerations, rad/s².
    pub ddq: [f64; 7],
}

impl JointReference {
    /// Holding still at `q`: zero velocity and acceleration.
    pub const fn at_rest(q: [f64; 7]) -> Self {
        Self { q, dq: [0.0; 7], ddq: [0.0; 7] }
    }

    /// Whether every velocity and acceleration is exactly zero.
    pub fn is_at_rest(&self) -> bool {
        self.dq.iter().chain(self.ddq.iter()).all(|v| *v == 0.0)
    }
}

impl From<&TrajectoryPoint> for JointReference {
    fn from(p: &TrajectoryPoint) -> Self {
        Self { q: p.q, dq: p.dq, ddq: p.ddq }
    }
}
