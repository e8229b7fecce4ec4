//! Bringing the reference to rest when a motion must stop (stop request, commander
//! timeout, rejected command, tracking fault).
//!
//! Cutting the reference velocity to zero would make the impedance controller brake
//! with whatever torque the error demands (a reflex, or a torque discontinuity). The
//! ramp instead decelerates each joint independently with bounded acceleration and
//! jerk, so the commanded torque stays smooth; joints stop at their own times (the
//! path is not preserved, the stop is what matters).
//!
//! ## Scheme
//!
//! Per joint the acceleration is piecewise linear between ticks (constant jerk within
//! a tick) and the state is integrated exactly for that:
//! `v' = v + (a + a')/2 · dt`, `q' = q + v · dt + (2a + a')/6 · dt²`.
//! Each tick brakes as hard as the limits allow while it is still possible to ramp the
//! deceleration out before the velocity reaches zero; otherwise it steps onto a
//! uniform ramp-down of a whole number of ticks chosen so that velocity and
//! acceleration reach exactly zero on the same tick. The state is re-planned every tick,
//! so a varying `dt` or float rounding never accumulates.
//!
//! ## Start
//!
//! Stopping takes priority over continuity with the trajectory's acceleration: at
//! [`StopRamp::start`] a reference acceleration that *increases* the speed is cut to
//! zero (following it at the jerk limit would push the speed up, possibly past
//! `DQ_MAX`), a deceleration above the ramp's limit is capped to it, and a deceleration
//! too large to ramp out before rest (`d > sqrt(J · |v|)`) is reduced to that. This is the
//! only acceleration step the ramp makes; the torque filter downstream rate-limits the
//! feed-forward step it causes.
//!
//! ## Joint limits
//!
//! The FR3's position-dependent velocity limits assume decelerations of `k/2` (17 rad/s²
//! for joints 5 and 7), more than `DDQ_MAX`, so a stop at a fraction of `DDQ_MAX`
//! started at such a velocity limit can need more room than is left. The output
//! position is therefore clamped to `[Q_LOWER, Q_UPPER]` (the velocity still ramps down
//! smoothly; the controller holds the joint at the limit) and
//! [`StopRamp::position_clamped`] reports it for the log.

use fr3_model::limits::{DDDQ_MAX, DDQ_MAX, Q_LOWER, Q_UPPER};

use crate::JointReference;

/// Velocities this close to a one-tick landing are snapped to rest, rad/s: float
/// rounding on the final tick, far below any measurable speed.
const SNAP_TOLERANCE_RAD_S: f64 = 1e-12;

/// A jerk-limited per-joint deceleration of a [`JointReference`] to rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopRamp {
    /// Deceleration limit per joint, rad/s² (`DDQ_MAX · fraction`).
    max_acceleration: [f64; 7],
    /// Jerk limit per joint, rad/s³ (`DDDQ_MAX · fraction`).
    max_jerk: [f64; 7],
    state: JointReference,
    clamped: bool,
}

impl Default for StopRamp {
    fn default() -> Self {
        Self::new(Self::DEFAULT_LIMIT_FRACTION)
    }
}

impl StopRamp {
    /// Default fraction of the FR3 acceleration and jerk limits used to stop.
    pub const DEFAULT_LIMIT_FRACTION: f64 = 0.5;
    /// Smallest accepted fraction: a ramp that barely decelerates is not a stop.
    pub const MIN_LIMIT_FRACTION: f64 = 0.01;

    /// A ramp decelerating at most `DDQ_MAX · limit_fraction` with jerk at most
    /// `DDDQ_MAX · limit_fraction`. The fraction is clamped to
    /// `MIN_LIMIT_FRACTION..=1` ([`Self::MIN_LIMIT_FRACTION`]); NaN gives the default. Starts at rest at q = 0
    /// until [`Self::start`] is called.
    pub fn new(limit_fraction: f64) -> Self {
        let f = if limit_fraction.is_nan() {
            Self::DEFAULT_LIMIT_FRACTION
        } else {
            limit_fraction.clamp(Self::MIN_LIMIT_FRACTION, 1.0)
        };
        Self {
            max_acceleration: DDQ_MAX.map(|a| a * f),
            max_jerk: DDDQ_MAX.map(|j| j * f),
            state: JointReference::default(),
            clamped: false,
        }
    }

