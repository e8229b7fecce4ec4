//! The cell's IPC contract: every message that crosses a process boundary, the
//! service names built from a cell name, and the QoS each service is created with.
//!
//! Every type here is `#[repr(C)]` plain data (no heap, no pointers, no `Drop`) so it
//! can live in iceoryx2 shared memory and be read by a process built from another
//! language (the ZED bridge is Python). Change a layout, bump [`CONTRACT_VERSION`].

pub mod arm;
pub mod arm_faults;
pub mod candidates;
pub mod clock;
pub mod error;
pub mod fields;
pub mod fixed_string;
pub mod frame;
pub mod geometry;
pub mod header;
pub mod health;
pub mod holding_move;
pub mod qos;
pub mod sequence_tracker;
pub mod service_names;
pub mod supervisor;
pub mod trajectory;
pub mod trial;
pub mod transform_conversion;
pub mod version;

pub use arm::{
    commander_flags, realtime_flags, ArmCommand, ArmCommandKind, ArmId, ArmMode, ArmState, CommandSource, GripperCommand, LoopTiming, StretchParams,
};
pub use candidates::{GraspCandidate, GraspCandidates, MAX_GRASP_CANDIDATES};
pub use error::ContractError;
pub use fields::{FieldChannel, FieldsHeader, MAX_FIELD_CHANNELS};
pub use fixed_string::FixedString;
pub use frame::{split_payload_mut, DepthSource, FrameHeader, FrameLayout, FrameView, PixelFormat, FRAME_PAYLOAD_ALIGNMENT};
pub use geometry::{CameraIntrinsics, Transform};
pub use header::MessageHeader;
pub use health::{HealthEvent, HealthMessage, ProcessName};
pub use holding_move::{HoldingMoveRequest, HoldingMoveState, HoldingMoveStatus, HoldingPose};
pub use qos::ServiceQos;
pub use sequence_tracker::SequenceTracker;
pub use service_names::{ServiceNames, DEFAULT_CELL_NAME};
pub use supervisor::{ProcessRunState, ProcessStatus, SupervisorControl, SupervisorStatus};
pub use trajectory::{JointTrajectory, TrajectoryPoint, MAX_TRAJECTORY_POINTS};
pub use trial::{GraspAttemptState, GraspAttemptStatus, TrialCommand, TrialCommandKind};
pub use version::{CONTRACT_VERSION, CONTRACT_VERSION_ATTRIBUTE};
