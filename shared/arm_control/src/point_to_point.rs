//! Rest-to-rest joint moves on a quintic time law, slowed until every joint stays
//! inside a fraction of the FR3 velocity, acceleration and jerk limits. Used by the
//! operator's `cell arm move` and by the standard tracking test; the planner
//! (Algorithm 1) brings its own time parameterisation.

use cell_contract::TrajectoryPoint;
use fr3_model::limits::{DDDQ_MAX, DDQ_MAX, DQ_MAX};

/// Peaks of the normalised quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its derivatives.
const PEAK_VELOCITY: f64 = 1.875;
const PEAK_ACCELERATION: f64 = 5.773_502_691_896_258;
const PEAK_JERK: f64 = 60.0;

/// Duration of the quintic move `from` → `to` at `limit_fraction` of the limits.
pub fn quintic_duration_s(from: &[f64; 7], to: &[f64; 7], limit_fraction: f64) -> f64 {
    let mut t: f64 = 0.0;
    for j in 0..7 {
        let d = (to[j] - from[j]).abs();
        t = t
            .max(PEAK_VELOCITY * d / (DQ_MAX[j] * limit_fraction))
            .max((PEAK_ACCELERATION * d / (DDQ_MAX[j] * limit_fraction)).sqrt())
            .max((PEAK_JERK * d / (DDDQ_MAX[j] * limit_fraction)).cbrt());
    }
    t
}

/// Appends the move sampled every `sample_dt_s` (the first point at
/// `start_time_s`, the last exactly at the goal, at rest). Skips the first point
/// when `out` already ends there, so moves chain.
pub fn append_quintic(out: &mut Vec<TrajectoryPoint>, from: &[f64; 7], to: &[f64; 7], limit_fraction: f64, sample_dt_s: f64) {
    let start = out.last().map_or(0.0, |p| p.time_from_start_s);
    let duration = quintic_duration_s(from, to, limit_fraction).max(sample_dt_s);
    let steps = (duration / sample_dt_s).ceil() as usize;
    let duration = steps as f64 * sample_dt_s;
    let first = usize::from(!out.is_empty());
    for k in first..=steps {
        let tau = k as f64 / steps as f64;
        let (s, ds, dds) = (
            tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau),
            30.0 * tau * tau * (1.0 - tau).powi(2) / duration,
            60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (duration * duration),
        );
        let mut p = TrajectoryPoint { time_from_start_s: start + k as f64 * sample_dt_s, ..Default::default() };
        for j in 0..7 {
            let d = to[j] - from[j];
            p.q[j] = from[j] + d * s;
            p.dq[j] = d * ds;
            p.ddq[j] = d * dds;
        }
        out.push(p);
    }
}

/// Joint offsets of the standard tracking test: every joint moves, the wrist
/// joints further, all well inside the limits from the FR3 ready pose.
pub const STANDARD_TEST_OFFSETS: [f64; 7] = [0.4, -0.3, 0.4, 0.4, 0.6, -0.4, 0.8];
/// The standard test uses this fraction of the FR3 limits.
pub const STANDARD_TEST_LIMIT_FRACTION: f64 = 0.5;

/// The standard tracking test: from `start` to `start + STANDARD_TEST_OFFSETS` and
/// back, quintic at half the FR3 limits, sampled every 10 ms.
pub fn standard_test_trajectory(start: &[f64; 7]) -> Vec<TrajectoryPoint> {
    let mut goal = *start;
    for (g, o) in goal.iter_mut().zip(STANDARD_TEST_OFFSETS) {
        *g += o;
    }
    let mut points = Vec::new();
    append_quintic(&mut points, start, &goal, STANDARD_TEST_LIMIT_FRACTION, 0.01);
    append_quintic(&mut points, &goal, start, STANDARD_TEST_LIMIT_FRACTION, 0.01);
    points
}

#[cfg(test)]
mod tests {
    use super::*;
    use arm_safety::TrajectoryCheck;

    const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

    #[test]
    fn the_standard_test_passes_the_safety_check_and_returns_home() {
        let points = standard_test_trajectory(&READY);
        TrajectoryCheck::default().check(&points, &READY, &[0.0; 7]).unwrap();
        let last = points.last().unwrap();
        assert_eq!(last.q, READY);
        assert!(points.len() < cell_contract::MAX_TRAJECTORY_POINTS);
    }

    #[test]
    fn peaks_stay_within_the_fraction() {
        let mut goal = READY;
        goal[0] += 1.0;
        let mut points = Vec::new();
        append_quintic(&mut points, &READY, &goal, 0.5, 0.001);
        let peak_v = points.iter().map(|p| p.dq[0].abs()).fold(0.0, f64::max);
        let peak_a = points.iter().map(|p| p.ddq[0].abs()).fold(0.0, f64::max);
        assert!(peak_v <= DQ_MAX[0] * 0.5 + 1e-9 && peak_a <= DDQ_MAX[0] * 0.5 + 1e-6, "{peak_v} {peak_a}");
        assert!(peak_v > DQ_MAX[0] * 0.4 || peak_a > DDQ_MAX[0] * 0.4, "needlessly slow");
    }
}