    /// Starts stopping from `reference` (the last reference sent to the controller).
    ///
    /// The acceleration is projected as described in the module docs; non-finite
    /// velocities or accelerations are taken as 0. A non-finite position is kept as
    /// it is (there is no safe value to invent); start from the measured position then.
    pub fn start(&mut self, reference: JointReference) {
        self.clamped = false;
        self.state.q = reference.q;
        for j in 0..7 {
            let v = if reference.dq[j].is_finite() { reference.dq[j] } else { 0.0 };
            let a = if reference.ddq[j].is_finite() { reference.ddq[j] } else { 0.0 };
            self.state.dq[j] = v;
            self.state.ddq[j] = if v == 0.0 {
                0.0
            } else {
                let sign = v.signum();
                let deceleration = (-sign * a)
                    .max(0.0)
                    .min(self.max_acceleration[j])
                    .min((self.max_jerk[j] * v.abs()).sqrt());
                -sign * deceleration
            };
        }
    }

    /// Advances the ramp by `dt_s` seconds and returns the new reference. A non-finite
    /// or non-positive `dt_s` leaves the state unchanged.
    pub fn step(&mut self, dt_s: f64) -> JointReference {
        if !(dt_s > 0.0 && dt_s.is_finite()) {
            return self.state;
        }
        for j in 0..7 {
            let (q, v, a) = (self.state.q[j], self.state.dq[j], self.state.ddq[j]);
            if v == 0.0 {
                // At rest (the ramp always zeroes both together).
                self.state.ddq[j] = 0.0;
                continue;
            }
            let sign = v.signum();
            let (speed, deceleration) = brake(
                v.abs(),
                (-sign * a).max(0.0),
                dt_s,
                self.max_acceleration[j],
                self.max_jerk[j] * dt_s,
            );
            let (v_next, a_next) = (sign * speed, -sign * deceleration);
            let a_now = -sign * (-sign * a).max(0.0);
            let q_next = q + v * dt_s + (2.0 * a_now + a_next) / 6.0 * dt_s * dt_s;
            // Explicit comparisons so a NaN position stays NaN instead of becoming a limit.
            self.state.q[j] = if q_next > Q_UPPER[j] {
                self.clamped = true;
                Q_UPPER[j]
            } else if q_next < Q_LOWER[j] {
                self.clamped = true;
                Q_LOWER[j]
            } else {
                q_next
            };
            self.state.dq[j] = v_next;
            self.state.ddq[j] = a_next;
        }
        self.state
    }

    /// Whether every joint has exactly zero velocity and acceleration.
    pub fn is_at_rest(&self) -> bool {
        self.state.is_at_rest()
    }

    /// The current reference (the last output, or the projected start state).
    pub fn state(&self) -> JointReference {
        self.state
    }

    /// Whether an output position was clamped to a joint limit since [`Self::start`].
    pub fn position_clamped(&self) -> bool {
        self.clamped
    }

    /// Deceleration limit per joint, rad/s².
    pub fn max_acceleration(&self) -> [f64; 7] {
        self.max_acceleration
    }

    /// Jerk limit per joint, rad/s³.
    pub fn max_jerk(&self) -> [f64; 7] {
        self.max_jerk
    }
}

/// One tick for one joint, in the frame where it moves forward: `v > 0` is the speed,
/// `d >= 0` the deceleration. Returns the next (speed, deceleration), both >= 0, with
/// `d' <= a_max` and `|d' - d| <= jd` (`jd` = jerk · dt) except on a final snap to rest.
fn brake(v: f64, d: f64, dt: f64, a_max: f64, jd: f64) -> (f64, f64) {
    // Holding d for this tick would reach zero speed: land now.
    if v - 0.5 * d * dt <= SNAP_TOLERANCE_RAD_S {
        return (0.0, 0.0);
    }
    // Brake harder (or hold at the limit) if a ramp-down is still possible afterwards.
    let d_up = a_max.min(d + jd);
    let v_up = v - 0.5 * (d + d_up) * dt;
    if v_up > 0.0 && landing(v_up, d_up, dt, a_max, jd).is_some_and(|(_, within_jerk)| within_jerk) {
        return (v_up, d_up);
    }
    // Otherwise step onto the shortest whole-tick ramp-down. Its first step can exceed
    // the jerk limit only from a state no earlier tick produces (an inconsistent start
    // or a sudden drop in dt); landing without reversing matters more then.
    match landing(v, d, dt, a_max, jd) {
        Some((d_next, _)) => ((v - 0.5 * (d + d_next) * dt).max(0.0), d_next),
        None => (0.0, 0.0),
    }
}

