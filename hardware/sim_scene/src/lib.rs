//! The simulated cell's cloth and what the simulated ZED camera sees of it, for
//! steps i and ii of the ICRA 2024 cloth competition task: the right arm picks the
//! crumpled cloth at its highest point and lifts it, the left arm grasps its lowest
//! point, the right lets go. The camera process calls [`ClothScene::update`] with
//! both grippers every frame and [`ClothScene::render`] into its frame buffers, so
//! the perception and grasping code run against the simulated arms as they would
//! against the real cell.
//!
//! # A kinematic model, not cloth physics
//!
//! The cloth is a grid of particles on its flat rest shape (see
//! [`ClothScene::rest_uv`]), placed by one of two closed-form models; nothing is
//! integrated over time, so a frame costs microseconds and every state is
//! reproducible from the seed.
//!
//! - **Pile** (on the table): the rest grid squeezed into the footprint
//!   `pile_min_m..pile_max_m`, raised to `table_top + 4 mm + h(x, y)` where `h` is a
//!   sum of 3-5 seeded Gaussian bumps scaled so that its maximum is the pile height
//!   drawn from `pile_height_m`. One bump dominates, so the highest point is a clear
//!   target. Pile number `k` after `n` drops is a function of (seed, k, n) only.
//! - **Drape** (hanging from a gripper holding particle g): each particle keeps its
//!   rest distance r to g exactly, and hangs below the TCP, fanned out sideways in
//!   the world y-z plane (facing the camera) by `0.35 r sin(phi - phi0)`, with phi
//!   its in-cloth direction from g and phi0 that of g's farthest corner, plus a
//!   smooth +-1 cm ripple in x. The farthest corner hangs plumb and is the lowest
//!   point. Particles that would go through the table lie on it.
//!
//! # Grasping
//!
//! A gripper that closes within `grasp_radius_m` of the cloth takes hold of the
//! nearest particle; one that opens lets go. Held by both, the cloth hangs from the
//! gripper that took hold first: the second gripper's particle is *not* pulled to
//! its TCP, so at the hand-over the cloth jumps to hang from the second gripper's
//! particle. Held by none, it falls back onto the table as a new pile.
//!
//! # Limits
//!
//! No dynamics (swinging, settling), no self-collision (a cloth held in its middle
//! hangs as two overlapping layers), no stretch, no contact with the arms; the
//! pile's surface is a heightfield, so it has no overhangs, and the part of a drape
//! still on the table is flattened rather than spread out. Rendering is flat-shaded
//! splats without lens distortion, noise or the ZED's stereo-matching artefacts.

mod camera;
mod cell_description;
mod drape;
mod error;
mod grid;
mod pile;
mod render;
mod scene;
mod settings;

pub use camera::SceneCamera;
pub use cell_description::{scene_camera, scene_settings};
pub use error::{SceneError, SettingViolation};
pub use scene::{ClothHold, ClothScene, Gripper};
pub use settings::SceneSettings;
