//! The FR3 kinematic chain as a modified (Craig) Denavit–Hartenberg table (SPEC §4),
//! plus the fixed flange and Franka Hand offsets.
//!
//! Row `i` maps frame `i-1` to frame `i`:
//! `T = Trans_x(a) · Rot_x(alpha) · Trans_z(d) · Rot_z(theta)`. These frames coincide
//! with the link frames of `fr3.urdf`, so the URDF inertials apply unchanged.

use core::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use nalgebra::{
    Isometry3, IsometryMatrix3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3,
};

/// One modified-DH row: the fixed part of a joint transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DhRow {
    /// Offset along the previous frame's x axis, m.
    pub a: f64,
    /// Offset along the new z axis, m.
    pub d: f64,
    /// Twist about the previous frame's x axis, rad.
    pub alpha: f64,
}

/// The FR3 (identical to Panda) modified-DH table, joints 1..=7.
pub const FR3_DH: [DhRow; 7] = [
    //         a        d      alpha
    DhRow::new(0.0, 0.333, 0.0),
    DhRow::new(0.0, 0.0, -FRAC_PI_2),
    DhRow::new(0.0, 0.316, FRAC_PI_2),
    DhRow::new(0.0825, 0.0, FRAC_PI_2),
    DhRow::new(-0.0825, 0.384, -FRAC_PI_2),
    DhRow::new(0.0, 0.0, FRAC_PI_2),
    DhRow::new(0.088, 0.0, FRAC_PI_2),
];

/// Distance from frame 7 to the flange (`link8`) along frame 7's z axis, m.
pub const FLANGE_D: f64 = 0.107;
/// Rotation of the Franka Hand frame about the flange z axis, rad (the hand is mounted
/// so that its fingers close along a line 45° off the flange x axis).
pub const HAND_YAW: f64 = -FRAC_PI_4;
/// Distance from the hand frame to the TCP (between the fingertips) along z, m.
pub const HAND_TCP_D: f64 = 0.1034;

impl DhRow {
    /// A row from its offsets (m) and twist (rad).
    pub const fn new(a: f64, d: f64, alpha: f64) -> Self {
        DhRow { a, d, alpha }
    }

    /// Pose of frame `i` in frame `i-1` for joint angle `theta`.
    pub fn transform(&self, theta: f64) -> IsometryMatrix3<f64> {
        let (sa, ca) = self.alpha.sin_cos();
        let (st, ct) = theta.sin_cos();
        // Rot_x(alpha) · Rot_z(theta) written out entry by entry: cheaper than
        // multiplying two rotation matrices on every call of every recursion.
        let r = Matrix3::new(ct, -st, 0.0, ca * st, ca * ct, -sa, sa * st, sa * ct, ca);
        let t = Vector3::new(self.a, -sa * self.d, ca * self.d);
        IsometryMatrix3::from_parts(Translation3::from(t), Rotation3::from_matrix_unchecked(r))
    }
}

/// Pose of the flange (`link8`) in frame 7.
pub fn link7_to_flange() -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, FLANGE_D)
}

/// Pose of the Franka Hand frame in the flange frame.
pub fn flange_to_hand() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), HAND_YAW),
    )
}

/// Pose of the Franka Hand TCP in the flange frame.
pub fn flange_to_tcp() -> Isometry3<f64> {
    flange_to_hand() * Isometry3::translation(0.0, 0.0, HAND_TCP_D)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dh_transform_is_the_product_of_its_elementary_motions() {
        for row in FR3_DH {
            let theta = 0.7;
            let expected = IsometryMatrix3::translation(row.a, 0.0, 0.0)
                * IsometryMatrix3::rotation(Vector3::x() * row.alpha)
                * IsometryMatrix3::translation(0.0, 0.0, row.d)
                * IsometryMatrix3::rotation(Vector3::z() * theta);
            let got = row.transform(theta);
            assert!(
                (got.to_homogeneous() - expected.to_homogeneous())
                    .abs()
                    .max()
                    < 1e-15
            );
        }
    }

    #[test]
    fn flange_to_tcp_is_the_documented_0_2104_m_with_the_hand_yaw() {
        let t = flange_to_tcp();
        assert!((t.translation.vector - Vector3::new(0.0, 0.0, 0.1034)).norm() < 1e-15);
        assert!(((link7_to_flange() * t).translation.z - 0.2104).abs() < 1e-15);
        let x = t.rotation * Vector3::x();
        let s = FRAC_PI_4.sin();
        assert!((x - Vector3::new(s, -s, 0.0)).norm() < 1e-15);
    }
}
