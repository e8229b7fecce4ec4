//! Validation of a joint trajectory against the FR3's limits before it is executed.
//!
//! The planner runs this on what it is about to publish and the torque loop runs it
//! again on receipt, with the same code, so "the planner said it was fine" is never
//! the only line of defence. Every comparison is written so that NaN fails it
//! (`!(x <= limit)` rather than `x > limit`), even though non-finite values are
//! rejected up front: a NaN that slipped through must reject, not pass.

use core::fmt;

use cell_contract::TrajectoryPoint;
use fr3_model::limits::{velocity_limits, DDDQ_MAX, DDQ_MAX, DQ_MAX, Q_LOWER, Q_UPPER};

use crate::num_fmt::Num;

/// How far the first point's time may be from 0, s (float noise of a planner that
/// computes times as `i * dt` with an offset subtracted).
pub const START_TIME_TOLERANCE_S: f64 = 1e-9;
/// Largest final velocity magnitude that still counts as "at rest", rad/s.
pub const END_VELOCITY_TOLERANCE_RAD_S: f64 = 1e-6;
/// Largest final acceleration magnitude that still counts as "at rest", rad/s².
pub const END_ACCELERATION_TOLERANCE_RAD_S2: f64 = 1e-3;

/// Checks a trajectory against the FR3 limits (SPEC §4) and against the arm's current
/// state. All tolerances are absolute, per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryCheck {
    /// Largest |q(0) - q_now| per joint, rad (default 0.01). A trajectory must start
    /// where the arm is: the sampler would otherwise command a step.
    pub start_position_tolerance_rad: f64,
    /// Largest |dq(0) - dq_now| per joint, rad/s (default 0.05).
    pub start_velocity_tolerance_rad_s: f64,
    /// Fraction of each FR3 velocity, acceleration and jerk limit that is allowed, in
    /// (0, 1] (default 1.0). Position limits are never scaled: they are a range, not a
    /// magnitude, and the robot checks them exactly.
    pub limit_margin: f64,
    /// Largest position inconsistency between consecutive points,
    /// `|q[i+1] - q[i] - (dq[i] + dq[i+1])/2 · dt|`, rad (default 1e-3).
    ///
    /// The trapezoid rule is exact to `dt³/12 · |jerk|`: 4e-4 rad for 10 ms sampling
    /// at the full 5000 rad/s³, so a smooth trajectory within limits always passes.
    pub continuity_tolerance_rad: f64,
    /// Largest velocity inconsistency between consecutive points,
    /// `|dq[i+1] - dq[i] - (ddq[i] + ddq[i+1])/2 · dt|`, rad/s (default 1e-2).
    ///
    /// Smooth (spline, quintic) trajectories are exact to `dt³/12 · |snap|`, below 1e-3
    /// rad/s at 10 ms sampling for any snap under 1e4 rad/s⁴. 1e-2 rad/s still catches
    /// accelerations that are off by 2 rad/s² at one 10 ms point, which would otherwise
    /// make the quintic interpolation between points overshoot its acceleration.
    pub velocity_continuity_tolerance_rad_s: f64,
}

impl Default for TrajectoryCheck {
    fn default() -> Self {
        Self {
            start_position_tolerance_rad: 0.01,
            start_velocity_tolerance_rad_s: 0.05,
            limit_margin: 1.0,
            continuity_tolerance_rad: 1e-3,
            velocity_continuity_tolerance_rad_s: 1e-2,
        }
    }
}

