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