/// The deceleration `d'` for this tick that puts the joint on a uniform ramp from `d'`
/// to 0 over `n` whole ticks, landing at zero speed exactly, with the smallest `n` that
/// keeps the ramp within the jerk limit and `d'` within `[0, min(a_max, d + jd)]`.
/// Returns `(d', whether |d' - d| <= jd)`, or `None` if even `d' = 0` overshoots.
///
/// After the step the speed is `v - (d + d')/2 · dt`; the ramp consumes `d' · n · dt/2`;
/// equating them gives `d' = W / (n + 1)` with `W = 2v/dt - d`.
fn landing(v: f64, d: f64, dt: f64, a_max: f64, jd: f64) -> Option<(f64, bool)> {
    let w = 2.0 * v / dt - d;
    if !(w > 0.0 && w.is_finite() && jd > 0.0) {
        return None;
    }
    let cap = a_max.min(d + jd);
    if !(cap > 0.0) {
        return None;
    }
    // Ramp slope d'/(n dt) <= jerk  <=>  n (n + 1) >= W / jd.
    let x = w / jd;
    let mut n_slope = (((1.0 + 4.0 * x).sqrt() - 1.0) * 0.5).ceil().max(1.0);
    // The closed form can be one off through rounding; two fix-ups suffice.
    for _ in 0..2 {
        if n_slope * (n_slope + 1.0) < x {
            n_slope += 1.0;
        }
        if n_slope > 1.0 && (n_slope - 1.0) * n_slope >= x {
            n_slope -= 1.0;
        }
    }
    // d' <= cap  <=>  n + 1 >= W / cap.
    let mut n_cap = ((w / cap).ceil() - 1.0).max(1.0);
    if w / (n_cap + 1.0) > cap {
        n_cap += 1.0;
    }
    let n = n_slope.max(n_cap);
    if !n.is_finite() {
        return None;
    }
    let d_next = w / (n + 1.0);
    // Relative slack: d' and d - jd are computed along different float paths.
    let within_jerk = d_next >= d - jd - 1e-9 * jd;
    Some((d_next, within_jerk))
}

#[cfg(test)]
mod tests {
    use super::*;
    use fr3_model::limits::{velocity_limits, DQ_MAX};

    const DT: f64 = 1e-3;

    use seeded_rng::SplitMix64 as SplitMix;

    /// Runs a ramp to rest, checking every tick; returns the number of ticks.
    fn run_and_check(ramp: &mut StopRamp, reference: JointReference, dt: f64, max_ticks: usize) -> usize {
        ramp.start(reference);
        let a_max = ramp.max_acceleration();
        let j_max = ramp.max_jerk();
        let mut previous = ramp.state();
        for j in 0..7 {
            assert!(previous.ddq[j].abs() <= a_max[j] + 1e-12);
            assert!(previous.dq[j] * previous.ddq[j] <= 0.0, "start accelerates joint {}", j + 1);
        }
        for tick in 1..=max_ticks {
            let out = ramp.step(dt);
            for j in 0..7 {
                let (v0, v1) = (previous.dq[j], out.dq[j]);
                assert!(v1.abs() <= v0.abs(), "tick {tick} joint {}: speed rose {v0} -> {v1}", j + 1);
                assert!(v0 * v1 >= 0.0, "tick {tick} joint {}: sign reversal {v0} -> {v1}", j + 1);
                assert!(out.ddq[j].abs() <= a_max[j] + 1e-9, "tick {tick} joint {}: ddq {}", j + 1, out.ddq[j]);
                let jerk = (out.ddq[j] - previous.ddq[j]).abs() / dt;
                assert!(jerk <= j_max[j] * (1.0 + 1e-6), "tick {tick} joint {}: jerk {jerk}", j + 1);
                if v1 == 0.0 {
                    assert_eq!(out.ddq[j], 0.0, "tick {tick} joint {}: stopped but accelerating", j + 1);
                }
                let integrated = previous.q[j] + v0 * dt + (2.0 * previous.ddq[j] + out.ddq[j]) / 6.0 * dt * dt;
                let clamped = integrated.clamp(Q_LOWER[j], Q_UPPER[j]);
                assert!((out.q[j] - clamped).abs() < 1e-12, "tick {tick} joint {}: position", j + 1);
            }
            previous = out;
            if ramp.is_at_rest() {
                // And it stays there.
                for _ in 0..10 {
                    assert_eq!(ramp.step(dt), out);
                }
                return tick;
            }
        }
        panic!("not at rest after {max_ticks} ticks");
    }