/// Why a trajectory was rejected. Points are 0-based indices into the slice; joints
/// are 1-based, as on the robot. Pairwise checks report the later point of the pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrajectoryRejection {
    /// A [`TrajectoryCheck`] parameter is non-finite or out of range, so nothing can be
    /// judged (a NaN margin would otherwise make every comparison pass).
    InvalidConfig {
        /// The parameter's name.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// No points at all.
    Empty,
    /// A NaN or infinite value.
    NonFinite {
        /// Point index.
        point: usize,
        /// `time_from_start_s`, `q`, `dq` or `ddq`.
        field: &'static str,
        /// 1-based joint, `None` for `time_from_start_s`.
        joint: Option<usize>,
    },
    /// The first point is not at time 0.
    StartTime {
        /// Its `time_from_start_s`.
        time: f64,
    },
    /// A point's time is not strictly after its predecessor's.
    Timing {
        /// Point index.
        point: usize,
        /// Its `time_from_start_s`.
        time: f64,
        /// The previous point's `time_from_start_s`.
        previous: f64,
    },
    /// The first point is not the arm's current state.
    StartMismatch {
        /// 1-based joint.
        joint: usize,
        /// `q` or `dq`.
        field: &'static str,
        /// The first point's value.
        trajectory: f64,
        /// The arm's current value.
        actual: f64,
        /// The allowed difference.
        tolerance: f64,
    },
    /// A position outside `[Q_LOWER, Q_UPPER]`.
    PositionLimit {
        /// Point index.
        point: usize,
        /// 1-based joint.
        joint: usize,
        /// The position, rad.
        value: f64,
        /// Lower limit, rad.
        lower: f64,
        /// Upper limit, rad.
        upper: f64,
    },
    /// A velocity outside the (margin-scaled) FR3 velocity limits at that position.
    VelocityLimit {
        /// Point index.
        point: usize,
        /// 1-based joint.
        joint: usize,
        /// The velocity, rad/s.
        value: f64,
        /// Lower limit, rad/s (margin applied).
        lower: f64,
        /// Upper limit, rad/s (margin applied).
        upper: f64,
        /// The joint position the limit was evaluated at, rad.
        q: f64,
        /// Whether the violated bound is the position-dependent one (tighter than
        /// `DQ_MAX` near a joint limit) rather than `DQ_MAX` itself.
        position_dependent: bool,
    },
    /// |ddq| above `DDQ_MAX · limit_margin`.
    AccelerationLimit {
        /// Point index.
        point: usize,
        /// 1-based joint.
        joint: usize,
        /// The acceleration, rad/s².
        value: f64,
        /// The allowed magnitude, rad/s².
        limit: f64,
    },
    /// `|ddq[i] - ddq[i-1]| / dt` above `DDDQ_MAX · limit_margin`.
    JerkLimit {
        /// Index of the later point of the pair.
        point: usize,
        /// 1-based joint.
        joint: usize,
        /// The finite-difference jerk magnitude, rad/s³.
        value: f64,
        /// The allowed magnitude, rad/s³.
        limit: f64,
    },
    /// Positions inconsistent with velocities (`field` = `q`, error in rad) or
    /// velocities inconsistent with accelerations (`field` = `dq`, error in rad/s).
    Discontinuity {
        /// Index of the later point of the pair.
        point: usize,
        /// 1-based joint.
        joint: usize,
        /// `q` or `dq`.
        field: &'static str,
        /// Signed difference between the actual and the integrated change.
        error: f64,
        /// The allowed magnitude.
        tolerance: f64,
    },
    /// The last point is moving, so the arm could not hold there.
    NotAtRest {
        /// Index of the last point.
        point: usize,
        /// 1-based joint.
        joint: usize,
        /// Its velocity, rad/s.
        dq: f64,
        /// Its acceleration, rad/s².
        ddq: f64,
    },
}

impl TrajectoryRejection {
    /// The index of the offending point, for the rejections that have one.
    pub fn point(&self) -> Option<usize> {
        use TrajectoryRejection::*;
        match *self {
            NonFinite { point, .. }
            | Timing { point, .. }
            | PositionLimit { point, .. }
            | VelocityLimit { point, .. }
            | AccelerationLimit { point, .. }
            | JerkLimit { point, .. }
            | Discontinuity { point, .. }
            | NotAtRest { point, .. } => Some(point),
            InvalidConfig { .. } | Empty | StartTime { .. } | StartMismatch { .. } => None,
        }
    }
}

