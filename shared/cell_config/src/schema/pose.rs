use serde::{Deserialize, Serialize};

/// A rigid pose in the world frame (world Z up), the same form everywhere in the file:
/// `position` in metres and `euler_xyz` = (roll, pitch, yaw) in radians, extrinsic XYZ,
/// i.e. R = Rz(yaw) * Ry(pitch) * Rx(roll).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Metres, each |component| <= 10.
    pub position: [f64; 3],
    /// Radians (roll, pitch, yaw), each |angle| <= 2*pi.
    pub euler_xyz: [f64; 3],
}

impl Pose {
    /// The pose as a rigid transform (frame of the posed thing into the world).
    pub fn to_isometry(&self) -> nalgebra::Isometry3<f64> {
        let [roll, pitch, yaw] = self.euler_xyz;
        let [x, y, z] = self.position;
        // nalgebra's from_euler_angles is R = Rz(yaw) Ry(pitch) Rx(roll), the file's convention.
        nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(x, y, z), nalgebra::UnitQuaternion::from_euler_angles(roll, pitch, yaw))
    }

    /// Euclidean distance between the two positions, in metres.
    pub fn distance_to(&self, other: &Pose) -> f64 {
        let d: f64 = self
            .position
            .iter()
            .zip(other.position.iter())
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        d.sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_turns_about_world_z_then_translates() {
        let p = Pose { position: [1.0, 2.0, 3.0], euler_xyz: [0.0, 0.0, -std::f64::consts::FRAC_PI_2] };
        let x_axis = p.to_isometry() * nalgebra::Point3::new(1.0, 0.0, 0.0);
        assert!((x_axis - nalgebra::Point3::new(1.0, 1.0, 3.0)).norm() < 1e-12, "{x_axis}");
    }

    #[test]
    fn roll_then_pitch_then_yaw_is_the_files_convention() {
        let (r, p, y) = (0.3, -0.2, 1.1);
        let pose = Pose { position: [0.0; 3], euler_xyz: [r, p, y] };
        let expected = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), y)
            * nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), p)
            * nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), r);
        let got = pose.to_isometry().rotation.to_rotation_matrix();
        assert!((got.matrix() - expected.matrix()).abs().max() < 1e-12);
    }
}
