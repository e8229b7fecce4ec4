//! `fr3_model`: the Franka FR3 arm as pure functions.
//!
//! Limits ([`limits`]), the modified-DH kinematic chain ([`dh`], [`kinematics`]),
//! link inertials ([`inertial`]) and rigid-body dynamics ([`dynamics`]) bundled in
//! [`Fr3Model`]. Everything works on fixed-size arrays and nalgebra static types, so
//! nothing allocates and every function is safe to call from a 1 kHz control loop.
//!
//! Frames follow `shared/data/fr3/fr3.urdf` (and Pinocchio's reading of it): frame `i`
//! is link `i`'s frame, rotating about its own z axis by `q[i-1]`; the flange is
//! `link8`; the TCP is the Franka Hand's `hand_tcp`.
//!
//! ```
//! use fr3_model::{Fr3Model, Joints};
//! let model = Fr3Model::with_franka_hand();
//! let q: Joints = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
//! let tau_g = model.gravity(&q);
//! let tcp = fr3_model::tcp_pose(&q);
//! assert!(tau_g.iter().all(|t| t.is_finite()) && tcp.translation.vector.z > 0.4);
//! ```

pub mod dh;
pub mod dynamics;
pub mod inertial;
pub mod inverse_kinematics;
pub mod kinematics;
pub mod limits;
pub mod model;

/// One value per FR3 joint, joint 1 first (radians, rad/s, rad/s², Nm, ...).
pub type Joints = [f64; 7];

pub use dynamics::{coriolis, coriolis_matrix, gravity, mass_matrix, rnea, JointMatrix};
pub use inertial::{franka_hand, LinkInertial, FR3_ARMATURE, FR3_LINK_INERTIALS};
pub use kinematics::{
    flange_jacobian, flange_pose, forward_kinematics, tcp_jacobian, tcp_pose, tool_jacobian,
    tool_pose, Jacobian, LinkPoses,
};
pub use inverse_kinematics::{branch_of, ik_case_consistent, ik_solutions, ik_sweep, ik_sweep_closest, IkSolutions};
pub use limits::{velocity_limits, within_position_limits};
pub use model::Fr3Model;