impl fmt::Display for TrajectoryRejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use TrajectoryRejection::*;
        match *self {
            InvalidConfig { field, value } => {
                write!(f, "invalid trajectory check parameter {field} = {}", Num(value))
            }
            Empty => f.write_str("trajectory has no points"),
            NonFinite { point, field, joint: Some(joint) } => {
                write!(f, "point {point}, joint {joint}: {field} is not finite")
            }
            NonFinite { point, field, joint: None } => write!(f, "point {point}: {field} is not finite"),
            StartTime { time } => write!(f, "point 0: time {} s, must be 0", Num(time)),
            Timing { point, time, previous } => write!(
                f,
                "point {point}: time {} s is not after the previous point's {} s",
                Num(time),
                Num(previous)
            ),
            StartMismatch { joint, field, trajectory, actual, tolerance } => write!(
                f,
                "joint {joint}: trajectory starts at {field} = {}, the arm is at {} (tolerance {}): \
                 a trajectory must start at the current state",
                Num(trajectory),
                Num(actual),
                Num(tolerance)
            ),
            PositionLimit { point, joint, value, lower, upper } => write!(
                f,
                "point {point}, joint {joint}: position {} rad outside [{}, {}] (FR3 joint limit)",
                Num(value),
                Num(lower),
                Num(upper)
            ),
            VelocityLimit { point, joint, value, lower, upper, q, position_dependent } => {
                write!(
                    f,
                    "point {point}, joint {joint}: velocity {} rad/s outside [{}, {}] ",
                    Num(value),
                    Num(lower),
                    Num(upper)
                )?;
                if position_dependent {
                    write!(f, "(position-dependent FR3 limit at q = {})", Num(q))
                } else {
                    f.write_str("(FR3 maximum joint velocity)")
                }
            }
            AccelerationLimit { point, joint, value, limit } => write!(
                f,
                "point {point}, joint {joint}: acceleration {} rad/s^2 exceeds {} rad/s^2",
                Num(value),
                Num(limit)
            ),
            JerkLimit { point, joint, value, limit } => write!(
                f,
                "point {point}, joint {joint}: jerk {} rad/s^3 since the previous point exceeds {} rad/s^3",
                Num(value),
                Num(limit)
            ),
            Discontinuity { point, joint, field, error, tolerance } => {
                let (what, unit) = if field == "q" {
                    ("position jump: q inconsistent with dq", "rad")
                } else {
                    ("velocity jump: dq inconsistent with ddq", "rad/s")
                };
                write!(
                    f,
                    "point {point}, joint {joint}: {what} by {} {unit} since the previous point (tolerance {})",
                    Num(error),
                    Num(tolerance)
                )
            }
            NotAtRest { point, joint, dq, ddq } => write!(
                f,
                "point {point} (last), joint {joint}: not at rest (dq = {} rad/s, ddq = {} rad/s^2); \
                 a trajectory must end at rest",
                Num(dq),
                Num(ddq)
            ),
        }
    }
}

impl core::error::Error for TrajectoryRejection {}

impl TrajectoryCheck {
    /// Accepts `points` only if the arm can execute them from its current state
    /// (`q_now`, `dq_now`) within the FR3 limits and hold at the end.
    ///
    /// Checks run in this order and the first failure is returned: parameters; empty;
    /// every value finite and times `0, t1 < t2 < ...`; start state; then point by point
    /// position, velocity and acceleration limits followed by the jerk and continuity
    /// of the pair ending at that point; finally rest at the end. O(n), no allocation.
    pub fn check(
        &self,
        points: &[TrajectoryPoint],
        q_now: &[f64; 7],
        dq_now: &[f64; 7],
    ) -> Result<(), TrajectoryRejection> {
        self.validate()?;
        let Some(first) = points.first() else {
            return Err(TrajectoryRejection::Empty);
        };

        // Structure first: everything after this relies on finite values and dt > 0.
        let mut previous_time = 0.0;
        for (i, p) in points.iter().enumerate() {
            check_finite(i, p)?;
            let t = p.time_from_start_s;
            if i == 0 {
                if !(t.abs() <= START_TIME_TOLERANCE_S) {
                    return Err(TrajectoryRejection::StartTime { time: t });
                }
            } else if !(t > previous_time) {
                return Err(TrajectoryRejection::Timing { point: i, time: t, previous: previous_time });
            }
            previous_time = t;
        }

        self.check_start(first, q_now, dq_now)?;

        let mut previous: Option<&TrajectoryPoint> = None;
        for (i, p) in points.iter().enumerate() {
            self.check_point(i, p)?;
            if let Some(prev) = previous {
                self.check_pair(i, prev, p)?;
            }
            previous = Some(p);
        }

        let last_index = points.len() - 1;
        if let Some(last) = points.last() {
            for j in 0..7 {
                if !(last.dq[j].abs() <= END_VELOCITY_TOLERANCE_RAD_S
                    && last.ddq[j].abs() <= END_ACCELERATION_TOLERANCE_RAD_S2)
                {
                    return Err(TrajectoryRejection::NotAtRest {
                        point: last_index,
                        joint: j + 1,
                        dq: last.dq[j],
                        ddq: last.ddq[j],
                    });
                }
            }
        }
        Ok(())
    }

