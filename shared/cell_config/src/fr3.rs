//! Franka FR3 joint position limits (franka_description `joint_limits.yaml`), radians.

/// Lower joint position limits of the FR3, joints 1..=7.
pub const FR3_Q_LOWER: [f64; 7] = [-2.7437, -1.7837, -2.9007, -3.0421, -2.8065, 0.5445, -3.0159];
/// Upper joint position limits of the FR3, joints 1..=7.
pub const FR3_Q_UPPER: [f64; 7] = [2.7437, 1.7837, 2.9007, -0.1518, 2.8065, 4.5169, 3.0159];

/// Whether `q` lies inside the FR3 joint limits (inclusive; NaN is outside).
pub fn fr3_within_limits(q: &[f64; 7]) -> bool {
    q.iter()
        .zip(FR3_Q_LOWER.iter().zip(FR3_Q_UPPER.iter()))
        .all(|(v, (lo, hi))| (*lo..=*hi).contains(v))
}
