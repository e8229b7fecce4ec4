//! `collision_world`: what the planner must not hit, as parry3d shapes.
//!
//! * [`arm_geometry`]: the FR3 and Franka Hand as capsules (franka_description's
//!   collision model, SPEC §4), posed from joint angles, plus the lever-arm bounds
//!   that turn a joint step into a worst-case Cartesian displacement;
//! * [`cloth_obstacle`]: the hanging cloth from one depth image, as spheres, and
//!   [`depth_snapshot`]: the decimated depth of a camera frame it is built from;
//! * [`world`]: both arms, the fixed boxes of `[world]` (table, boundary walls), the
//!   camera and the cloth, and the checks (self, arm-arm, fixed, cloth).
//!
//! ```
//! let cfg = cell_config::load_embedded_default().unwrap().config;
//! let world = collision_world::CollisionWorld::from_config(&cfg);
//! let q_right = cfg.arms.right.q_start;
//! assert!(world.check(cell_contract::ArmId::Right, &q_right, collision_world::ClothContact::Forbidden).is_ok());
//! ```

pub mod arm_geometry;
pub mod cloth_obstacle;
pub mod depth_snapshot;
pub mod world;

pub use arm_geometry::{ArmPart, PosedArm, ARM_CAPSULES};
pub use cloth_obstacle::{cloth_from_depth, ClothObstacle, DepthImage};
pub use depth_snapshot::DepthSnapshot;
pub use world::{ClothContact, Collision, CollisionWorld, Obstacle};
