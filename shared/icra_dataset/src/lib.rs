//! Reader and checker for the ICRA 2024 Cloth Competition dataset
//! (SPEC §3): sample geometry, left image, depth, and the reports behind
//! `cell dataset inspect` / `cell dataset check`.
//!
//! Loading never panics on bad data: every failure is a [`DatasetError`]
//! that names the file, and where it applies the field and the value.

mod check;
mod crop;
mod depth;
mod error;
mod grasp;
mod image_load;
mod inspect;
mod intrinsics;
mod json;
pub mod layout;
mod observation;
mod observation_writer;
mod pose;
mod sample;

pub use check::{check_dataset, CheckReport, Problem};
pub use crop::{observation_crop, robot_aware_crop, Crop, ABOVE_GRIPPER_M};
pub use depth::{load_depth, read_depth_tiff, DepthMap, DepthSource};
pub use error::DatasetError;
pub use grasp::{read_grasp, read_grasp_annotation_json, Grasp, GraspAnnotation};
pub use image_load::{left_image_source, load_left_image, load_rgb_image, ImageSource, RgbImage};
pub use inspect::{inspect, CameraPoseReport, InspectReport};
pub use intrinsics::{read_intrinsics_json, CameraIntrinsics};
pub use observation::{load_observation, read_joints_json, Observation};
pub use observation_writer::{write_observation, ObservationImages};
pub use pose::{read_pose_json, Pose};
pub use sample::{list_samples, load_sample, Sample};