    /// Analytic minimum stop time from speed v with zero initial deceleration: ramp up,
    /// (hold), ramp down; the triangle case 2 sqrt(v/J) is below v/A + A/J.
    fn bound_ticks(v: f64, a: f64, j: f64, dt: f64) -> usize {
        ((v / a + a / j) / dt).ceil() as usize + 5
    }

    #[test]
    fn random_starts_stop_within_limits_and_the_analytic_bound() {
        let mut rng = SplitMix::new(7);
        let mut ramp = StopRamp::default();
        for _ in 0..300 {
            let reference = JointReference {
                q: core::array::from_fn(|j| 0.5 * (Q_LOWER[j] + Q_UPPER[j]) + 0.3 * rng.signed()),
                dq: core::array::from_fn(|j| {
                    // Include exact zeros and tiny speeds, where landing is the hard part.
                    match rng.next_u64() % 10 {
                        0 => 0.0,
                        1 => 1e-6 * rng.signed(),
                        _ => DQ_MAX[j] * rng.signed(),
                    }
                }),
                ddq: core::array::from_fn(|j| DDQ_MAX[j] * rng.signed()),
            };
            let a = ramp.max_acceleration();
            let jm = ramp.max_jerk();
            let bound = (0..7).map(|j| bound_ticks(reference.dq[j].abs(), a[j], jm[j], DT)).max().unwrap_or(0);
            let ticks = run_and_check(&mut ramp, reference, DT, 10_000);
            assert!(ticks <= bound, "{ticks} ticks > bound {bound} for {reference:?}");
        }
    }

    #[test]
    fn from_full_speed_takes_the_time_optimal_profile_time() {
        let mut ramp = StopRamp::default();
        let mut reference = JointReference::at_rest([0.0, 0.0, 0.0, -1.5, 0.0, 2.0, 0.0]);
        reference.dq = DQ_MAX;
        let ticks = run_and_check(&mut ramp, reference, DT, 10_000);
        // Joints 5 and 7 at 5.26 rad/s, 5 rad/s², 2500 rad/s³: 1.052 + 0.002 s.
        let optimal = (5.26 / 5.0 + 5.0 / 2500.0) / DT;
        assert!((ticks as f64) <= optimal + 3.0, "{ticks} vs {optimal}");
        assert!((ticks as f64) >= optimal - 1.0, "{ticks} vs {optimal}");
    }

    #[test]
    fn varying_and_large_time_steps_still_land_without_reversal() {
        let mut rng = SplitMix::new(99);
        let mut ramp = StopRamp::new(1.0);
        for _ in 0..50 {
            let reference = JointReference {
                q: [0.0, 0.0, 0.0, -1.5, 0.0, 2.0, 0.0],
                dq: core::array::from_fn(|j| DQ_MAX[j] * rng.signed()),
                ddq: core::array::from_fn(|j| DDQ_MAX[j] * rng.signed()),
            };
            ramp.start(reference);
            let mut previous = ramp.state();
            let mut ticks = 0;
            while !ramp.is_at_rest() {
                // Jittered period, with occasional lost packets (2-5 ms).
                let dt = if rng.next_u64().is_multiple_of(50) { 2e-3 + 3e-3 * rng.unit() } else { 0.9e-3 + 0.2e-3 * rng.unit() };
                let out = ramp.step(dt);
                for j in 0..7 {
                    assert!(out.dq[j].abs() <= previous.dq[j].abs());
                    assert!(out.dq[j] * previous.dq[j] >= 0.0);
                    assert!(out.ddq[j].abs() <= DDQ_MAX[j] + 1e-9);
                }
                previous = out;
                ticks += 1;
                assert!(ticks < 5000);
            }
        }
    }

