//! Grasp candidates (points with their approach and closing axes in the world, and
//! their pixels on the image) and the planner's chosen grasp.

use cell_contract::transform_conversion::transform_to_isometry;
use cell_contract::{GraspAttemptStatus, GraspCandidates};
use nalgebra::Vector3;
use rerun::{Arrows3D, Points2D, Points3D, RecordingStream, TransformAxes3D};

use crate::entity_paths::{CAMERA_CANDIDATES, CANDIDATES, CANDIDATE_AXES, CHOSEN_GRASP};
use crate::poses::{contract_transform, f32_vector};
use crate::RecordingError;

/// Length of the drawn approach axis (gripper z) and closing axis (gripper x), metres.
pub const APPROACH_AXIS_M: f64 = 0.06;
pub const CLOSING_AXIS_M: f64 = 0.03;
const BEST: [u8; 4] = [40, 220, 80, 255];
const OTHER: [u8; 4] = [240, 200, 40, 255];
const APPROACH: [u8; 4] = [60, 110, 255, 255];
const CLOSING: [u8; 4] = [255, 70, 60, 255];

/// One candidate as drawn: where, its two axes, and its label.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnCandidate {
    pub position: [f32; 3],
    pub approach: [f32; 3],
    pub closing: [f32; 3],
    pub pixel: [f32; 2],
    pub label: String,
}

/// The candidates of a list, best first, with pixels on an image logged at 1/`camera_factor`.
pub fn drawn_candidates(list: &GraspCandidates, camera_factor: u32) -> Vec<DrawnCandidate> {
    let s = camera_factor.max(1) as f64;
    list.as_slice()
        .iter()
        .enumerate()
        .map(|(rank, c)| {
            let pose = transform_to_isometry(&c.world_from_grasp.column_major);
            DrawnCandidate {
                position: f32_vector(&pose.translation.vector),
                approach: f32_vector(&(pose.rotation * Vector3::z() * APPROACH_AXIS_M)),
                closing: f32_vector(&(pose.rotation * Vector3::x() * CLOSING_AXIS_M)),
                pixel: [(c.pixel[0] / s) as f32, (c.pixel[1] / s) as f32],
                label: format!("#{rank} {:.3}", c.confidence),
            }
        })
        .collect()
}

/// Logs a candidate list (an empty one clears the previous); a list that breaks the
/// contract is refused with the reason.
pub fn log_candidates(rec: &RecordingStream, list: &GraspCandidates, camera_factor: u32) -> Result<(), RecordingError> {
    list.validate()?;
    let drawn = drawn_candidates(list, camera_factor);
    let colors: Vec<[u8; 4]> = (0..drawn.len()).map(|i| if i == 0 { BEST } else { OTHER }).collect();
    let labels: Vec<&str> = drawn.iter().map(|d| d.label.as_str()).collect();
    rec.log(
        CANDIDATES,
        &Points3D::new(drawn.iter().map(|d| d.position))
            .with_radii([0.008_f32])
            .with_colors(colors.clone())
            .with_labels(labels.clone()),
    )?;
    let origins = drawn.iter().flat_map(|d| [d.position, d.position]);
    let vectors = drawn.iter().flat_map(|d| [d.approach, d.closing]);
    let axis_colors = drawn.iter().flat_map(|_| [APPROACH, CLOSING]);
    rec.log(CANDIDATE_AXES, &Arrows3D::from_vectors(vectors).with_origins(origins).with_colors(axis_colors))?;
    rec.log(
        CAMERA_CANDIDATES,
        &Points2D::new(drawn.iter().map(|d| d.pixel))
            .with_radii([3.0_f32])
            .with_colors(colors)
            .with_labels(labels),
    )?;
    Ok(())
}

/// Whether a grasp status carries a chosen grasp: the planner fills the pose in
/// once it has planned the grasp motion (its trajectory id).
pub fn has_chosen_grasp(status: &GraspAttemptStatus) -> bool {
    status.trajectory_id != 0
}

/// Logs the chosen grasp's pose, with axes.
pub fn log_chosen_grasp(rec: &RecordingStream, status: &GraspAttemptStatus) -> Result<(), RecordingError> {
    rec.log(CHOSEN_GRASP, &contract_transform(&status.world_from_grasp))?;
    rec.log(CHOSEN_GRASP, &TransformAxes3D::new(0.1_f32))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use cell_contract::transform_conversion::isometry_to_transform;
    use cell_contract::{GraspCandidate, MessageHeader};
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    #[test]
    fn candidates_are_drawn_with_their_axes_in_the_world() {
        // Gripper z (approach) along world -z, x (closing) along world +y.
        let rotation = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, std::f64::consts::FRAC_PI_2);
        let pose = Isometry3::from_parts(Translation3::new(0.4, -0.1, 0.9), rotation);
        let mut list = GraspCandidates::new(MessageHeader::new(0, 0), 7, 0);
        list.push(GraspCandidate::new(
            [800.0, 400.0],
            0.9,
            isometry_to_transform(&pose),
            isometry_to_transform(&pose),
            true,
        ));
        list.push(GraspCandidate::new(
            [100.0, 40.0],
            0.5,
            isometry_to_transform(&pose),
            isometry_to_transform(&pose),
            true,
        ));
        let drawn = drawn_candidates(&list, 4);
        assert_eq!(drawn.len(), 2);
        let near = |a: [f32; 3], b: [f32; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5);
        assert!(near(drawn[0].position, [0.4, -0.1, 0.9]), "{:?}", drawn[0]);
        assert!(near(drawn[0].approach, [0.0, 0.0, -APPROACH_AXIS_M as f32]), "{:?}", drawn[0]);
        assert!(near(drawn[0].closing, [0.0, CLOSING_AXIS_M as f32, 0.0]), "{:?}", drawn[0]);
        assert_eq!(drawn[0].pixel, [200.0, 100.0]);
        assert_eq!((drawn[0].label.as_str(), drawn[1].label.as_str()), ("#0 0.900", "#1 0.500"));
    }
}
