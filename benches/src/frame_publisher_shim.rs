//! STOPGAP until `cell_contract::FrameHeader` implements `Default`.
//!
//! iceoryx2 0.10 puts `UserHeader: Default` on every loan API of a publisher
//! (`loan`, `loan_uninit`, `loan_slice`, `loan_slice_uninit`, `send_copy`: it writes
//! `UserHeader::default()` into each loaned chunk), and `FrameHeader` has no `Default`,
//! so `cell_ipc::FramePublisher` cannot loan a frame at all. Until the contract adds
//! `impl Default for FrameHeader`, the benchmark publishes through this publisher of
//! the *same* service: its user header is a `repr(transparent)` wrapper that reports
//! `FrameHeader`'s iceoryx2 type name, so size, alignment and type name match and the
//! service (created by the subscriber through `cell_ipc::CellNode::frame_subscriber`,
//! with the contract's QoS, alignment and version attribute) accepts it. The memory
//! path is identical: same segment layout, same loan, same send.
//!
//! Once `FrameHeader: Default` exists, replace [`open_frame_publisher`] with
//! `node.frame_publisher(&qos, len)` and delete this file.

use anyhow::{anyhow, Result};
use cell_contract::{FrameHeader, FrameLayout, MessageHeader, ServiceQos, FRAME_PAYLOAD_ALIGNMENT};
use cell_ipc::iceoryx2::port::publisher::Publisher;
use cell_ipc::iceoryx2::prelude::*;
use cell_ipc::CellNode;

/// `FrameHeader` with the `Default` iceoryx2 needs to loan.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(transparent)]
pub struct LoanableFrameHeader(pub FrameHeader);

impl Default for LoanableFrameHeader {
    fn default() -> Self {
        Self(FrameHeader::for_layout(FrameLayout::new(1, 1), MessageHeader::new(0, 0)))
    }
}

// SAFETY: repr(transparent) over FrameHeader, which is ZeroCopySend (repr(C), plain
// data); reporting FrameHeader's type name is sound because the layout is identical.
unsafe impl ZeroCopySend for LoanableFrameHeader {
    unsafe fn type_name() -> &'static str {
        // SAFETY: forwarding the contract type's own name.
        unsafe { <FrameHeader as ZeroCopySend>::type_name() }
    }
}

pub type LoanableFramePublisher = Publisher<ipc::Service, [u8], LoanableFrameHeader>;

/// Opens the existing `<cell>/camera/frame` service (created by the subscriber via
/// `cell_ipc`) and creates a publisher configured like `CellNode::frame_publisher`.
pub fn open_frame_publisher(node: &CellNode, qos: &ServiceQos, max_payload_bytes: usize) -> Result<LoanableFramePublisher> {
    let name = node.names().camera_frame();
    let service_name: ServiceName = name.as_str().try_into().map_err(|e| anyhow!("service name {name:?}: {e:?}"))?;
    let alignment = Alignment::new(FRAME_PAYLOAD_ALIGNMENT).expect("64 is a power of two");
    let service = node
        .node()
        .service_builder(&service_name)
        .publish_subscribe::<[u8]>()
        .user_header::<LoanableFrameHeader>()
        .payload_alignment(alignment)
        .open()
        .map_err(|e| anyhow!("service `{name}`: open for publishing failed: {e:?}"))?;
    service
        .publisher_builder()
        .initial_max_slice_len(max_payload_bytes)
        .allocation_strategy(AllocationStrategy::Static)
        .max_loaned_samples(qos.publisher_max_loans)
        .create()
        .map_err(|e| anyhow!("service `{name}`: create publisher failed: {e:?}"))
}
