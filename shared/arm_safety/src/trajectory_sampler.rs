//! Sampling a (checked) trajectory at the torque loop's rate.
//!
//! The planner sends points every ~10 ms; the loop needs a reference every 1 ms.
//! Quintic Hermite interpolation matches position, velocity and acceleration at both
//! ends of each segment, so the reference is C² across points (no acceleration steps
//! for the feed-forward term) and reproduces any quintic polynomial exactly.

use cell_contract::TrajectoryPoint;

use crate::JointReference;

/// How many segments a call walks forward linearly before switching to a binary
/// search: a 1 kHz sweep of 10 ms points moves at most one segment per call, a late
/// start or a skipped tick may jump arbitrarily far.
const LINEAR_STEPS: usize = 4;

/// Samples a trajectory at arbitrary times. The cursor remembers the last segment so a
/// monotone sweep costs O(1) per call; times going backwards fall back to a search.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TrajectorySampler {
    /// Index of the segment start found by the last call (`points[cursor]`).
    cursor: usize,
}

impl TrajectorySampler {
    /// A sampler positioned at the start.
    pub const fn new() -> Self {
        Self { cursor: 0 }
    }

    /// Rewinds to the start; call when switching to a new trajectory (not required for
    /// correctness, only for the first call's speed).
    pub fn reset(&mut self) {
        self.cursor = 0;
    }

    /// The trajectory's duration: the last point's `time_from_start_s` (0 when empty).
    pub fn duration_s(points: &[TrajectoryPoint]) -> f64 {
        points.last().map_or(0.0, |p| p.time_from_start_s)
    }

    /// The reference at `t_s` seconds from the trajectory start.
    ///
    /// Before the first point: the first point as it is. At or after the last point:
    /// the last point's position with zero velocity and acceleration (hold). Between:
    /// quintic Hermite interpolation of the bracketing points.
    ///
    /// Expects a trajectory accepted by [`crate::TrajectoryCheck`]; on anything else it
    /// still never panics: an empty slice gives `JointReference::default()`, a NaN time
    /// gives the point at the cursor (the segment last sampled, closest to where the
    /// arm is), and a non-increasing segment gives its start point.
    pub fn sample(&mut self, points: &[TrajectoryPoint], t_s: f64) -> JointReference {
        let (Some(first), Some(last)) = (points.first(), points.last()) else {
            return JointReference::default();
        };
        // A shorter trajectory than the last one leaves the cursor out of range.
        if self.cursor >= points.len() {
            self.cursor = 0;
        }
        if t_s.is_nan() {
            return points.get(self.cursor).map_or_else(JointReference::default, JointReference::from);
        }
        if t_s < first.time_from_start_s {
            self.cursor = 0;
            return JointReference::from(first);
        }
        if t_s >= last.time_from_start_s {
            self.cursor = points.len() - 1;
            return JointReference::at_rest(last.q);
        }

        self.seek(points, t_s);
        let (Some(a), Some(b)) = (points.get(self.cursor), points.get(self.cursor + 1)) else {
            return JointReference::at_rest(last.q);
        };
        interpolate(a, b, t_s)
    }

    /// Moves the cursor to the segment `[points[c], points[c + 1])` containing `t_s`,
    /// given `points[0].t <= t_s < points[last].t`.
    fn seek(&mut self, points: &[TrajectoryPoint], t_s: f64) {
        let starts_after = |i: usize| points.get(i).is_none_or(|p| p.time_from_start_s > t_s);
        if starts_after(self.cursor) {
            // Time went backwards: search from scratch.
            self.cursor = search(points, t_s);
            return;
        }
        for _ in 0..LINEAR_STEPS {
            if starts_after(self.cursor + 1) {
                return;
            }
            self.cursor += 1;
        }
        if !starts_after(self.cursor + 1) {
            self.cursor = search(points, t_s);
        }
    }
}

