//! The waypoint path as a trajectory: a rest-to-rest quintic per edge, each slowed
//! to `limit_fraction` of the FR3 velocity, acceleration and jerk limits, then
//! checked by the torque loop's own [`TrajectoryCheck`]. An edge whose samples break
//! that fraction of the position-dependent velocity limit (near a joint limit the
//! FR3 allows less) is slowed further until the whole trajectory passes.
//!
//! Rest-to-rest keeps the motion exactly on the checked straight edges, so the
//! collision guarantee of [`crate::MotionChecker`] carries over unchanged; the price
//! is a stop at every waypoint, which shortcutting keeps few.

use arm_control::point_to_point::{append_quintic, quintic_duration_s};
use arm_safety::{TrajectoryCheck, TrajectoryRejection};
use cell_contract::{TrajectoryPoint, MAX_TRAJECTORY_POINTS};
use fr3_model::Joints;

#[derive(Debug, Clone, PartialEq)]
pub enum TimingFailure {
    /// The check still rejects after slowing down (the rejection says why).
    Rejected(TrajectoryRejection),
    /// More points than one trajectory message holds.
    TooLong { points: usize },
}

impl std::fmt::Display for TimingFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TimingFailure::Rejected(r) => write!(f, "no trajectory within the FR3 limits: {r}"),
            TimingFailure::TooLong { points } => {
                write!(f, "the motion needs {points} points, more than the {MAX_TRAJECTORY_POINTS} of one trajectory message")
            }
        }
    }
}

/// Sampled every `sample_dt_s`, starting at rest at `path[0]`; with the edge each
/// point lies on.
pub fn time_parameterize(
    path: &[Joints],
    limit_fraction: f64,
    sample_dt_s: f64,
    check: &TrajectoryCheck,
) -> Result<(Vec<TrajectoryPoint>, Vec<usize>), TimingFailure> {
    // Per edge, the fraction of the limits it runs at.
    let mut fractions = vec![limit_fraction; path.len().saturating_sub(1)];
    let mut last_rejection = None;
    for _ in 0..24 {
        let mut points = Vec::new();
        let mut edge_of_point = Vec::new();
        for (e, w) in path.windows(2).enumerate() {
            append_quintic(&mut points, &w[0], &w[1], fractions[e], sample_dt_s);
            edge_of_point.resize(points.len(), e);
        }
        if points.is_empty() {
            points.push(TrajectoryPoint { q: path[0], ..Default::default() });
            edge_of_point.push(0);
        }
        if points.len() > MAX_TRAJECTORY_POINTS {
            return Err(TimingFailure::TooLong { points: points.len() });
        }
        // Within the fraction of the limits (position-dependent velocity included),
        // and then within the torque loop's own check.
        let within_fraction = TrajectoryCheck { limit_margin: (limit_fraction * (1.0 + 1e-9)).min(1.0), ..*check };
        match within_fraction.check(&points, &path[0], &[0.0; 7]).and_then(|()| check.check(&points, &path[0], &[0.0; 7])) {
            Ok(()) => return Ok((points, edge_of_point)),
            Err(rejection @ TrajectoryRejection::VelocityLimit { point, .. }) => {
                let e = edge_of_point[point.min(edge_of_point.len() - 1)];
                fractions[e] *= 0.7;
                last_rejection = Some(rejection);
            }
            Err(other) => return Err(TimingFailure::Rejected(other)),
        }
    }
    Err(TimingFailure::Rejected(last_rejection.expect("the loop only continues after a rejection")))
}

/// Duration of the trajectory `time_parameterize` would produce at `limit_fraction`
/// (before any slow-down near joint limits).
pub fn nominal_duration_s(path: &[Joints], limit_fraction: f64) -> f64 {
    path.windows(2).map(|w| quintic_duration_s(&w[0], &w[1], limit_fraction)).sum()
}

/// Largest fraction of the FR3 velocity (position-dependent included),
/// acceleration and jerk limits that `points` use: the headroom left below 1.
pub fn limit_usage(points: &[TrajectoryPoint]) -> LimitUsage {
    use fr3_model::limits::{velocity_limits, DDDQ_MAX, DDQ_MAX};
    let mut u = LimitUsage::default();
    for (i, p) in points.iter().enumerate() {
        let (lower, upper) = velocity_limits(&p.q);
        for j in 0..7 {
            let v = p.dq[j];
            let limit = if v >= 0.0 { upper[j] } else { -lower[j] };
            if v.abs() > 0.0 {
                u.velocity = u.velocity.max(if limit > 0.0 { v.abs() / limit } else { f64::INFINITY });
            }
            u.acceleration = u.acceleration.max(p.ddq[j].abs() / DDQ_MAX[j]);
            if i > 0 {
                let dt = p.time_from_start_s - points[i - 1].time_from_start_s;
                u.jerk = u.jerk.max(((p.ddq[j] - points[i - 1].ddq[j]) / dt).abs() / DDDQ_MAX[j]);
            }
        }
    }
    u
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LimitUsage {
    pub velocity: f64,
    pub acceleration: f64,
    pub jerk: f64,
}
