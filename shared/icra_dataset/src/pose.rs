use std::path::Path;

use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use crate::error::DatasetError;
use crate::json::JsonDoc;

/// A rigid pose as the dataset stores it.
///
/// `euler_xyz` is (roll, pitch, yaw) in the extrinsic XYZ convention,
/// R = Rz(yaw) · Ry(pitch) · Rx(roll) (SPEC §3; the grasp-pixel test on the
/// real samples would fail under any other order).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub position: [f64; 3],
    pub euler_xyz: [f64; 3],
}

impl Pose {
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let [roll, pitch, yaw] = self.euler_xyz;
        // nalgebra's `from_euler_angles` composes exactly Rz(yaw) Ry(pitch) Rx(roll);
        // the unit tests pin that against explicit matrices.
        let rotation = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
        let [x, y, z] = self.position;
        Isometry3::from_parts(Translation3::new(x, y, z), rotation)
    }

    /// Inverse of [`Pose::to_isometry`]. At pitch = ±π/2 the angles are not
    /// unique; the rotation they describe still is, which is what round-trips.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Pose {
        let m: Rotation3<f64> = iso.rotation.to_rotation_matrix();
        let m = m.matrix();
        // With R = Rz Ry Rx: R20 = -sin(pitch), R00/R10 = cos(pitch)·(cos, sin)(yaw),
        // R21/R22 = cos(pitch)·(sin, cos)(roll). atan2 of the column norm keeps
        // pitch accurate near ±pi/2, where asin loses digits.
        let cos_pitch = m[(0, 0)].hypot(m[(1, 0)]);
        let pitch = (-m[(2, 0)]).atan2(cos_pitch);
        let (roll, yaw) = if cos_pitch > 1e-10 {
            (m[(2, 1)].atan2(m[(2, 2)]), m[(1, 0)].atan2(m[(0, 0)]))
        } else {
            // Gimbal lock: only roll ∓ yaw is defined. Putting it all in yaw
            // gives R01 = -sin(yaw), R11 = cos(yaw) for either sign of pitch.
            // (nalgebra's `euler_angles` does not round-trip these cases.)
            (0.0, (-m[(0, 1)]).atan2(m[(1, 1)]))
        };
        let t = iso.translation.vector;
        Pose {
            position: [t.x, t.y, t.z],
            euler_xyz: [roll, pitch, yaw],
        }
    }

    /// 4x4 homogeneous matrix, column-major (OpenGL / nalgebra storage order).
    pub fn to_matrix_column_major(&self) -> [f64; 16] {
        let m = self.to_isometry().to_homogeneous();
        let mut out = [0.0; 16];
        out.copy_from_slice(m.as_slice());
        out
    }
}

/// Reads `{"position_in_meters":{x,y,z},"rotation_euler_xyz_in_radians":{roll,pitch,yaw}}`.
pub fn read_pose_json(path: &Path) -> Result<Pose, DatasetError> {
    let doc = JsonDoc::read(path, "a pose JSON")?;
    pose_from_doc(&doc)
}

pub(crate) fn pose_from_doc(doc: &JsonDoc) -> Result<Pose, DatasetError> {
    let p = "position_in_meters";
    let r = "rotation_euler_xyz_in_radians";
    Ok(Pose {
        position: [
            doc.finite(&format!("{p}.x"))?,
            doc.finite(&format!("{p}.y"))?,
            doc.finite(&format!("{p}.z"))?,
        ],
        euler_xyz: [
            doc.finite(&format!("{r}.roll"))?,
            doc.finite(&format!("{r}.pitch"))?,
            doc.finite(&format!("{r}.yaw"))?,
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    fn rx(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }
    fn ry(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    }
    fn rz(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// Deterministic spread of angles without pulling in a RNG crate.
    fn angle_triples() -> Vec<[f64; 3]> {
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let pi = std::f64::consts::PI;
        let mut out: Vec<[f64; 3]> = (0..200)
            .map(|_| {
                [
                    (next() * 2.0 - 1.0) * pi,
                    (next() * 2.0 - 1.0) * (pi / 2.0 - 1e-3),
                    (next() * 2.0 - 1.0) * pi,
                ]
            })
            .collect();
        // The dataset's annotation poses sit exactly on roll = -pi/2.
        out.push([-pi / 2.0, 2.220446049250313e-16, -pi / 2.0]);
        out.push([0.0, 0.0, 0.0]);
        out
    }

    #[test]
    fn convention_is_rz_ry_rx() {
        for e in angle_triples() {
            let pose = Pose { position: [0.0; 3], euler_xyz: e };
            let got = pose.to_isometry().rotation.to_rotation_matrix().into_inner();
            let want = rz(e[2]) * ry(e[1]) * rx(e[0]);
            assert!((got - want).abs().max() < 1e-12, "{e:?}");
        }
    }

    #[test]
    fn euler_round_trip() {
        for (i, e) in angle_triples().into_iter().enumerate() {
            let pose = Pose {
                position: [0.1 * i as f64, -0.3, 1.7],
                euler_xyz: e,
            };
            let back = Pose::from_isometry(&pose.to_isometry());
            for k in 0..3 {
                assert!((back.position[k] - pose.position[k]).abs() < 1e-12);
                let d = (back.euler_xyz[k] - e[k]).rem_euclid(2.0 * std::f64::consts::PI);
                let d = d.min(2.0 * std::f64::consts::PI - d);
                assert!(d < 1e-9, "{e:?} -> {:?}", back.euler_xyz);
            }
        }
    }

    #[test]
    fn gimbal_lock_round_trips_the_rotation() {
        let pi = std::f64::consts::PI;
        for e in [[0.3, pi / 2.0, -0.2], [1.0, -pi / 2.0, 2.0]] {
            let pose = Pose { position: [0.0; 3], euler_xyz: e };
            let iso = pose.to_isometry();
            let back = Pose::from_isometry(&iso).to_isometry();
            assert!(iso.rotation.angle_to(&back.rotation) < 1e-9);
        }
    }

    #[test]
    fn column_major_matrix_matches_isometry() {
        for e in angle_triples().into_iter().take(20) {
            let pose = Pose {
                position: [0.5, -1.25, 2.0],
                euler_xyz: e,
            };
            let m = pose.to_matrix_column_major();
            let iso = pose.to_isometry();
            let p = Vector3::new(0.3, -0.7, 1.1);
            let want = iso.transform_point(&p.into());
            // Element (row r, col c) lives at m[c * 4 + r].
            for r in 0..3 {
                let got = m[r] * p.x + m[4 + r] * p.y + m[8 + r] * p.z + m[12 + r];
                assert!((got - want[r]).abs() < 1e-12);
            }
            assert_eq!([m[3], m[7], m[11], m[15]], [0.0, 0.0, 0.0, 1.0]);
            assert_eq!([m[12], m[13], m[14]], pose.position);
        }
    }
}
