//! From a camera frame to ranked 6-DoF grasp candidates in the world frame, the
//! step iii detection of the cell (SPEC §1, §2): the robot-aware crop from the
//! frame's arm poses, CeDiRNet and LocNet (`grasp_inference`), the depth at each
//! peak (median of a small window; no valid depth drops the peak with its reason),
//! the pose in the camera frame from the predicted Euler angles, and the world pose
//! through the camera extrinsics. For the RGB-D model it also computes the depth
//! channel (SPEC §2's encoding). [`PointCloudGrasp`] is the model-free policy (the
//! lowest edge point of the hanging cloth's point cloud). The inference process and `cell detect` both run
//! this crate, so what `cell detect` prints is what the cell publishes.
//!
//! For steps i and ii, two model-free locators: [`table_pick()`] (the highest point
//! of the cloth on the table, grasped from above) and [`hanging_lowest()`] (the
//! lowest point of the cloth hanging from a gripper, grasped horizontally).
//!
//! ```no_run
//! use grasp_detection::{CameraFrame, DetectorOptions, GraspDetector};
//! # fn f(frame: CameraFrame<'_>) -> Result<(), grasp_inference::InferenceError> {
//! let runtime = grasp_inference::Runtime::load(None)?;
//! let mut detector = GraspDetector::load(&runtime, "models/dense.onnx".as_ref(), "models/locnet.onnx".as_ref(), &DetectorOptions::default())?;
//! for c in detector.detect(&frame)?.candidates {
//!     println!("{:?} {} {}", c.image.pixel, c.image.confidence, c.world_from_grasp);
//! }
//! # Ok(()) }
//! ```

mod camera_frame;
mod candidate_message;
mod cloth_cloud;
mod depth_encoding;
mod depth_lookup;
mod detector;
pub mod grasp_pose;
mod hanging_lowest;
mod point_cloud_grasp;
mod table_pick;

pub use camera_frame::{CameraFrame, FrameGeometry};
pub use cloth_cloud::InvalidOption;
pub use candidate_message::{candidates_message, field_channel, field_channel_ids};
pub use depth_encoding::encode_depth;
pub use depth_lookup::{DepthWindow, NoDepth, MAX_DEPTH_WINDOW_PX};
pub use hanging_lowest::{hanging_lowest, HangingLowest, HangingLowestOptions, NoHangingLowest, HAND_CLEARANCE_M, MIN_APPROACH_HORIZONTAL};
pub use point_cloud_grasp::{Approach, NoPointCloudGrasp, PointCloudDetection, PointCloudGrasp, PointCloudOptions};
pub use table_pick::{table_pick, NoTablePick, TablePick, TablePickOptions, ELONGATION_RATIO};
pub use detector::{Detection, DetectionTimings, DetectorOptions, DropReason, DroppedGrasp, GraspDetector, WorldCandidate};
