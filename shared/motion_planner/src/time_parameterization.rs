//! The waypoint path as a trajectory: along each straight edge the time-optimal
//! rest-to-rest motion ([`DoubleS`]) within `limit_fraction` of the FR3 velocity,
//! acceleration and jerk limits, then checked by the torque loop's own
//! [`TrajectoryCheck`]. An edge whose samples break that fraction of the
//! position-dependent velocity limit (near a joint limit the FR3 allows less) is
//! slowed further until the whole trajectory passes.
//!
//! The jerk is also kept low enough for the check's velocity-consistency test at
//! the sampling period: a double-S switches its jerk abruptly, and the trapezoid
//! rule the check applies to the sampled accelerations is off by up to
//! (jerk change) x dt² / 8 at each switch. With jerk <= tolerance / dt² (100 rad/s³
//! at 10 ms) that stays at a quarter of the tolerance; reaching the FR3's
//! 10 rad/s² still takes only 0.1 s.
//!
//! Rest-to-rest keeps the motion exactly on the checked straight edges, so the
//! collision guarantee of [`crate::MotionChecker`] carries over unchanged; the price
//! is a stop at every waypoint, which shortcutting keeps few.

use arm_safety::{TrajectoryCheck, TrajectoryRejection};
use cell_contract::{TrajectoryPoint, MAX_TRAJECTORY_POINTS};
use fr3_model::limits::{DDDQ_MAX, DDQ_MAX, DQ_MAX};
use fr3_model::Joints;

use crate::double_s::DoubleS;

/// How an edge is slowed after a rejection (1, 1 = not at all).
#[derive(Debug, Clone, Copy)]
struct Slowdown {
    /// Time scaling: velocity x time, acceleration x time², jerk x time³.
    time: f64,
    /// Acceleration (and jerk) alone: gentler braking into the end of the edge,
    /// where the FR3's position-dependent velocity limit falls toward a joint limit.
    braking: f64,
}

/// The scalar profile of the edge `from` → `to` (s from 0 to 1) at `fraction` of
/// the limits, jerk at most `jerk_cap`, slowed by `slow`.
fn edge_profile(from: &Joints, to: &Joints, fraction: f64, slow: Slowdown, jerk_cap: f64) -> DoubleS {
    let (t, b) = (slow.time, slow.braking);
    let (mut v, mut a, mut j) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for k in 0..7 {
        let d = (to[k] - from[k]).abs();
        if d > 0.0 {
            v = v.min(t * fraction * DQ_MAX[k] / d);
            a = a.min(b * t * t * fraction * DDQ_MAX[k] / d);
            j = j.min(b * t.powi(3) * (fraction * DDDQ_MAX[k]).min(jerk_cap) / d);
        }
    }
    if !v.is_finite() {
        return DoubleS::new(0.0, 1.0, 1.0, 1.0);
    }
    DoubleS::new(1.0, v, a, j)
}

/// Appends the edge sampled every `dt` (its duration rounded up to whole samples by
/// slowing it slightly, so the waypoint is a sample); skips the first point when
/// `out` already ends there.
fn append_edge(out: &mut Vec<TrajectoryPoint>, from: &Joints, to: &Joints, profile: &DoubleS, dt: f64) {
    let start = out.last().map_or(0.0, |p| p.time_from_start_s);
    let steps = (profile.duration() / dt).ceil().max(1.0) as usize;
    // Time runs `stretch` times slower than the profile: velocity / stretch, acceleration / stretch².
    let stretch = if profile.duration() > 0.0 { steps as f64 * dt / profile.duration() } else { 1.0 };
    for k in usize::from(!out.is_empty())..=steps {
        let (s, v, a) = profile.at(k as f64 * dt / stretch);
        let mut p = TrajectoryPoint { time_from_start_s: start + k as f64 * dt, ..Default::default() };
        for j in 0..7 {
            let d = to[j] - from[j];
            p.q[j] = if k == steps { to[j] } else { from[j] + d * s };
            p.dq[j] = if k == steps { 0.0 } else { d * v / stretch };
            p.ddq[j] = if k == steps { 0.0 } else { d * a / (stretch * stretch) };
        }
        out.push(p);
    }
}

/// Largest jerk whose switches the check's velocity-consistency test absorbs at
/// sampling period `dt` (see the module docs).
fn jerk_cap(check: &TrajectoryCheck, dt: f64) -> f64 {
    check.velocity_continuity_tolerance_rad_s / (dt * dt)
}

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
    let mut slow = vec![Slowdown { time: 1.0, braking: 1.0 }; path.len().saturating_sub(1)];
    let cap = jerk_cap(check, sample_dt_s);
    let mut last_rejection = None;
    for _ in 0..24 {
        let mut points = Vec::new();
        let mut edge_of_point = Vec::new();
        for (e, w) in path.windows(2).enumerate() {
            let profile = edge_profile(&w[0], &w[1], limit_fraction, slow[e], cap);
            append_edge(&mut points, &w[0], &w[1], &profile, sample_dt_s);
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
            Err(rejection @ TrajectoryRejection::VelocityLimit { point, position_dependent, .. }) => {
                let e = edge_of_point[point.min(edge_of_point.len() - 1)];
                if position_dependent {
                    slow[e].braking *= 0.7;
                } else {
                    slow[e].time *= 0.8;
                }
                last_rejection = Some(rejection);
            }
            Err(other) => return Err(TimingFailure::Rejected(other)),
        }
    }
    Err(TimingFailure::Rejected(last_rejection.expect("the loop only continues after a rejection")))
}

/// Duration of the motion `time_parameterize` would produce at `limit_fraction`
/// (before any slow-down near joint limits and the rounding to whole samples).
pub fn nominal_duration_s(path: &[Joints], limit_fraction: f64, sample_dt_s: f64, check: &TrajectoryCheck) -> f64 {
    let cap = jerk_cap(check, sample_dt_s);
    let full = Slowdown { time: 1.0, braking: 1.0 };
    path.windows(2).map(|w| edge_profile(&w[0], &w[1], limit_fraction, full, cap).duration()).sum()
}

/// The same path stopped at each waypoint with the quintic time law of
/// `arm_control::point_to_point` (what `cell arm move` uses): the baseline the
/// double-S profiles are compared with.
pub fn quintic_duration_s(path: &[Joints], limit_fraction: f64) -> f64 {
    path.windows(2).map(|w| arm_control::point_to_point::quintic_duration_s(&w[0], &w[1], limit_fraction)).sum()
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
