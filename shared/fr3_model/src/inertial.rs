//! Rigid-body inertials: the FR3 links, the Franka Hand, and how payloads merge.
//!
//! Link values are `fr3.urdf`'s (identical to `inertials.yaml`), which is the model
//! Pinocchio loads and libfranka tests against. The Franka Hand values come from
//! `franka_hand_inertials.yaml` with the geometry of franka_description's
//! `franka_hand.xacro`.

use crate::dh::{flange_to_hand, link7_to_flange};
use nalgebra::{Isometry3, Matrix3, Vector3};

/// Mass properties of one rigid body, expressed in the frame it is attached to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkInertial {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, axes of the body frame, kg·m².
    pub inertia: Matrix3<f64>,
}

/// Symmetric inertia tensor from its six URDF entries.
pub const fn inertia_tensor(
    ixx: f64,
    ixy: f64,
    ixz: f64,
    iyy: f64,
    iyz: f64,
    izz: f64,
) -> Matrix3<f64> {
    Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
}

impl LinkInertial {
    /// A massless body: the neutral element of [`LinkInertial::combine`].
    pub const ZERO: LinkInertial = LinkInertial {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: inertia_tensor(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// A body from mass, centre of mass and inertia about the centre of mass.
    pub const fn new(mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) -> Self {
        LinkInertial { mass, com, inertia }
    }

    /// A point mass at `com`.
    pub const fn point_mass(mass: f64, com: Vector3<f64>) -> Self {
        LinkInertial {
            mass,
            com,
            inertia: inertia_tensor(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        }
    }

    /// The same body expressed in frame `P`, given this body's frame `B` as `p_t_b`
    /// (the pose of `B` in `P`).
    pub fn transformed(&self, p_t_b: &Isometry3<f64>) -> Self {
        let r = p_t_b.rotation.to_rotation_matrix().into_inner();
        LinkInertial {
            mass: self.mass,
            com: r * self.com + p_t_b.translation.vector,
            inertia: r * self.inertia * r.transpose(),
        }
    }

    /// Both bodies welded together, in the frame they share.
    ///
    /// Inertias are moved to the joint centre of mass with the parallel-axis theorem.
    /// Two massless bodies give a massless body at the origin (not NaN).
    pub fn combine(&self, other: &LinkInertial) -> Self {
        let mass = self.mass + other.mass;
        let com = if mass != 0.0 {
            (self.com * self.mass + other.com * other.mass) / mass
        } else {
            Vector3::zeros()
        };
        let inertia = self.inertia
            + other.inertia
            + steiner(self.mass, &(self.com - com))
            + steiner(other.mass, &(other.com - com));
        LinkInertial { mass, com, inertia }
    }

    /// Mass times the centre of mass: the first moment about the frame origin, kg·m.
    pub fn first_moment(&self) -> Vector3<f64> {
        self.com * self.mass
    }

    /// Rotational inertia about the frame origin (not the centre of mass), kg·m².
    pub fn inertia_about_origin(&self) -> Matrix3<f64> {
        self.inertia + steiner(self.mass, &self.com)
    }
}

/// Parallel-axis term `m (|d|² E - d dᵀ)`: the extra inertia of mass `m` seen from a
/// point offset by `-d` from its centre of mass.
pub fn steiner(mass: f64, d: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mass
}

/// FR3 links 1..=7, each in its own link frame (`fr3.urdf` `<inertial>`, rpy 0).
pub const FR3_LINK_INERTIALS: [LinkInertial; 7] = [
    LinkInertial::new(
        2.9274653454,
        Vector3::new(0.0000004128, -0.0181251324, -0.0386035970),
        inertia_tensor(
            0.023927316485107913,
            1.3317903455714081e-05,
            -0.00011404774918616684,
            0.0224821613275756,
            -0.0019950320628240115,
            0.006350098258530016,
        ),
    ),
    LinkInertial::new(
        2.9355370338,
        Vector3::new(0.0031828864, -0.0743221644, 0.0088146084),
        inertia_tensor(
            0.041938946257609425,
            0.00020257331521090626,
            0.004077784227179924,
            0.02514514885014724,
            -0.0042252158006570156,
            0.06170214472888839,
        ),
    ),
    LinkInertial::new(
        2.2449013699,
        Vector3::new(0.0407015686, -0.0048200565, -0.0289730823),
        inertia_tensor(
            0.02410142547240885,
            0.002404694559042109,
            -0.002856269270114313,
            0.01974053266708178,
            -0.002104212683891874,
            0.019044494482244823,
        ),
    ),
    LinkInertial::new(
        2.6155955791,
        Vector3::new(-0.0459100965, 0.0630492960, -0.0085187868),
        inertia_tensor(
            0.03452998321913202,
            0.01322552265982813,
            0.01015142998484113,
            0.028881621933049058,
            -0.0009762833870704552,
            0.04125471171146641,
        ),
    ),
    LinkInertial::new(
        2.3271207594,
        Vector3::new(-0.0016039605, 0.0292536262, -0.0972965990),
        inertia_tensor(
            0.051610278463662895,
            -0.005715173387783472,
            -0.0035673167625872135,
            0.04787729713371481,
            0.010673985108535986,
            0.016423625579357254,
        ),
    ),
    LinkInertial::new(
        1.8170376524,
        Vector3::new(0.0597131221, -0.0410294666, -0.0101692726),
        inertia_tensor(
            0.005412333594383447,
            0.006193456360285834,
            0.0014219289306117652,
            0.014058329545509979,
            -0.0013140753741120031,
            0.016080817924212554,
        ),
    ),
    LinkInertial::new(
        0.6271432862,
        Vector3::new(0.0045225817, 0.0086261921, -0.0161633251),
        inertia_tensor(
            0.00021092389150104718,
            -2.433299114461931e-05,
            4.564480393778983e-05,
            0.00017718568002411474,
            8.744070223226438e-05,
            5.993190599659971e-05,
        ),
    ),
];

/// The Franka Hand body (without fingers) in the hand frame
/// (`franka_hand_inertials.yaml`, `hand`).
pub const HAND_BODY: LinkInertial = LinkInertial::new(
    0.6544,
    Vector3::new(-0.0000376, 0.0119128, 0.0207260),
    inertia_tensor(0.00186, 0.0, 0.0, 0.00030, -0.00002, 0.00174),
);

/// One Franka Hand finger in its own finger frame (`franka_hand_inertials.yaml`,
/// `leftfinger`; the right finger shares the values).
pub const HAND_FINGER: LinkInertial = LinkInertial::new(
    0.0291,
    Vector3::new(0.0, 0.0152850, 0.0219675),
    inertia_tensor(0.00000849, 0.0, 0.0, 0.00000853, -0.00000106, 0.00000177),
);

/// Height of the finger joints above the hand frame origin, m (`franka_hand.xacro`).
pub const FINGER_JOINT_Z: f64 = 0.0584;

/// Maximum Franka Hand opening (distance the two fingers travel together), m.
pub const HAND_MAX_WIDTH: f64 = 0.08;

/// The Franka Hand (body and both fingers) as one rigid body in the flange frame, with
/// the fingers `width` apart from closed (clamped to `0..=HAND_MAX_WIDTH`; NaN → 0).
///
/// The right finger is the left one turned half a turn about the hand z axis: the
/// xacro draws its mesh that way and puts its collision boxes at -y, while the yaml
/// reuses the left finger's numbers (a YAML alias) in the finger's own frame.
pub fn franka_hand(width: f64) -> LinkInertial {
    let half = if width > 0.0 {
        width.min(HAND_MAX_WIDTH) * 0.5
    } else {
        0.0
    };
    let left = Isometry3::translation(0.0, half, FINGER_JOINT_Z);
    let right = Isometry3::translation(0.0, -half, FINGER_JOINT_Z)
        * Isometry3::rotation(Vector3::z() * core::f64::consts::PI);
    let in_hand = HAND_BODY
        .combine(&HAND_FINGER.transformed(&left))
        .combine(&HAND_FINGER.transformed(&right));
    in_hand.transformed(&flange_to_hand())
}

/// Link 7 with `payload` (given in the flange frame, as libfranka's `F_x_Cload`) welded
/// on: the body the last joint actually drives.
pub fn attach_to_link7(link7: &LinkInertial, payload_in_flange: &LinkInertial) -> LinkInertial {
    link7.combine(&payload_in_flange.transformed(&link7_to_flange()))
}

/// Reflected rotor inertia of the FR3 drives, kg m^2 (MuJoCo Menagerie's FR3, SPEC §4):
/// not part of the rigid-body model, but the drives accelerate it too.
pub const FR3_ARMATURE: [f64; 7] = [0.195, 0.195, 0.195, 0.195, 0.074, 0.074, 0.074];

#[cfg(test)]
mod tests {
    use super::*;

    fn point_cloud_inertia(points: &[(f64, Vector3<f64>)]) -> LinkInertial {
        // Reference by definition: sum of point masses, no parallel-axis algebra.
        let mass: f64 = points.iter().map(|p| p.0).sum();
        let com = points
            .iter()
            .fold(Vector3::zeros(), |acc, p| acc + p.1 * p.0)
            / mass;
        let mut inertia = Matrix3::zeros();
        for (m, r) in points {
            let d = r - com;
            inertia += (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * *m;
        }
        LinkInertial::new(mass, com, inertia)
    }

    #[test]
    fn combine_matches_summing_point_masses() {
        let pts = [
            (0.5, Vector3::new(0.1, -0.2, 0.3)),
            (1.5, Vector3::new(-0.05, 0.07, 0.01)),
            (0.25, Vector3::new(0.2, 0.2, -0.1)),
        ];
        let merged = pts.iter().fold(LinkInertial::ZERO, |acc, (m, r)| {
            acc.combine(&LinkInertial::point_mass(*m, *r))
        });
        let expected = point_cloud_inertia(&pts);
        assert!((merged.mass - expected.mass).abs() < 1e-15);
        assert!((merged.com - expected.com).norm() < 1e-15);
        assert!((merged.inertia - expected.inertia).abs().max() < 1e-15);
    }

    #[test]
    fn transformed_moves_points_rigidly() {
        let pts = [
            (0.3, Vector3::new(0.1, 0.0, 0.0)),
            (0.7, Vector3::new(0.0, 0.2, -0.1)),
        ];
        let body = point_cloud_inertia(&pts);
        let pose = Isometry3::new(Vector3::new(0.1, -0.3, 0.2), Vector3::new(0.3, -0.4, 1.1));
        let moved = pts.map(|(m, r)| (m, (pose * nalgebra::Point3::from(r)).coords));
        let expected = point_cloud_inertia(&moved);
        let got = body.transformed(&pose);
        assert!((got.com - expected.com).norm() < 1e-15);
        assert!((got.inertia - expected.inertia).abs().max() < 1e-15);
    }

    #[test]
    fn hand_mass_and_com_are_the_weighted_sum_of_its_parts() {
        let hand = franka_hand(0.0);
        assert!((hand.mass - (0.6544 + 2.0 * 0.0291)).abs() < 1e-15);
        // Closed fingers sit symmetric about the hand's x-z plane, so only the body's
        // own y offset survives; z is the mass-weighted height.
        let z = (0.6544 * 0.0207260 + 2.0 * 0.0291 * (0.0584 + 0.0219675)) / hand.mass;
        assert!((hand.com.z - z).abs() < 1e-15);
        let y_hand = 0.6544 * 0.0119128 / hand.mass;
        let x_hand = 0.6544 * -0.0000376 / hand.mass;
        // Hand frame is the flange turned -45° about z.
        let s = core::f64::consts::FRAC_1_SQRT_2;
        assert!((hand.com.x - s * (x_hand + y_hand)).abs() < 1e-15);
        assert!((hand.com.y - s * (y_hand - x_hand)).abs() < 1e-15);
    }

    #[test]
    fn opening_the_hand_only_adds_finger_spread_inertia() {
        let closed = franka_hand(0.0);
        let open = franka_hand(0.08);
        assert_eq!(franka_hand(1.0), open);
        assert_eq!(franka_hand(f64::NAN), closed);
        assert!((open.com - closed.com).norm() < 1e-15);
        // Each finger's centre of mass moves 0.04 m outwards along hand y, from
        // ±0.015285 to ±0.055285; the trace of a point's Steiner term is 2 m |d|² and
        // the common centre-of-mass offset cancels between the two fingers.
        let extra = open.inertia - closed.inertia;
        let expected = 2.0 * 0.0291 * 2.0 * (0.055285f64.powi(2) - 0.015285f64.powi(2));
        assert!((extra.trace() - expected).abs() < 1e-15);
    }

    #[test]
    fn attaching_a_point_payload_moves_it_by_the_flange_offset() {
        let p = LinkInertial::point_mass(1.0, Vector3::new(0.0, 0.0, 0.05));
        let l7 = attach_to_link7(&LinkInertial::ZERO, &p);
        assert!((l7.com - Vector3::new(0.0, 0.0, 0.157)).norm() < 1e-15);
    }
}