/// Index of the last point with `time_from_start_s <= t_s` (0 if none), never the
/// last index unless the slice has one point.
fn search(points: &[TrajectoryPoint], t_s: f64) -> usize {
    let after = points.partition_point(|p| p.time_from_start_s <= t_s);
    after.saturating_sub(1).min(points.len().saturating_sub(2))
}

/// Quintic Hermite interpolation between `a` and `b` at `t_s`.
fn interpolate(a: &TrajectoryPoint, b: &TrajectoryPoint, t_s: f64) -> JointReference {
    let h = b.time_from_start_s - a.time_from_start_s;
    if !(h > 0.0) {
        return JointReference::from(a);
    }
    // Normalised time keeps the coefficients O(dp) instead of O(dp / h^5).
    let s = ((t_s - a.time_from_start_s) / h).clamp(0.0, 1.0);
    let mut out = JointReference::default();
    for j in 0..7 {
        let dp = b.q[j] - a.q[j];
        let (v0, v1) = (a.dq[j] * h, b.dq[j] * h);
        let (a0, a1) = (a.ddq[j] * h * h, b.ddq[j] * h * h);
        // q(s) = p0 + v0 s + a0/2 s² + c3 s³ + c4 s⁴ + c5 s⁵ with q, q', q'' matching
        // (p1, v1, a1) at s = 1.
        let c3 = 10.0 * dp - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1;
        let c4 = -15.0 * dp + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1;
        let c5 = 6.0 * dp - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1;
        out.q[j] = a.q[j] + s * (v0 + s * (0.5 * a0 + s * (c3 + s * (c4 + s * c5))));
        out.dq[j] = (v0 + s * (a0 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))) / h;
        out.ddq[j] = (a0 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))) / (h * h);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quintic in time per joint: q(t) = sum c_k t^k, sampled exactly.
    fn poly(c: &[[f64; 6]; 7], t: f64) -> JointReference {
        let mut r = JointReference::default();
        for j in 0..7 {
            let k = &c[j];
            r.q[j] = k[0] + t * (k[1] + t * (k[2] + t * (k[3] + t * (k[4] + t * k[5]))));
            r.dq[j] = k[1] + t * (2.0 * k[2] + t * (3.0 * k[3] + t * (4.0 * k[4] + t * 5.0 * k[5])));
            r.ddq[j] = 2.0 * k[2] + t * (6.0 * k[3] + t * (12.0 * k[4] + t * 20.0 * k[5]));
        }
        r
    }

    fn coefficients() -> [[f64; 6]; 7] {
        core::array::from_fn(|j| {
            let f = j as f64 + 1.0;
            [0.1 * f, -0.2, 0.3 / f, 0.05 * f, -0.02, 0.004 * f]
        })
    }

    fn sampled(c: &[[f64; 6]; 7], n: usize, dt: f64) -> Vec<TrajectoryPoint> {
        (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                let r = poly(c, t);
                TrajectoryPoint { time_from_start_s: t, q: r.q, dq: r.dq, ddq: r.ddq }
            })
            .collect()
    }

    fn assert_close(a: &JointReference, b: &JointReference, tol: f64) {
        for j in 0..7 {
            assert!((a.q[j] - b.q[j]).abs() < tol, "q[{j}] {} vs {}", a.q[j], b.q[j]);
            assert!((a.dq[j] - b.dq[j]).abs() < tol, "dq[{j}] {} vs {}", a.dq[j], b.dq[j]);
            assert!((a.ddq[j] - b.ddq[j]).abs() < tol, "ddq[{j}] {} vs {}", a.ddq[j], b.ddq[j]);
        }
    }

    #[test]
    fn reproduces_a_quintic_exactly_between_points() {
        let c = coefficients();
        // Uneven spacing: the Hermite form must not assume a fixed dt.
        let mut points = sampled(&c, 40, 0.01);
        for (i, p) in points.iter_mut().enumerate() {
            let t = i as f64 * 0.01 + if i % 3 == 1 { 0.003 } else { 0.0 };
            let r = poly(&c, t);
            *p = TrajectoryPoint { time_from_start_s: t, q: r.q, dq: r.dq, ddq: r.ddq };
        }
        let mut sampler = TrajectorySampler::new();
        let end = TrajectorySampler::duration_s(&points);
        let mut t = 0.0;
        while t < end {
            assert_close(&sampler.sample(&points, t), &poly(&c, t), 1e-9);
            t += 0.000_7;
        }
    }

    #[test]
    fn continuous_across_points() {
        // Points that are not one polynomial (alternating accelerations) still give a
        // reference continuous in q, dq and ddq at every knot.
        let points: Vec<_> = (0..10)
            .map(|i| {
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                TrajectoryPoint {
                    time_from_start_s: i as f64 * 0.01,
                    q: [0.01 * i as f64; 7],
                    dq: [1.0; 7],
                    ddq: [sign * 5.0; 7],
                }
            })
            .collect();
        let mut sampler = TrajectorySampler::new();
        for p in points.iter().skip(1).take(8) {
            let t = p.time_from_start_s;
            let before = sampler.sample(&points, t - 1e-9);
            let at = sampler.sample(&points, t);
            assert_close(&before, &at, 1e-5);
            assert_close(&at, &JointReference::from(p), 1e-12);
        }
    }

    #[test]
    fn before_start_and_after_end() {
        let c = coefficients();
        let points = sampled(&c, 11, 0.01);
        let mut sampler = TrajectorySampler::new();
        assert_eq!(sampler.sample(&points, -1.0), JointReference::from(&points[0]));
        let end = sampler.sample(&points, 5.0);
        assert_eq!(end, JointReference::at_rest(points[10].q));
        assert_eq!(sampler.sample(&points, f64::INFINITY), end);
        assert_eq!(sampler.sample(&points, f64::NEG_INFINITY), JointReference::from(&points[0]));
        assert_eq!(TrajectorySampler::duration_s(&points), points[10].time_from_start_s);
        assert_eq!(TrajectorySampler::duration_s(&[]), 0.0);
    }

    #[test]
    fn backwards_and_jumping_times_match_a_fresh_sampler() {
        let c = coefficients();
        let points = sampled(&c, 200, 0.01);
        let mut sampler = TrajectorySampler::new();
        // Deterministic pseudo-random times, forward, backward and far jumps.
        let mut state = 0x1234_5678_9abc_def0_u64;
        for _ in 0..2000 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let t = (state >> 11) as f64 / (1u64 << 53) as f64 * 2.2 - 0.1;
            let expected = TrajectorySampler::new().sample(&points, t);
            assert_eq!(sampler.sample(&points, t), expected, "t = {t}");
        }
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let mut sampler = TrajectorySampler::new();
        assert_eq!(sampler.sample(&[], 0.5), JointReference::default());
        let c = coefficients();
        let long = sampled(&c, 100, 0.01);
        sampler.sample(&long, 0.95);
        // A shorter trajectory after a long one: the stale cursor must not index out.
        let short = sampled(&c, 3, 0.01);
        assert_close(&sampler.sample(&short, 0.015), &poly(&c, 0.015), 1e-9);
        assert_eq!(sampler.sample(&short, f64::NAN), JointReference::from(&short[1]));
        let single = sampled(&c, 1, 0.01);
        assert_eq!(sampler.sample(&single, 0.0), JointReference::at_rest(single[0].q));
        // Equal or NaN times inside the slice (never accepted by the check).
        let mut bad = sampled(&c, 4, 0.01);
        bad[2].time_from_start_s = bad[1].time_from_start_s;
        for t in [0.005, 0.01, 0.015, 0.025] {
            let r = sampler.sample(&bad, t);
            assert!(r.q.iter().all(|v| v.is_finite()));
        }
        bad[2].time_from_start_s = f64::NAN;
        for t in [0.005, 0.01, 0.015, 0.025] {
            sampler.sample(&bad, t);
        }
    }
}