    #[test]
    fn stops_within_limits_from_the_position_dependent_velocity_limit() {
        // Started anywhere within the FR3 velocity limits, the output never leaves the
        // joint range; joints 1-4 (braking curve at most 6 rad/s² with 0.2-0.3 rad/s
        // offset) even stop in time at the default 5 rad/s² without clamping.
        let mut rng = SplitMix::new(3);
        let mut ramp = StopRamp::default();
        for _ in 0..300 {
            let q: [f64; 7] = core::array::from_fn(|j| Q_LOWER[j] + (Q_UPPER[j] - Q_LOWER[j]) * rng.unit());
            let (lo, hi) = velocity_limits(&q);
            let mut reference = JointReference::at_rest(q);
            reference.dq = core::array::from_fn(|j| if rng.next_u64().is_multiple_of(2) { hi[j] } else { lo[j] });
            reference.ddq = core::array::from_fn(|j| DDQ_MAX[j] * rng.signed());
            let mut wrist_only = reference;
            for j in 4..7 {
                wrist_only.dq[j] = 0.0;
            }
            run_and_check(&mut ramp, wrist_only, DT, 10_000);
            assert!(!ramp.position_clamped(), "joints 1-4 from {q:?} needed clamping");
            run_and_check(&mut ramp, reference, DT, 10_000);
            assert!(ramp.state().q.iter().enumerate().all(|(j, v)| (Q_LOWER[j]..=Q_UPPER[j]).contains(v)));
        }
    }

    #[test]
    fn an_accelerating_reference_is_cut_not_followed() {
        let mut ramp = StopRamp::default();
        let mut reference = JointReference::at_rest([0.0, 0.0, 0.0, -1.5, 0.0, 2.0, 0.0]);
        reference.dq[0] = 2.62;
        reference.ddq[0] = 10.0;
        ramp.start(reference);
        assert_eq!(ramp.state().ddq[0], 0.0);
        let out = ramp.step(DT);
        assert!(out.dq[0] < 2.62);
    }

    #[test]
    fn garbage_does_not_panic_and_velocities_stay_finite() {
        let mut ramp = StopRamp::new(f64::NAN);
        assert_eq!(ramp.max_acceleration(), DDQ_MAX.map(|a| a * 0.5));
        let reference = JointReference {
            q: [f64::NAN, 0.0, 0.0, -1.5, 0.0, 2.0, 0.0],
            dq: [1.0, f64::INFINITY, f64::NAN, -1.0, 0.0, 0.0, 0.0],
            ddq: [f64::NAN, 1.0, 1.0, f64::NEG_INFINITY, 3.0, 0.0, 0.0],
        };
        ramp.start(reference);
        for dt in [f64::NAN, -1.0, 0.0, f64::INFINITY] {
            // Compared by bits: the NaN position never equals itself.
            let (before, after) = (ramp.state(), ramp.step(dt));
            let bits = |r: JointReference| [r.q, r.dq, r.ddq].map(|a| a.map(f64::to_bits));
            assert_eq!(bits(after), bits(before));
        }
        let mut ticks = 0;
        while !ramp.is_at_rest() {
            let out = ramp.step(DT);
            assert!(out.dq.iter().chain(out.ddq.iter()).all(|v| v.is_finite()));
            assert!(out.q[0].is_nan());
            ticks += 1;
            assert!(ticks < 2000);
        }
        // A whole second in one step is still a landing, not a reversal.
        let mut reference = JointReference::at_rest([0.0, 0.0, 0.0, -1.5, 0.0, 2.0, 0.0]);
        reference.dq[0] = 1.0;
        ramp.start(reference);
        let out = ramp.step(1.0);
        assert!(out.dq[0] >= 0.0 && out.dq[0] <= 1.0);
        assert_eq!(StopRamp::new(-3.0).max_jerk(), DDDQ_MAX.map(|j| j * StopRamp::MIN_LIMIT_FRACTION));
        assert_eq!(StopRamp::new(3.0).max_jerk(), DDDQ_MAX);
    }
}
