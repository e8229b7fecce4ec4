//! The last stage before a torque command leaves for the robot.
//!
//! The FR3 stops with a reflex if the total joint torque exceeds `TAU_MAX` or the
//! commanded torque changes faster than `DTAU_MAX` (1000 Nm/s,
//! `controller_torque_discontinuity`). Whatever the controller computed, this filter
//! makes the command one the robot accepts: finite, saturated, rate-limited.

use fr3_model::limits::{DTAU_MAX, TAU_MAX};

/// Saturation and rate limiting of the commanded joint torque (gravity excluded, as
/// FCI expects), with memory of the last output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueFilter {
    /// Largest allowed |tau + gravity| per joint, Nm.
    tau_limit: [f64; 7],
    /// Largest allowed change of the output per call, Nm.
    max_step: [f64; 7],
    /// The last output, Nm.
    previous: [f64; 7],
}

impl TorqueFilter {
    /// A filter for a loop running every `dt_s` seconds that allows `margin` (e.g.
    /// 0.95) of the FR3 torque and torque-rate limits. Starts at zero torque.
    ///
    /// Never panics: a non-finite or negative `dt_s` or `margin` is treated as 0, which
    /// freezes the output at 0 (gravity-compensated floating) rather than letting an
    /// unlimited command through; `margin` above 1 is capped at 1.
    pub fn new(dt_s: f64, margin: f64) -> Self {
        let margin = if margin.is_finite() { margin.clamp(0.0, 1.0) } else { 0.0 };
        let dt_s = if dt_s.is_finite() && dt_s > 0.0 { dt_s } else { 0.0 };
        Self {
            tau_limit: TAU_MAX.map(|t| t * margin),
            max_step: DTAU_MAX.map(|r| r * margin * dt_s),
            previous: [0.0; 7],
        }
    }

    /// Filters one command:
    ///
    /// 1. a non-finite `tau_desired` entry is replaced by the previous output;
    /// 2. saturation so that |tau + gravity| <= `TAU_MAX · margin` (the robot checks
    ///    the total, the command excludes gravity); a non-finite `gravity` entry holds
    ///    the previous output for that joint, since its bound is then unknown;
    /// 3. rate limiting |tau - previous| <= `DTAU_MAX · margin · dt`.
    ///
    /// Rate limiting comes last and wins: if gravity jumped so far that the saturation
    /// band is out of one step's reach, the output moves toward it at the maximum rate
    /// (a torque discontinuity is a reflex too, and the band is reached within a few
    /// ticks). The output is always finite.
    pub fn apply(&mut self, tau_desired: &[f64; 7], gravity: &[f64; 7]) -> [f64; 7] {
        let mut out = self.previous;
        for j in 0..7 {
            let previous = self.previous[j];
            let g = gravity[j];
            if !g.is_finite() {
                continue;
            }
            let mut tau = if tau_desired[j].is_finite() { tau_desired[j] } else { previous };
            // `max`/`min` rather than `clamp`: clamp panics on an inverted range, and a
            // finite g with a finite limit can never make one here, but stay panic-free.
            tau = tau.max(-self.tau_limit[j] - g).min(self.tau_limit[j] - g);
            tau = tau.max(previous - self.max_step[j]).min(previous + self.max_step[j]);
            // Huge gravity plus a huge limit could overflow to inf; never emit it.
            out[j] = if tau.is_finite() { tau } else { previous };
        }
        self.previous = out;
        out
    }

    /// One rate-limited step toward zero torque (for a controlled hand-over to the
    /// robot's own gravity compensation, e.g. before stopping the torque loop).
    pub fn ramp_to_zero(&mut self) -> [f64; 7] {
        for j in 0..7 {
            let p = self.previous[j];
            self.previous[j] = 0.0f64.max(p - self.max_step[j]).min(p + self.max_step[j]);
        }
        self.previous
    }

    /// Forgets the last output: after a robot error recovery the robot expects the
    /// command to restart at zero, so the next output ramps up from 0.
    pub fn reset(&mut self) {
        self.previous = [0.0; 7];
    }

    /// The last output, Nm.
    pub fn previous(&self) -> [f64; 7] {
        self.previous
    }

    /// Largest change of the output per call, Nm (`DTAU_MAX · margin · dt`).
    pub fn max_step(&self) -> [f64; 7] {
        self.max_step
    }

    /// Largest allowed |tau + gravity|, Nm (`TAU_MAX · margin`).
    pub fn tau_limit(&self) -> [f64; 7] {
        self.tau_limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1e-3;
    const MARGIN: f64 = 0.95;
    /// Float slack on the step comparison: `(p + s) - p` may round a few ulps above s.
    const EPS: f64 = 1e-9;

    use seeded_rng::SplitMix64 as SplitMix;

    /// Mostly ordinary torques, sometimes garbage.
    fn garbage_torque(rng: &mut SplitMix) -> f64 {
        match rng.next_u64() % 20 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 1e300 * rng.signed(),
            4 => f64::MAX,
            5 => 500.0 * rng.signed(),
            _ => 100.0 * rng.signed(),
        }
    }

    fn assert_within(filter: &TorqueFilter, previous: &[f64; 7], out: &[f64; 7], gravity: &[f64; 7], tick: usize) {
        for j in 0..7 {
            assert!(out[j].is_finite(), "tick {tick} joint {}: {}", j + 1, out[j]);
            let step = (out[j] - previous[j]).abs();
            assert!(step <= filter.max_step()[j] + EPS, "tick {tick} joint {}: step {step}", j + 1);
            let total = (out[j] + gravity[j]).abs();
            assert!(total <= filter.tau_limit()[j] + EPS, "tick {tick} joint {}: total {total}", j + 1);
        }
    }