    fn validate(&self) -> Result<(), TrajectoryRejection> {
        let non_negative = [
            ("start_position_tolerance_rad", self.start_position_tolerance_rad),
            ("start_velocity_tolerance_rad_s", self.start_velocity_tolerance_rad_s),
            ("continuity_tolerance_rad", self.continuity_tolerance_rad),
            ("velocity_continuity_tolerance_rad_s", self.velocity_continuity_tolerance_rad_s),
        ];
        for (field, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(TrajectoryRejection::InvalidConfig { field, value });
            }
        }
        // Above 1 would allow more than the robot does; 0 or less would reject all.
        if !(self.limit_margin > 0.0 && self.limit_margin <= 1.0) {
            return Err(TrajectoryRejection::InvalidConfig { field: "limit_margin", value: self.limit_margin });
        }
        Ok(())
    }

    fn check_start(
        &self,
        first: &TrajectoryPoint,
        q_now: &[f64; 7],
        dq_now: &[f64; 7],
    ) -> Result<(), TrajectoryRejection> {
        let fields = [
            ("q", &first.q, q_now, self.start_position_tolerance_rad),
            ("dq", &first.dq, dq_now, self.start_velocity_tolerance_rad_s),
        ];
        for (field, trajectory, actual, tolerance) in fields {
            for j in 0..7 {
                // A non-finite measured state fails here too (NaN is never <= tolerance).
                if !((trajectory[j] - actual[j]).abs() <= tolerance) {
                    return Err(TrajectoryRejection::StartMismatch {
                        joint: j + 1,
                        field,
                        trajectory: trajectory[j],
                        actual: actual[j],
                        tolerance,
                    });
                }
            }
        }
        Ok(())
    }

    fn check_point(&self, i: usize, p: &TrajectoryPoint) -> Result<(), TrajectoryRejection> {
        let margin = self.limit_margin;
        // Position first: the velocity limit is only meaningful inside the range.
        for j in 0..7 {
            if !(Q_LOWER[j] <= p.q[j] && p.q[j] <= Q_UPPER[j]) {
                return Err(TrajectoryRejection::PositionLimit {
                    point: i,
                    joint: j + 1,
                    value: p.q[j],
                    lower: Q_LOWER[j],
                    upper: Q_UPPER[j],
                });
            }
        }
        let (lower_pd, upper_pd) = velocity_limits(&p.q);
        for j in 0..7 {
            // fr3_model already caps at DQ_MAX; capping again keeps this check correct
            // should the model ever return the raw braking curve.
            let lower = lower_pd[j].max(-DQ_MAX[j]) * margin;
            let upper = upper_pd[j].min(DQ_MAX[j]) * margin;
            let v = p.dq[j];
            if !(lower <= v && v <= upper) {
                let position_dependent = if v > 0.0 { upper_pd[j] < DQ_MAX[j] } else { lower_pd[j] > -DQ_MAX[j] };
                return Err(TrajectoryRejection::VelocityLimit {
                    point: i,
                    joint: j + 1,
                    value: v,
                    lower,
                    upper,
                    q: p.q[j],
                    position_dependent,
                });
            }
        }
        for j in 0..7 {
            let limit = DDQ_MAX[j] * margin;
            if !(p.ddq[j].abs() <= limit) {
                return Err(TrajectoryRejection::AccelerationLimit { point: i, joint: j + 1, value: p.ddq[j], limit });
            }
        }
        Ok(())
    }

    fn check_pair(&self, i: usize, a: &TrajectoryPoint, b: &TrajectoryPoint) -> Result<(), TrajectoryRejection> {
        // dt > 0 and finite: times were checked strictly increasing and finite.
        let dt = b.time_from_start_s - a.time_from_start_s;
        for j in 0..7 {
            let limit = DDDQ_MAX[j] * self.limit_margin;
            let jerk = (b.ddq[j] - a.ddq[j]).abs() / dt;
            if !(jerk <= limit) {
                return Err(TrajectoryRejection::JerkLimit { point: i, joint: j + 1, value: jerk, limit });
            }
        }
        for j in 0..7 {
            let error = b.q[j] - a.q[j] - 0.5 * (a.dq[j] + b.dq[j]) * dt;
            let tolerance = self.continuity_tolerance_rad;
            if !(error.abs() <= tolerance) {
                return Err(TrajectoryRejection::Discontinuity { point: i, joint: j + 1, field: "q", error, tolerance });
            }
        }
        for j in 0..7 {
            let error = b.dq[j] - a.dq[j] - 0.5 * (a.ddq[j] + b.ddq[j]) * dt;
            let tolerance = self.velocity_continuity_tolerance_rad_s;
            if !(error.abs() <= tolerance) {
                return Err(TrajectoryRejection::Discontinuity { point: i, joint: j + 1, field: "dq", error, tolerance });
            }
        }
        Ok(())
    }
}

