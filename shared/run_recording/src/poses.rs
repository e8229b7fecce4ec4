//! The cell's poses (f64 isometries, the contract's column-major 4x4) as Rerun
//! transforms (f32, translation + quaternion).

use cell_contract::transform_conversion::transform_to_isometry;
use cell_contract::Transform;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rerun::{Quaternion, Transform3D};

pub fn quaternion(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

/// A point or vector as Rerun takes it.
pub fn f32_vector(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

pub fn isometry_transform(pose: &Isometry3<f64>) -> Transform3D {
    Transform3D::from_translation_rotation(f32_vector(&pose.translation.vector), quaternion(&pose.rotation))
}

pub fn contract_transform(pose: &Transform) -> Transform3D {
    isometry_transform(&transform_to_isometry(&pose.column_major))
}
