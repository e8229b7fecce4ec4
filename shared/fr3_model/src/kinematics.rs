//! Forward kinematics and geometric Jacobians of the FR3, in the base frame (`link0`).

use crate::dh::{flange_to_tcp, link7_to_flange, FR3_DH};
use crate::Joints;
use nalgebra::{Isometry3, IsometryMatrix3, SMatrix, Translation3, UnitQuaternion, Vector3};

/// Geometric Jacobian in the base frame: rows 0..3 map joint velocities to the linear
/// velocity of the frame origin, rows 3..6 to the angular velocity.
pub type Jacobian = SMatrix<f64, 6, 7>;

/// Poses of every FR3 frame in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkPoses {
    /// Link frames 1..=7 (`links[0]` is frame 1).
    pub links: [Isometry3<f64>; 7],
    /// The flange (`link8`).
    pub flange: Isometry3<f64>,
    /// The Franka Hand TCP.
    pub tcp: Isometry3<f64>,
}

/// Poses of frames 1..=7 in the base frame, rotation-matrix form (what the recursions
/// in this crate consume; quaternions would cost a conversion per use).
pub fn link_frames(q: &Joints) -> [IsometryMatrix3<f64>; 7] {
    let mut frames = [IsometryMatrix3::identity(); 7];
    let mut parent = IsometryMatrix3::identity();
    for (j, frame) in frames.iter_mut().enumerate() {
        parent *= FR3_DH[j].transform(q[j]);
        *frame = parent;
    }
    frames
}

fn to_isometry(t: &IsometryMatrix3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(t.translation.vector),
        UnitQuaternion::from_rotation_matrix(&t.rotation),
    )
}

/// Poses of frames 1..=7, the flange and the TCP at joint angles `q`.
pub fn forward_kinematics(q: &Joints) -> LinkPoses {
    let frames = link_frames(q);
    let links = frames.map(|f| to_isometry(&f));
    let flange = links[6] * link7_to_flange();
    LinkPoses {
        links,
        flange,
        tcp: flange * flange_to_tcp(),
    }
}

/// Pose of a tool frame given by its pose `flange_t_tool` in the flange frame.
pub fn tool_pose(q: &Joints, flange_t_tool: &Isometry3<f64>) -> Isometry3<f64> {
    let frames = link_frames(q);
    to_isometry(&frames[6]) * link7_to_flange() * flange_t_tool
}

/// Pose of the flange (`link8`).
pub fn flange_pose(q: &Joints) -> Isometry3<f64> {
    tool_pose(q, &Isometry3::identity())
}

/// Pose of the Franka Hand TCP.
pub fn tcp_pose(q: &Joints) -> Isometry3<f64> {
    tool_pose(q, &flange_to_tcp())
}

/// Geometric Jacobian of the tool frame `flange_t_tool` (see [`Jacobian`]).
///
/// Only the tool origin matters: the angular rows are the same for every frame on
/// link 7.
pub fn tool_jacobian(q: &Joints, flange_t_tool: &Isometry3<f64>) -> Jacobian {
    let frames = link_frames(q);
    let origin = to_isometry(&frames[6]) * link7_to_flange() * flange_t_tool;
    point_jacobian(&frames, &origin.translation.vector)
}

/// Jacobian of a point rigidly attached to link 7, at world position `p`.
pub(crate) fn point_jacobian(frames: &[IsometryMatrix3<f64>; 7], p: &Vector3<f64>) -> Jacobian {
    let mut jac = Jacobian::zeros();
    for (k, frame) in frames.iter().enumerate() {
        let z = frame.rotation * Vector3::z();
        let lever = p - frame.translation.vector;
        jac.fixed_view_mut::<3, 1>(0, k).copy_from(&z.cross(&lever));
        jac.fixed_view_mut::<3, 1>(3, k).copy_from(&z);
    }
    jac
}

/// Geometric Jacobian of the flange (`link8`).
pub fn flange_jacobian(q: &Joints) -> Jacobian {
    tool_jacobian(q, &Isometry3::identity())
}

/// Geometric Jacobian of the Franka Hand TCP.
pub fn tcp_jacobian(q: &Joints) -> Jacobian {
    tool_jacobian(q, &flange_to_tcp())
}