fn check_finite(i: usize, p: &TrajectoryPoint) -> Result<(), TrajectoryRejection> {
    if !p.time_from_start_s.is_finite() {
        return Err(TrajectoryRejection::NonFinite { point: i, field: "time_from_start_s", joint: None });
    }
    for (field, values) in [("q", &p.q), ("dq", &p.dq), ("ddq", &p.ddq)] {
        if let Some(j) = values.iter().position(|v| !v.is_finite()) {
            return Err(TrajectoryRejection::NonFinite { point: i, field, joint: Some(j + 1) });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const HOME: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

    fn hold(n: usize, dt: f64) -> Vec<TrajectoryPoint> {
        (0..n)
            .map(|i| TrajectoryPoint { time_from_start_s: i as f64 * dt, q: HOME, dq: [0.0; 7], ddq: [0.0; 7] })
            .collect()
    }

    #[test]
    fn a_hold_trajectory_passes() {
        assert_eq!(TrajectoryCheck::default().check(&hold(5, 0.01), &HOME, &[0.0; 7]), Ok(()));
        assert_eq!(TrajectoryCheck::default().check(&hold(1, 0.01), &HOME, &[0.0; 7]), Ok(()));
    }

    #[test]
    fn nan_or_out_of_range_config_rejects_instead_of_passing() {
        let points = hold(3, 0.01);
        for margin in [f64::NAN, 0.0, -1.0, 1.5, f64::INFINITY] {
            let check = TrajectoryCheck { limit_margin: margin, ..Default::default() };
            assert!(matches!(
                check.check(&points, &HOME, &[0.0; 7]),
                Err(TrajectoryRejection::InvalidConfig { field: "limit_margin", .. })
            ));
        }
        let check = TrajectoryCheck { continuity_tolerance_rad: f64::NAN, ..Default::default() };
        assert!(matches!(check.check(&points, &HOME, &[0.0; 7]), Err(TrajectoryRejection::InvalidConfig { .. })));
    }

    #[test]
    fn non_finite_current_state_is_a_start_mismatch() {
        let mut q_now = HOME;
        q_now[2] = f64::NAN;
        assert!(matches!(
            TrajectoryCheck::default().check(&hold(3, 0.01), &q_now, &[0.0; 7]),
            Err(TrajectoryRejection::StartMismatch { joint: 3, field: "q", .. })
        ));
    }

    #[test]
    fn non_finite_time_names_no_joint() {
        let mut points = hold(3, 0.01);
        points[2].time_from_start_s = f64::INFINITY;
        let err = TrajectoryCheck::default().check(&points, &HOME, &[0.0; 7]).unwrap_err();
        assert_eq!(err, TrajectoryRejection::NonFinite { point: 2, field: "time_from_start_s", joint: None });
        assert_eq!(err.to_string(), "point 2: time_from_start_s is not finite");
    }

    #[test]
    fn first_time_must_be_zero() {
        let mut points = hold(3, 0.01);
        for p in &mut points {
            p.time_from_start_s += 0.01;
        }
        assert!(matches!(
            TrajectoryCheck::default().check(&points, &HOME, &[0.0; 7]),
            Err(TrajectoryRejection::StartTime { .. })
        ));
    }

    #[test]
    fn velocity_message_names_point_joint_value_and_limit() {
        let err = TrajectoryRejection::VelocityLimit {
            point: 12,
            joint: 4,
            value: 2.9,
            lower: -2.62,
            upper: 2.62,
            q: -0.2,
            position_dependent: true,
        };
        assert_eq!(
            err.to_string(),
            "point 12, joint 4: velocity 2.9 rad/s outside [-2.62, 2.62] (position-dependent FR3 limit at q = -0.2)"
        );
    }

    #[test]
    fn tiny_time_steps_do_not_overflow_into_acceptance() {
        // dt of 1e-300 turns any acceleration change into an infinite jerk: rejected.
        let mut points = hold(2, 1e-300);
        points[1].ddq[0] = 1e-3;
        assert!(matches!(
            TrajectoryCheck::default().check(&points, &HOME, &[0.0; 7]),
            Err(TrajectoryRejection::JerkLimit { point: 1, joint: 1, .. })
        ));
    }

    #[test]
    fn velocity_within_limits_but_beyond_margin_is_rejected() {
        let mut points = hold(2, 0.01);
        // A consistent ramp is not needed: the velocity check runs before continuity.
        points[0].dq[0] = 2.0;
        let check = TrajectoryCheck { limit_margin: 0.5, start_velocity_tolerance_rad_s: 10.0, ..Default::default() };
        match check.check(&points, &HOME, &[0.0; 7]) {
            Err(TrajectoryRejection::VelocityLimit { point: 0, joint: 1, upper, position_dependent: false, .. }) => {
                assert!((upper - 1.31).abs() < 1e-12)
            }
            other => panic!("{other:?}"),
        }
    }
}
