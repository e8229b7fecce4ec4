//! The inference process's parts: the frame step, the heartbeat thread, their shared
//! progress, and the grasp source as `[inference]` describes it (the detector is also
//! used by `cell detect`, so the offline command runs exactly what the process runs).

mod frame_step;
mod grasp_source;
mod heartbeat;
mod progress;

pub use frame_step::FrameStep;
pub use grasp_source::{load_detector, Found, GraspSource};
pub use heartbeat::Heartbeat;
pub use progress::Progress;