    #[test]
    fn random_garbage_never_violates_rate_or_saturation() {
        for seed in 0..20 {
            let mut rng = SplitMix::new(seed);
            let mut filter = TorqueFilter::new(DT, MARGIN);
            // Gravity drifts like a moving arm's would: well under one step per tick.
            let mut gravity = [0.0; 7];
            for tick in 0..20_000 {
                for (j, g) in gravity.iter_mut().enumerate() {
                    let bound = 0.5 * TAU_MAX[j];
                    *g = (*g + 0.3 * rng.signed()).clamp(-bound, bound);
                }
                let tau: [f64; 7] = core::array::from_fn(|_| garbage_torque(&mut rng));
                let previous = filter.previous();
                let out = filter.apply(&tau, &gravity);
                assert_within(&filter, &previous, &out, &gravity, tick);
                assert_eq!(filter.previous(), out);
                if tick % 5000 == 4999 {
                    // A recovery: the robot restarts at 0, so does the filter.
                    filter.reset();
                    assert_eq!(filter.previous(), [0.0; 7]);
                }
            }
        }
    }

    #[test]
    fn non_finite_input_holds_the_previous_output() {
        let mut filter = TorqueFilter::new(DT, MARGIN);
        let g = [0.0; 7];
        for _ in 0..10 {
            filter.apply(&[5.0; 7], &g);
        }
        let held = filter.previous();
        let out = filter.apply(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 5.0, 5.0, 5.0], &g);
        assert_eq!(out[..4], held[..4]);
        let out = filter.apply(&[5.0; 7], &[f64::NAN; 7]);
        assert_eq!(out, held);
    }

    #[test]
    fn follows_a_feasible_command_exactly() {
        let mut filter = TorqueFilter::new(DT, MARGIN);
        let g = [10.0, -20.0, 0.0, 5.0, 0.0, 1.0, 0.0];
        let mut tau = [0.0; 7];
        // 500 Nm/s up to 10 Nm: within 950 Nm/s and within every joint's band.
        for _ in 0..20 {
            for t in &mut tau {
                *t += 0.5;
            }
            assert_eq!(filter.apply(&tau, &g), tau);
        }
    }

    #[test]
    fn saturates_on_the_total_torque() {
        let mut filter = TorqueFilter::new(DT, MARGIN);
        let g = [30.0, -30.0, 0.0, 0.0, 2.0, -2.0, 0.0];
        let mut out = [0.0; 7];
        for _ in 0..1000 {
            out = filter.apply(&[1000.0, -1000.0, 1000.0, -1000.0, 1000.0, 1000.0, -1000.0], &g);
        }
        let limit = filter.tau_limit();
        assert!((out[0] - (limit[0] - 30.0)).abs() < 1e-9);
        assert!((out[1] - (-limit[1] + 30.0)).abs() < 1e-9);
        assert!((out[4] - (limit[4] - 2.0)).abs() < 1e-9);
        assert!((out[5] - (limit[5] + 2.0)).abs() < 1e-9);
        assert!((out[6] + limit[6]).abs() < 1e-9);
    }

    #[test]
    fn a_gravity_jump_is_followed_at_the_rate_limit() {
        let mut filter = TorqueFilter::new(DT, MARGIN);
        let mut g = [0.0; 7];
        for _ in 0..200 {
            filter.apply(&[80.0; 7], &g);
        }
        g[0] = 40.0; // band for joint 1 is now [-122.65, 42.65]: 37 Nm below the output
        let mut ticks = 0;
        loop {
            let previous = filter.previous();
            let out = filter.apply(&[80.0; 7], &g);
            assert!((out[0] - previous[0]).abs() <= filter.max_step()[0] + EPS);
            ticks += 1;
            if (out[0] + g[0]).abs() <= filter.tau_limit()[0] + EPS {
                break;
            }
            assert!(ticks < 100);
        }
        assert!(ticks <= 41, "{ticks}");
    }

    #[test]
    fn ramp_to_zero_is_rate_limited_and_ends_at_zero() {
        let mut filter = TorqueFilter::new(DT, MARGIN);
        for _ in 0..100 {
            filter.apply(&[50.0, -50.0, 3.0, 0.0, 10.0, -10.0, 0.2], &[0.0; 7]);
        }
        let mut ticks = 0;
        while filter.previous() != [0.0; 7] {
            let previous = filter.previous();
            let out = filter.ramp_to_zero();
            for j in 0..7 {
                assert!((out[j] - previous[j]).abs() <= filter.max_step()[j] + EPS);
                assert!(out[j].abs() <= previous[j].abs());
            }
            ticks += 1;
            assert!(ticks < 1000);
        }
        assert!(ticks <= 60, "{ticks}");
    }

    #[test]
    fn invalid_parameters_freeze_at_zero() {
        for (dt, margin) in [(f64::NAN, 0.95), (1e-3, f64::NAN), (-1.0, 0.95), (1e-3, -0.5)] {
            let mut filter = TorqueFilter::new(dt, margin);
            for _ in 0..10 {
                assert_eq!(filter.apply(&[50.0; 7], &[0.0; 7]), [0.0; 7]);
            }
        }
        assert_eq!(TorqueFilter::new(1e-3, 7.0).tau_limit(), TAU_MAX);
    }
}
