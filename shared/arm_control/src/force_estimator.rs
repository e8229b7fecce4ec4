//! External force at the TCP from joint torques: tau_ext = measured - model, then the
//! wrench that explains it through the Jacobian (damped least squares, so a
//! near-singular arm gives a bounded estimate), low-pass filtered against sensor noise.

use nalgebra::{SMatrix, SVector};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceEstimatorConfig {
    /// Damping of the least-squares inverse of J^T (m, rad mixed; small).
    pub damping: f64,
    /// First-order low-pass cut-off on the force, Hz.
    pub cutoff_hz: f64,
}

impl Default for ForceEstimatorConfig {
    fn default() -> Self {
        Self { damping: 0.01, cutoff_hz: 10.0 }
    }
}

pub struct ForceEstimator {
    config: ForceEstimatorConfig,
    alpha: f64,
    filtered: [f64; 3],
    tau_external: [f64; 7],
}

impl ForceEstimator {
    pub fn new(config: ForceEstimatorConfig, dt_s: f64) -> Self {
        let rc = 1.0 / (std::f64::consts::TAU * config.cutoff_hz);
        Self { config, alpha: dt_s / (dt_s + rc), filtered: [0.0; 3], tau_external: [0.0; 7] }
    }

    /// One tick. `model_torque` is rnea(q, dq, ddq) at the reference acceleration (the
    /// measured one is not available), as [`crate::ModelTerms`] holds it.
    pub fn update(&mut self, q: &[f64; 7], model_torque: &[f64; 7], tau_measured: &[f64; 7]) {
        for j in 0..7 {
            self.tau_external[j] = tau_measured[j] - model_torque[j];
        }
        let force = self.force_from(q);
        for (f, raw) in self.filtered.iter_mut().zip(force) {
            *f += self.alpha * (raw - *f);
        }
    }

    /// The environment's wrench on the TCP satisfies tau_measured = model - J^T F, so
    /// F = -(J J^T + λ² I)^-1 J tau_ext; returns its force part.
    fn force_from(&self, q: &[f64; 7]) -> [f64; 3] {
        let jacobian: SMatrix<f64, 6, 7> = fr3_model::tcp_jacobian(q);
        let tau = SVector::<f64, 7>::from_column_slice(&self.tau_external);
        let lambda2 = self.config.damping * self.config.damping;
        let jjt = jacobian * jacobian.transpose() + SMatrix::<f64, 6, 6>::identity() * lambda2;
        let wrench = match jjt.cholesky() {
            Some(chol) => -chol.solve(&(jacobian * tau)),
            None => SVector::<f64, 6>::zeros(),
        };
        [wrench[0], wrench[1], wrench[2]]
    }

    /// Filtered force on the TCP, base frame, N.
    pub fn force(&self) -> [f64; 3] {
        self.filtered
    }

    pub fn tau_external(&self) -> [f64; 7] {
        self.tau_external
    }

    pub fn reset(&mut self) {
        self.filtered = [0.0; 3];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fr3_model::Fr3Model;

    #[test]
    fn recovers_a_force_applied_through_the_jacobian() {
        let model = Fr3Model::with_franka_hand();
        let q = [0.2, -0.4, 0.1, -2.1, 0.05, 1.8, 0.6];
        let dq = [0.0; 7];
        let f_env = [1.5, -2.0, 3.0];
        let j: SMatrix<f64, 6, 7> = fr3_model::tcp_jacobian(&q);
        let mut tau = model.rnea(&q, &dq, &[0.0; 7]);
        for (c, t) in tau.iter_mut().enumerate() {
            *t -= (0..3).map(|r| j[(r, c)] * f_env[r]).sum::<f64>();
        }
        let mut est = ForceEstimator::new(ForceEstimatorConfig::default(), 1e-3);
        for _ in 0..2000 {
            est.update(&q, &model.rnea(&q, &dq, &[0.0; 7]), &tau);
        }
        let f = est.force();
        for i in 0..3 {
            assert!((f[i] - f_env[i]).abs() < 0.05, "estimated {f:?}, applied {f_env:?}");
        }
    }
}
