//! [`Fr3Model`]: the FR3's inertial parameters plus gravity, the input of every
//! dynamics function.

use crate::dynamics::{self, JointMatrix};
use crate::inertial::{attach_to_link7, franka_hand, LinkInertial, FR3_LINK_INERTIALS};
use crate::Joints;
use nalgebra::Vector3;

/// Standard gravity in the base frame, m/s²: Pinocchio's default `(0, 0, -9.81)`, so
/// results compare with it unchanged.
pub const DEFAULT_GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// Inertials of links 1..=7 (anything carried on the flange folded into link 7) and the
/// gravity acceleration, both in the frames [`crate::kinematics`] uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fr3Model {
    links: [LinkInertial; 7],
    gravity: Vector3<f64>,
}

impl Fr3Model {
    /// Exactly `fr3.urdf`: the bare arm, nothing on the flange (what Pinocchio loads).
    pub const fn arm_only() -> Self {
        Fr3Model {
            links: FR3_LINK_INERTIALS,
            gravity: DEFAULT_GRAVITY,
        }
    }

    /// The arm carrying a Franka Hand with closed fingers.
    pub fn with_franka_hand() -> Self {
        Self::arm_only().with_payload(&franka_hand(0.0))
    }

    /// A model from explicit link inertials (each in its link frame) and gravity.
    pub const fn new(links: [LinkInertial; 7], gravity: Vector3<f64>) -> Self {
        Fr3Model { links, gravity }
    }

    /// This model with `payload` (in the flange frame, as libfranka's `F_x_Cload`)
    /// rigidly added to link 7; call repeatedly to stack payloads.
    pub fn with_payload(self, payload: &LinkInertial) -> Self {
        let mut links = self.links;
        links[6] = attach_to_link7(&links[6], payload);
        Fr3Model { links, ..self }
    }

    /// This model under gravity `g` (base frame, m/s²), e.g. for a tilted mount.
    pub fn with_gravity(self, g: Vector3<f64>) -> Self {
        Fr3Model { gravity: g, ..self }
    }

    /// Inertials of links 1..=7, each in its own link frame.
    pub fn links(&self) -> &[LinkInertial; 7] {
        &self.links
    }

    /// Gravity acceleration in the base frame, m/s².
    pub fn gravity_acceleration(&self) -> Vector3<f64> {
        self.gravity
    }

    /// See [`dynamics::rnea`].
    pub fn rnea(&self, q: &Joints, dq: &Joints, ddq: &Joints) -> Joints {
        dynamics::rnea(self, q, dq, ddq)
    }

    /// See [`dynamics::gravity`].
    pub fn gravity(&self, q: &Joints) -> Joints {
        dynamics::gravity(self, q)
    }

    /// See [`dynamics::mass_matrix`].
    pub fn mass_matrix(&self, q: &Joints) -> JointMatrix {
        dynamics::mass_matrix(self, q)
    }

    /// See [`dynamics::coriolis`].
    pub fn coriolis(&self, q: &Joints, dq: &Joints) -> Joints {
        dynamics::coriolis(self, q, dq)
    }

    /// See [`dynamics::coriolis_matrix`].
    pub fn coriolis_matrix(&self, q: &Joints, dq: &Joints) -> JointMatrix {
        dynamics::coriolis_matrix(self, q, dq)
    }
}
