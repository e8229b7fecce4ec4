//! FR3 joint limits (SPEC §4, franka_description `joint_limits.yaml`, libfranka).
//!
//! The position limits here are the ones the planner must respect; `fr3.urdf` carries
//! slightly wider values (2.7501, 1.7918, ...) that mark where the robot's own
//! position-dependent velocity limits reach zero, see [`velocity_limits`].

use crate::Joints;

/// Lower joint position limits, rad (`joint_limits.yaml`).
pub const Q_LOWER: Joints = [-2.7437, -1.7837, -2.9007, -3.0421, -2.8065, 0.5445, -3.0159];
/// Upper joint position limits, rad (`joint_limits.yaml`).
pub const Q_UPPER: Joints = [2.7437, 1.7837, 2.9007, -0.1518, 2.8065, 4.5169, 3.0159];
/// Maximum joint velocity magnitude, rad/s.
pub const DQ_MAX: Joints = [2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26];
/// Maximum joint acceleration magnitude, rad/s².
pub const DDQ_MAX: Joints = [10.0; 7];
/// Maximum joint jerk magnitude, rad/s³.
pub const DDDQ_MAX: Joints = [5000.0; 7];
/// Maximum joint torque magnitude, Nm.
pub const TAU_MAX: Joints = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0];
/// Maximum joint torque rate magnitude, Nm/s (exceeding it raises
/// `controller_torque_discontinuity`).
pub const DTAU_MAX: Joints = [1000.0; 7];

/// Velocity offset `c` of the position-dependent velocity limit, rad/s
/// (`velocity_offset` in `fr3.urdf`).
pub const VELOCITY_OFFSET: Joints = [0.30, 0.20, 0.20, 0.30, 0.35, 0.35, 0.35];
/// Gain `k` of the position-dependent velocity limit, rad/s²: twice the URDF's
/// `deceleration_limit`, because stopping from `v` at deceleration `d` takes
/// `v² / (2 d)` of travel.
pub const VELOCITY_GAIN: Joints = [12.0, 5.17, 7.0, 8.0, 34.0, 11.0, 34.0];
/// Position at which the upper velocity limit reaches zero (the URDF upper limit), rad.
pub const VELOCITY_ZERO_UPPER: Joints = [2.7501, 1.7918, 2.9065, -0.1458, 2.8101, 4.5205, 3.0196];
/// Position at which the lower velocity limit reaches zero (the URDF lower limit), rad.
/// Mirror of [`VELOCITY_ZERO_UPPER`] except joints 4 and 6, whose ranges are not
/// symmetric about zero.
pub const VELOCITY_ZERO_LOWER: Joints = [
    -2.7501, -1.7918, -2.9065, -3.0481, -2.8101, 0.54092, -3.0196,
];

/// Whether every joint of `q` lies in `[Q_LOWER, Q_UPPER]` (inclusive; NaN is outside).
pub fn within_position_limits(q: &Joints) -> bool {
    q.iter()
        .zip(Q_LOWER.iter().zip(Q_UPPER.iter()))
        .all(|(v, (lo, hi))| (*lo..=*hi).contains(v))
}

/// Position-dependent joint velocity limits `(lower, upper)` at `q`, rad/s.
///
/// `upper = min(v_max, max(0, -c + sqrt(max(0, k (a_up - q)))))` and
/// `lower = -min(v_max, max(0, -c + sqrt(max(0, k (q - a_low)))))`: the speed from
/// which the joint can still stop before `a_up` (`a_low`) at the FR3's deceleration,
/// minus a margin `c`. Always `lower <= 0 <= upper`.
pub fn velocity_limits(q: &Joints) -> (Joints, Joints) {
    let mut lower = [0.0; 7];
    let mut upper = [0.0; 7];
    for j in 0..7 {
        upper[j] = stopping_speed(j, VELOCITY_ZERO_UPPER[j] - q[j]);
        lower[j] = -stopping_speed(j, q[j] - VELOCITY_ZERO_LOWER[j]);
    }
    (lower, upper)
}

/// The admissible speed of joint `j` with `room` radians left before its stop.
fn stopping_speed(j: usize, room: f64) -> f64 {
    let braking = (VELOCITY_GAIN[j] * room).max(0.0).sqrt();
    // `f64::max` returns the non-NaN operand, so a NaN position yields a zero limit
    // (stand still) instead of a NaN that would poison a downstream clamp.
    (braking - VELOCITY_OFFSET[j]).max(0.0).min(DQ_MAX[j])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn position_limits_are_inclusive_and_reject_nan() {
        assert!(within_position_limits(&Q_LOWER));
        assert!(within_position_limits(&Q_UPPER));
        let mut q = Q_UPPER;
        q[3] += 1e-9;
        assert!(!within_position_limits(&q));
        let mut q = Q_LOWER;
        q[6] = f64::NAN;
        assert!(!within_position_limits(&q));
    }

    #[test]
    fn velocity_limits_saturate_mid_range_and_keep_sign() {
        let mid: Joints = core::array::from_fn(|j| 0.5 * (Q_LOWER[j] + Q_UPPER[j]));
        let (lo, hi) = velocity_limits(&mid);
        for j in 0..7 {
            assert_eq!(hi[j], DQ_MAX[j], "joint {}", j + 1);
            assert_eq!(lo[j], -DQ_MAX[j], "joint {}", j + 1);
        }
        // Past the stop the limit must not go the wrong way (no NaN, no negative upper).
        let beyond: Joints = core::array::from_fn(|j| VELOCITY_ZERO_UPPER[j] + 0.1);
        let (lo, hi) = velocity_limits(&beyond);
        for j in 0..7 {
            assert_eq!(hi[j], 0.0);
            assert!(lo[j] < 0.0);
        }
    }

    #[test]
    fn velocity_limit_matches_hand_evaluated_formula() {
        // Joint 2, 0.05 rad below its URDF upper stop: sqrt(5.17 * 0.05) - 0.2.
        let mut q = [0.0; 7];
        q[3] = -1.5;
        q[5] = 2.0;
        q[1] = 1.7918 - 0.05;
        let (_, hi) = velocity_limits(&q);
        assert!((hi[1] - ((5.17f64 * 0.05).sqrt() - 0.2)).abs() < 1e-12);
        // Joint 6, 0.1 rad above its lower stop 0.54092: -(sqrt(11 * 0.1) - 0.35).
        q[5] = 0.54092 + 0.1;
        let (lo, _) = velocity_limits(&q);
        assert!((lo[5] + ((11.0f64 * 0.1).sqrt() - 0.35)).abs() < 1e-12);
    }
}
