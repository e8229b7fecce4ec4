//! Joint impedance with model feed-forward: the torque a spring-damper toward the
//! reference needs, plus what the rigid body needs to follow the reference
//! acceleration (M ddq_d) and the Coriolis/centrifugal terms at the measured velocity.
//! Gravity is excluded: the robot adds its own (FCI semantics).

use fr3_model::Fr3Model;

use arm_safety::JointReference;

/// The rigid-body terms of one tick, computed once and shared by the impedance law
/// and the force estimator (each would otherwise run the same RNEA).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelTerms {
    /// rnea(q, dq, ddq_reference) = M(q) ddq_d + C(q, dq) dq + g(q).
    pub inverse_dynamics: [f64; 7],
    pub gravity: [f64; 7],
}

impl ModelTerms {
    pub fn at(model: &Fr3Model, q: &[f64; 7], dq: &[f64; 7], ddq_reference: &[f64; 7]) -> Self {
        Self { inverse_dynamics: model.rnea(q, dq, ddq_reference), gravity: model.gravity(q) }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointImpedance {
    /// Nm/rad.
    pub stiffness: [f64; 7],
    /// Nm s/rad.
    pub damping: [f64; 7],
    /// Reflected rotor inertia per joint, kg m^2: the drives accelerate it too, and
    /// the rigid-body model does not contain it.
    pub armature: [f64; 7],
}

impl JointImpedance {
    /// `terms` must be [`ModelTerms::at`] (q, dq, reference.ddq).
    pub fn torque(&self, q: &[f64; 7], dq: &[f64; 7], reference: &JointReference, terms: &ModelTerms) -> [f64; 7] {
        // rnea(q, dq, ddq_d) - g(q) = M(q) ddq_d + C(q, dq) dq.
        let (inverse_dynamics, gravity) = (&terms.inverse_dynamics, &terms.gravity);
        let mut tau = [0.0; 7];
        for j in 0..7 {
            tau[j] = self.stiffness[j] * (reference.q[j] - q[j])
                + self.damping[j] * (reference.dq[j] - dq[j])
                + inverse_dynamics[j]
                - gravity[j]
                + self.armature[j] * reference.ddq[j];
        }
        tau
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_rest_on_the_reference_it_commands_nothing() {
        let model = Fr3Model::with_franka_hand();
        let imp = JointImpedance { stiffness: [600.0; 7], damping: [50.0; 7], armature: [0.0; 7] };
        let q = [0.1, -0.5, 0.2, -2.0, 0.1, 1.6, 0.7];
        let r = JointReference { q, dq: [0.0; 7], ddq: [0.0; 7] };
        let tau = imp.torque(&q, &[0.0; 7], &r, &ModelTerms::at(&model, &q, &[0.0; 7], &r.ddq));
        assert!(tau.iter().all(|t| t.abs() < 1e-9), "{tau:?}");
    }

    #[test]
    fn spring_pulls_toward_the_reference() {
        let model = Fr3Model::with_franka_hand();
        let imp = JointImpedance { stiffness: [600.0; 7], damping: [50.0; 7], armature: [0.0; 7] };
        let q = [0.1, -0.5, 0.2, -2.0, 0.1, 1.6, 0.7];
        let mut r = JointReference { q, dq: [0.0; 7], ddq: [0.0; 7] };
        r.q[3] += 0.01;
        let tau = imp.torque(&q, &[0.0; 7], &r, &ModelTerms::at(&model, &q, &[0.0; 7], &r.ddq));
        assert!((tau[3] - 6.0).abs() < 1e-9 && tau[0].abs() < 1e-9, "{tau:?}");
    }

    #[test]
    fn feed_forward_is_the_model_acceleration_torque() {
        let model = Fr3Model::with_franka_hand();
        let imp = JointImpedance { stiffness: [0.0; 7], damping: [0.0; 7], armature: [0.0; 7] };
        let q = [0.3, -0.2, 0.1, -1.8, -0.2, 1.9, 0.4];
        let mut ddq = [0.0; 7];
        ddq[1] = 2.0;
        let r = JointReference { q, dq: [0.0; 7], ddq };
        let tau = imp.torque(&q, &[0.0; 7], &r, &ModelTerms::at(&model, &q, &[0.0; 7], &r.ddq));
        let m = model.mass_matrix(&q);
        for j in 0..7 {
            assert!((tau[j] - m[(j, 1)] * 2.0).abs() < 1e-9);
        }
    }
}
