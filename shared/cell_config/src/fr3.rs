//! Franka FR3 joint position limits (franka_description `joint_limits.yaml`), radians.
//!
//! The numbers live in `fr3_model::limits`; these names stay so existing callers of
//! `cell_config` keep compiling.

/// Lower joint position limits of the FR3, joints 1..=7.
pub const FR3_Q_LOWER: [f64; 7] = fr3_model::limits::Q_LOWER;
/// Upper joint position limits of the FR3, joints 1..=7.
pub const FR3_Q_UPPER: [f64; 7] = fr3_model::limits::Q_UPPER;

/// Whether `q` lies inside the FR3 joint limits (inclusive; NaN is outside).
pub fn fr3_within_limits(q: &[f64; 7]) -> bool {
    fr3_model::within_position_limits(q)
}
