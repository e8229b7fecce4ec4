//! The transport layer of the cell: the only crate that knows how contract types
//! map onto iceoryx2 services. Processes ask for ports by meaning
//! (`frame_publisher`, `health_subscriber`), never by string.

mod cell_node;
mod cell_root;
mod error;
mod frame_io;
mod health_reporter;
mod node_hygiene;
mod service_listing;
mod shm_budget;
mod trajectory_io;

pub use cell_node::{
    ArmCommandPublisher, CandidatesPublisher, CandidatesSubscriber, HoldingRequestPublisher, HoldingRequestSubscriber, HoldingStatusPublisher, HoldingStatusSubscriber, ArmCommandSubscriber, ArmStatePublisher, ArmStateSubscriber, GripperCommandPublisher,
    GripperCommandSubscriber, TrajectoryPublisher, TrajectorySubscriber, CellNode, ControlListener, ControlNotifier, FieldsPublisher, FieldsSubscriber, FramePublisher, FrameSubscriber, HealthPublisher,
    HealthSubscriber, StatusPublisher, StatusSubscriber, TrialCommandPublisher, TrialCommandSubscriber, GraspStatusPublisher, GraspStatusSubscriber,
};
pub use cell_root::{cell_config, cell_file_prefix, cell_root, ROOT_BASE};
pub use error::IpcError;
pub use frame_io::{drain_frames, publish_frame, receive_newest_frame, NewestFrame};
pub use health_reporter::{HealthCounters, HealthReporter};
pub use node_hygiene::{cleanup_dead_nodes, list_cell_nodes, NodeEntry, NodeLiveness};
pub use service_listing::{list_cell_services, ServiceEntry};
pub use trajectory_io::send_trajectory;
pub use shm_budget::{check_shared_memory, shared_memory_free_bytes, SHM_DIR};

pub use iceoryx2;
