//! An arm's measured state: its joints as time series, the FR3 as the viewer draws
//! it (the chain through the joint frames and the collision capsules, from forward
//! kinematics at the measured joints, in the base frame), the TCP the torque loop
//! reports, the gripper, and the TCP force while the arm stretches the cloth.

use cell_contract::{ArmId, ArmMode, ArmState};
use collision_world::arm_geometry::PosedArm;
use fr3_model::kinematics::forward_kinematics;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rerun::{Capsules3D, LineStrips3D, RecordingStream, Scalars, SeriesLines, TransformAxes3D};

use crate::entity_paths::{arm_base, arm_capsules, arm_force, arm_gripper, arm_joints, arm_links, arm_tcp};
use crate::poses::{contract_transform, f32_vector, isometry_transform, quaternion};
use crate::RecordingError;

const LINKS: [u8; 4] = [230, 230, 230, 255];
const CAPSULES: [u8; 4] = [150, 160, 175, 255];

/// Points of the chain: the base, joint frames 1..7, the flange and the TCP.
pub fn link_chain(q: &[f64; 7]) -> Vec<[f32; 3]> {
    let poses = forward_kinematics(q);
    let point = |p: &Isometry3<f64>| f32_vector(&p.translation.vector);
    std::iter::once([0.0; 3])
        .chain(poses.links.iter().map(point))
        .chain([point(&poses.flange), point(&poses.tcp)])
        .collect()
}

/// One capsule as Rerun draws it: from `start` along its local +z for `length`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawnCapsule {
    pub start: [f32; 3],
    pub rotation: UnitQuaternion<f64>,
    pub length: f32,
    pub radius: f32,
}

/// The FR3 + hand collision capsules at `q`, base frame.
pub fn capsules(q: &[f64; 7]) -> Vec<DrawnCapsule> {
    PosedArm::new(&Isometry3::identity(), q, 0.0)
        .capsules
        .iter()
        .map(|c| {
            let (a, b) = (c.segment.a, c.segment.b);
            let axis = Vector3::new((b.x - a.x) as f64, (b.y - a.y) as f64, (b.z - a.z) as f64);
            // A capsule's axis may point straight down, where rotation_between has no unique answer.
            let rotation = UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                if axis.z < 0.0 {
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                } else {
                    UnitQuaternion::identity()
                }
            });
            DrawnCapsule {
                start: [a.x, a.y, a.z],
                rotation,
                length: axis.norm() as f32,
                radius: c.radius,
            }
        })
        .collect()
}

/// The arm's base pose and the names of its joint series: static, once per recording.
pub fn log_arm_setup(rec: &RecordingStream, arm: ArmId, world_from_base: &Isometry3<f64>) -> Result<(), RecordingError> {
    rec.log_static(arm_base(arm), &isometry_transform(world_from_base))?;
    rec.log_static(arm_joints(arm), &SeriesLines::new().with_names((1..=7).map(|j| format!("q{j}"))))?;
    rec.log_static(arm_tcp(arm), &TransformAxes3D::new(0.1_f32))?;
    Ok(())
}

/// Logs one state; a state that breaks the contract is refused with the reason.
pub fn log_arm_state(rec: &RecordingStream, arm: ArmId, state: &ArmState) -> Result<(), RecordingError> {
    state.validate()?;
    rec.log(arm_joints(arm), &Scalars::new(state.q))?;
    rec.log(arm_gripper(arm), &Scalars::single(state.gripper_width_m))?;
    rec.log(arm_tcp(arm), &contract_transform(&state.base_from_tcp))?;
    rec.log(
        arm_links(arm),
        &LineStrips3D::new([link_chain(&state.q)]).with_radii([0.006_f32]).with_colors([LINKS]),
    )?;
    let drawn = capsules(&state.q);
    rec.log(
        arm_capsules(arm),
        &Capsules3D::from_lengths_and_radii(drawn.iter().map(|c| c.length), drawn.iter().map(|c| c.radius))
            .with_translations(drawn.iter().map(|c| c.start))
            .with_quaternions(drawn.iter().map(|c| quaternion(&c.rotation)))
            .with_colors([CAPSULES]),
    )?;
    if state.mode == ArmMode::Stretching as u32 {
        let f = state.force_tcp_n;
        rec.log(arm_force(arm), &Scalars::single((f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const Q_READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

    #[test]
    fn chain_ends_at_the_tcp_of_forward_kinematics() {
        let chain = link_chain(&Q_READY);
        assert_eq!(chain.len(), 10);
        let tcp = fr3_model::kinematics::tcp_pose(&Q_READY).translation.vector;
        let end = chain[9];
        assert!(
            (end[0] as f64 - tcp.x).abs() < 1e-6 && (end[2] as f64 - tcp.z).abs() < 1e-6,
            "{end:?} vs {tcp:?}"
        );
        // The ready pose: the hand in front of the base, below the elbow.
        assert!(end[0] > 0.2 && end[2] > 0.2 && end[2] < chain[4][2], "{chain:?}");
    }

    #[test]
    fn capsules_run_between_their_segment_ends() {
        let posed = PosedArm::new(&Isometry3::identity(), &Q_READY, 0.0);
        for (drawn, c) in capsules(&Q_READY).iter().zip(&posed.capsules) {
            let end = drawn.rotation * Vector3::new(0.0, 0.0, drawn.length as f64)
                + Vector3::new(drawn.start[0] as f64, drawn.start[1] as f64, drawn.start[2] as f64);
            let b = Vector3::new(c.segment.b.x as f64, c.segment.b.y as f64, c.segment.b.z as f64);
            assert!((end - b).norm() < 1e-5, "{drawn:?} ends at {end:?}, the capsule at {b:?}");
            assert_eq!(drawn.radius, c.radius);
        }
    }
}
