//! The robot's own checks (libfranka reflexes). They use the robot's limits, the
//! URDF values that are slightly wider than the planner's joint_limits.yaml (SPEC §4),
//! so a trajectory the safety layer accepted never trips them while tracked well.

use cell_contract::arm_faults;
use fr3_model::limits::{velocity_limits, DTAU_MAX, TAU_MAX, VELOCITY_ZERO_LOWER, VELOCITY_ZERO_UPPER};

/// The robot's position limits: where its velocity limit reaches zero.
pub const ROBOT_Q_LOWER: [f64; 7] = VELOCITY_ZERO_LOWER;
pub const ROBOT_Q_UPPER: [f64; 7] = VELOCITY_ZERO_UPPER;

/// Slack on the position-dependent velocity limit: at a standstill right at a
/// position limit the limit is 0 and sensor noise alone must not trip it.
const VELOCITY_TOLERANCE: f64 = 0.02;

/// Reflexes raised by commanding `tau` (gravity excluded) after `tau_previous` one
/// period `dt_s` earlier.
pub fn command_reflexes(tau: &[f64; 7], tau_previous: &[f64; 7], gravity: &[f64; 7], dt_s: f64) -> u32 {
    let mut bits = 0;
    for j in 0..7 {
        if !tau[j].is_finite() || (tau[j] + gravity[j]).abs() > TAU_MAX[j] {
            bits |= arm_faults::JOINT_TORQUE;
        }
        if !tau[j].is_finite() || (tau[j] - tau_previous[j]).abs() > DTAU_MAX[j] * dt_s {
            bits |= arm_faults::TORQUE_DISCONTINUITY;
        }
    }
    bits
}

/// Reflexes raised by the arm's motion state.
pub fn state_reflexes(q: &[f64; 7], dq: &[f64; 7]) -> u32 {
    let mut bits = 0;
    let (v_lower, v_upper) = velocity_limits(q);
    for j in 0..7 {
        if !(ROBOT_Q_LOWER[j]..=ROBOT_Q_UPPER[j]).contains(&q[j]) {
            bits |= arm_faults::JOINT_POSITION_LIMITS;
        }
        if dq[j] > v_upper[j] + VELOCITY_TOLERANCE || dq[j] < v_lower[j] - VELOCITY_TOLERANCE {
            bits |= arm_faults::JOINT_VELOCITY;
        }
    }
    bits
}

#[cfg(test)]
mod tests {
    use super::*;

    const READY: [f64; 7] = crate::sim::config::READY_POSE;

    #[test]
    fn a_torque_step_above_one_newton_metre_per_tick_trips_discontinuity() {
        let zero = [0.0; 7];
        let mut tau = [0.0; 7];
        tau[2] = 0.9;
        assert_eq!(command_reflexes(&tau, &zero, &zero, 1e-3), 0);
        tau[2] = 1.1;
        assert_eq!(command_reflexes(&tau, &zero, &zero, 1e-3), arm_faults::TORQUE_DISCONTINUITY);
    }

    #[test]
    fn torque_limit_counts_gravity() {
        let mut g = [0.0; 7];
        g[1] = 80.0;
        let mut tau = [0.0; 7];
        tau[1] = 8.0;
        assert_eq!(command_reflexes(&tau, &tau, &g, 1e-3), arm_faults::JOINT_TORQUE);
    }

    #[test]
    fn velocity_and_position_reflexes() {
        assert_eq!(state_reflexes(&READY, &[0.0; 7]), 0);
        let mut dq = [0.0; 7];
        dq[4] = 5.3;
        assert_eq!(state_reflexes(&READY, &dq), arm_faults::JOINT_VELOCITY);
        let mut q = READY;
        q[3] = -0.1;
        assert_ne!(state_reflexes(&q, &[0.0; 7]) & arm_faults::JOINT_POSITION_LIMITS, 0);
        assert_ne!(state_reflexes(&[f64::NAN; 7], &[0.0; 7]) & arm_faults::JOINT_POSITION_LIMITS, 0);
    }
}
