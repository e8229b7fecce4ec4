//! Stretch: move the TCP along a line at a set speed until the cloth pulls back
//! harder than a threshold or the travel limit is reached, then decelerate and hold.
//! The Cartesian velocity becomes a joint reference by damped least squares on the
//! full Jacobian (orientation velocity zero, so the gripper keeps its attitude).

use arm_safety::JointReference;
use fr3_model::limits::{velocity_limits, DDQ_MAX};
use nalgebra::{SMatrix, SVector};

use cell_contract::StretchParams;

/// Why a stretch ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StretchOutcome {
    ForceReached,
    TravelLimit,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StretchConfig {
    /// Linear acceleration of the TCP speed ramp, m/s^2.
    pub acceleration_m_s2: f64,
    /// Damping of the least-squares inverse.
    pub damping: f64,
}

impl Default for StretchConfig {
    fn default() -> Self {
        Self { acceleration_m_s2: 0.5, damping: 0.02 }
    }
}

pub struct StretchPrimitive {
    config: StretchConfig,
    params: StretchParams,
    reference: JointReference,
    speed_m_s: f64,
    travelled_m: f64,
    outcome: Option<StretchOutcome>,
}

impl StretchPrimitive {
    pub fn new(config: StretchConfig) -> Self {
        Self {
            config,
            params: StretchParams::default(),
            reference: JointReference::default(),
            speed_m_s: 0.0,
            travelled_m: 0.0,
            outcome: None,
        }
    }

    pub fn start(&mut self, params: StretchParams, from: JointReference) {
        self.params = params;
        self.reference = JointReference { q: from.q, dq: [0.0; 7], ddq: [0.0; 7] };
        self.speed_m_s = 0.0;
        self.travelled_m = 0.0;
        self.outcome = None;
    }

    /// Set once the stop condition was met; the primitive then decelerates to rest.
    pub fn outcome(&self) -> Option<StretchOutcome> {
        self.outcome
    }

    pub fn travelled_m(&self) -> f64 {
        self.travelled_m
    }

    /// At rest after the stop condition.
    pub fn is_finished(&self) -> bool {
        self.outcome.is_some() && self.speed_m_s == 0.0
    }

    /// One tick: `force_tcp` is the estimated force of the environment on the TCP.
    pub fn step(&mut self, force_tcp: &[f64; 3], dt_s: f64) -> JointReference {
        let d = self.params.direction_base;
        // The cloth pulls the TCP back, against the stretch direction.
        let pull = -(force_tcp[0] * d[0] + force_tcp[1] * d[1] + force_tcp[2] * d[2]);
        let braking_distance = self.speed_m_s * self.speed_m_s / (2.0 * self.config.acceleration_m_s2);
        if self.outcome.is_none() {
            if pull >= self.params.force_threshold_n {
                self.outcome = Some(StretchOutcome::ForceReached);
            } else if self.travelled_m + braking_distance >= self.params.max_travel_m {
                self.outcome = Some(StretchOutcome::TravelLimit);
            }
        }
        let target = if self.outcome.is_some() { 0.0 } else { self.params.speed_m_s };
        let dv = self.config.acceleration_m_s2 * dt_s;
        self.speed_m_s = if self.speed_m_s < target { (self.speed_m_s + dv).min(target) } else { (self.speed_m_s - dv).max(target) };
        self.travelled_m += self.speed_m_s * dt_s;

        let twist = SVector::<f64, 6>::new(d[0] * self.speed_m_s, d[1] * self.speed_m_s, d[2] * self.speed_m_s, 0.0, 0.0, 0.0);
        let jacobian: SMatrix<f64, 6, 7> = fr3_model::tcp_jacobian(&self.reference.q);
        let jjt = jacobian * jacobian.transpose() + SMatrix::<f64, 6, 6>::identity() * self.config.damping.powi(2);
        let dq = match jjt.cholesky() {
            Some(chol) => jacobian.transpose() * chol.solve(&twist),
            None => SVector::zeros(),
        };
        let (v_lower, v_upper) = velocity_limits(&self.reference.q);
        let previous = self.reference;
        for j in 0..7 {
            // Keep the reference inside the FR3 limits; the slow stretch speeds make
            // these clamps a guard, not a shaping tool.
            let max_change = DDQ_MAX[j] * 0.5 * dt_s;
            let v = dq[j].clamp(v_lower[j], v_upper[j]).clamp(previous.dq[j] - max_change, previous.dq[j] + max_change);
            self.reference.dq[j] = v;
            self.reference.ddq[j] = (v - previous.dq[j]) / dt_s;
            self.reference.q[j] += v * dt_s;
        }
        if self.is_finished() {
            self.reference.dq = [0.0; 7];
            self.reference.ddq = [0.0; 7];
        }
        self.reference
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

    fn params() -> StretchParams {
        StretchParams { direction_base: [0.0, 1.0, 0.0], speed_m_s: 0.05, force_threshold_n: 2.0, max_travel_m: 0.1 }
    }

    fn tcp(q: &[f64; 7]) -> nalgebra::Vector3<f64> {
        fr3_model::tcp_pose(q).translation.vector
    }

    #[test]
    fn moves_the_tcp_along_the_line_and_stops_at_the_travel_limit() {
        let mut s = StretchPrimitive::new(StretchConfig::default());
        s.start(params(), JointReference { q: READY, ..Default::default() });
        let start = tcp(&READY);
        let mut r = JointReference::default();
        for _ in 0..10_000 {
            r = s.step(&[0.0; 3], 1e-3);
            if s.is_finished() {
                break;
            }
        }
        assert_eq!(s.outcome(), Some(StretchOutcome::TravelLimit));
        let moved = tcp(&r.q) - start;
        assert!((moved.y - 0.1).abs() < 0.005, "moved {moved:?}");
        assert!(moved.x.abs() < 0.003 && moved.z.abs() < 0.003, "off the line: {moved:?}");
    }

    #[test]
    fn stops_when_the_pull_exceeds_the_threshold() {
        let mut s = StretchPrimitive::new(StretchConfig::default());
        s.start(params(), JointReference { q: READY, ..Default::default() });
        for _ in 0..100 {
            s.step(&[0.0; 3], 1e-3);
        }
        s.step(&[0.0, -2.5, 0.0], 1e-3);
        assert_eq!(s.outcome(), Some(StretchOutcome::ForceReached));
        let travelled = s.travelled_m();
        for _ in 0..1000 {
            s.step(&[0.0, -2.5, 0.0], 1e-3);
        }
        assert!(s.is_finished());
        assert!(s.travelled_m() - travelled < 0.003, "braking distance too long");
    }
}
