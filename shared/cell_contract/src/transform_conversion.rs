//! The contract's column-major 4x4 `Transform` (FCI's `O_T_EE` layout) to and
//! from nalgebra isometries, for the processes that compute with the poses they
//! read and write.

use crate::Transform;
use nalgebra::{Isometry3, Matrix4, Rotation3, Translation3, UnitQuaternion};

/// A column-major 4x4 as an isometry (the rotation block re-orthonormalised).
pub fn transform_to_isometry(column_major: &[f64; 16]) -> Isometry3<f64> {
    let m = Matrix4::from_column_slice(column_major);
    let r = m.fixed_view::<3, 3>(0, 0).into_owned();
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&r));
    Isometry3::from_parts(Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]), rotation)
}

pub fn isometry_to_transform(iso: &Isometry3<f64>) -> Transform {
    let mut column_major = [0.0; 16];
    column_major.copy_from_slice(iso.to_homogeneous().as_slice());
    Transform { column_major }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let iso = Isometry3::new(nalgebra::Vector3::new(0.1, -0.2, 0.3), nalgebra::Vector3::new(0.4, -0.5, 0.6));
        let back = transform_to_isometry(&isometry_to_transform(&iso).column_major);
        assert!((back.to_homogeneous() - iso.to_homogeneous()).abs().max() < 1e-12);
    }
}
