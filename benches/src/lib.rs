//! Measurements of the cell's transport layer.
//!
//! `frame_handoff` (see `src/bin/frame_handoff.rs`) measures how long a camera frame
//! takes to get from one OS process to another: through iceoryx2 zero-copy shared
//! memory, exactly as the cell's camera and consumers do it (`cell_ipc::CellNode`,
//! `cell_contract::FrameHeader`), and through a Unix domain stream socket carrying the
//! same bytes. The binary re-executes itself as the subscriber child.

pub mod aligned_buffer;
pub mod bench;
pub mod cases;
pub mod child_main;
pub mod child_process;
pub mod frame_content;
pub mod iceoryx_handoff;
pub mod machine;
pub mod output;
pub mod pacing;
pub mod protocol;
pub mod stats;
pub mod torque_loop_timing;
pub mod transport;
pub mod uds_handoff;
pub mod wire;

pub use bench::{run_case, CaseResult, HandoffConfig, PublisherSide, RunContext};
pub use cases::SizeCase;
pub use protocol::{ChildArgs, ChildReport};
pub use stats::Summary;
pub use transport::Transport;
