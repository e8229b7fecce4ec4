//! The time-optimal rest-to-rest motion of a scalar under velocity, acceleration
//! and jerk limits: the double-S (seven-segment) profile of Biagiotti & Melchiorri,
//! "Trajectory Planning for Automatic Machines and Robots" (2008), §3.4, with zero
//! end velocities. Moving all joints along a straight joint-space edge with one
//! such scalar s in [0, h] is then time-optimal for that edge under the joints'
//! box limits: the scalar limits are the tightest of the joints' limits divided
//! by their share of the edge.

/// A planned profile; evaluate with [`DoubleS::at`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoubleS {
    h: f64,
    jerk: f64,
    /// Jerk phase, acceleration phase (incl. its jerk phases), cruise durations.
    tj: f64,
    ta: f64,
    tv: f64,
    /// Peak acceleration and velocity actually reached.
    a_peak: f64,
    v_peak: f64,
}

impl DoubleS {
    /// Rest to rest over `h` >= 0 within `v_max`, `a_max`, `j_max` (all > 0).
    pub fn new(h: f64, v_max: f64, a_max: f64, j_max: f64) -> Self {
        let h = h.max(0.0);
        // Acceleration phase that reaches v_max (with or without a constant-acceleration part).
        let (mut tj, mut ta) = if v_max * j_max >= a_max * a_max {
            (a_max / j_max, a_max / j_max + v_max / a_max)
        } else {
            let tj = (v_max / j_max).sqrt();
            (tj, 2.0 * tj)
        };
        let mut tv = h / v_max - ta;
        if tv < 0.0 {
            // v_max is not reached: no cruise; shorter acceleration phases.
            tv = 0.0;
            if h >= 2.0 * a_max.powi(3) / (j_max * j_max) {
                tj = a_max / j_max;
                ta = tj / 2.0 + ((tj / 2.0).powi(2) + h / a_max).sqrt();
            } else {
                tj = (h / (2.0 * j_max)).cbrt();
                ta = 2.0 * tj;
            }
        }
        let a_peak = j_max * tj;
        let v_peak = (ta - tj) * a_peak;
        Self { h, jerk: j_max, tj, ta, tv, a_peak, v_peak }
    }

    pub fn duration(&self) -> f64 {
        2.0 * self.ta + self.tv
    }

    /// (position, velocity, acceleration) at time `t` (clamped to the motion).
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let total = self.duration();
        let t = t.clamp(0.0, total);
        if self.h == 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if t <= self.ta {
            return self.accelerating(t);
        }
        if t <= self.ta + self.tv {
            return (self.v_peak * self.ta / 2.0 + self.v_peak * (t - self.ta), self.v_peak, 0.0);
        }
        // Deceleration mirrors acceleration.
        let (s, v, a) = self.accelerating(total - t);
        (self.h - s, v, -a)
    }

    fn accelerating(&self, t: f64) -> (f64, f64, f64) {
        let (j, tj, ta, a, v) = (self.jerk, self.tj, self.ta, self.a_peak, self.v_peak);
        if t <= tj {
            (j * t.powi(3) / 6.0, j * t * t / 2.0, j * t)
        } else if t <= ta - tj {
            (a / 6.0 * (3.0 * t * t - 3.0 * tj * t + tj * tj), a * (t - tj / 2.0), a)
        } else {
            let r = ta - t;
            (v * ta / 2.0 - v * r + j * r.powi(3) / 6.0, v - j * r * r / 2.0, j * r)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_profile(p: &DoubleS, h: f64, v_max: f64, a_max: f64, j_max: f64) {
        let n = 20_000;
        let dt = p.duration() / n as f64;
        let (mut previous_v, mut previous_a) = (0.0, 0.0);
        for k in 0..=n {
            let (s, v, a) = p.at(k as f64 * dt);
            assert!(s >= -1e-12 && s <= h + 1e-12, "s = {s}");
            assert!(v >= -1e-12 && v <= v_max * (1.0 + 1e-9), "v = {v}");
            assert!(a.abs() <= a_max * (1.0 + 1e-9), "a = {a}");
            if k > 0 {
                // Velocity and acceleration are continuous, jerk within the limit.
                assert!((v - previous_v).abs() <= a_max * dt * 1.001 + 1e-12);
                assert!((a - previous_a).abs() <= j_max * dt * 1.001 + 1e-12);
            }
            (previous_v, previous_a) = (v, a);
        }
        let (s, v, a) = p.at(p.duration());
        assert!((s - h).abs() < 1e-12 && v.abs() < 1e-12 && a.abs() < 1e-9, "end {s} {v} {a}");
    }

    #[test]
    fn all_four_cases_stay_within_the_limits_and_end_at_rest() {
        // Cruise with constant acceleration; cruise without; no cruise with; no cruise without.
        for (h, v, a, j) in [(2.0, 1.0, 5.0, 200.0), (2.0, 0.05, 5.0, 200.0), (0.3, 10.0, 5.0, 200.0), (0.001, 10.0, 5.0, 200.0)] {
            let p = DoubleS::new(h, v, a, j);
            check_profile(&p, h, v, a, j);
        }
    }

    #[test]
    fn long_moves_take_distance_over_velocity_plus_the_ramps() {
        // Cruise at v_max; the ramps add v/a + a/j (closed form of the symmetric profile).
        let (h, v, a, j) = (2.0, 1.0, 5.0, 200.0);
        let p = DoubleS::new(h, v, a, j);
        assert!((p.duration() - (h / v + v / a + a / j)).abs() < 1e-12, "{}", p.duration());
        // Faster than the quintic at the same limits (1.875 h / v here).
        assert!(p.duration() < 1.875 * h / v);
    }
}
