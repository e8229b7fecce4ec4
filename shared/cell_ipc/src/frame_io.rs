//! Writing and reading camera frames in place in shared memory.

use cell_contract::{FrameHeader, FrameLayout, FrameView, MessageHeader};

use crate::{FramePublisher, FrameSubscriber, IpcError};

/// Loans a frame, lets `fill` write header and payload in place, stamps and sends
/// it. The frame is never built on the stack or in a heap buffer of its own.
pub fn publish_frame(
    publisher: &FramePublisher,
    layout: FrameLayout,
    sequence: u64,
    fill: impl FnOnce(&mut FrameHeader, &mut [u8]),
) -> Result<(), IpcError> {
    let err = |operation, e: &dyn core::fmt::Debug| IpcError::Service {
        service: "camera/frame".into(),
        operation,
        reason: format!("{e:?}"),
    };
    let mut sample = publisher.loan_slice_uninit(layout.payload_len()).map_err(|e| err("loan", &e))?;
    let payload = sample.payload_mut();
    // SAFETY: the payload lives in a mapped shared-memory segment, whose bytes are
    // always initialised memory (zero pages or earlier samples); `fill` overwrites
    // every byte of the layout before the sample is sent.
    let payload: &mut [u8] = unsafe { core::slice::from_raw_parts_mut(payload.as_mut_ptr().cast::<u8>(), payload.len()) };
    let mut header = FrameHeader::for_layout(layout, MessageHeader::now(sequence));
    fill(&mut header, payload);
    header.header = MessageHeader::now(sequence);
    *sample.user_header_mut() = header;
    // SAFETY: every payload byte was written above.
    let sample = unsafe { sample.assume_init() };
    sample.send().map(|_| ()).map_err(|e| err("send", &e))
}

/// Receives every pending frame, validating each one. Valid frames go to
/// `on_frame`, invalid ones to `on_rejected` with the reason; a transport error
/// ends the drain.
pub fn drain_frames(
    subscriber: &FrameSubscriber,
    mut on_frame: impl FnMut(&FrameView<'_>),
    mut on_rejected: impl FnMut(&cell_contract::ContractError),
) -> Result<usize, IpcError> {
    let mut count = 0;
    loop {
        let sample = subscriber.receive().map_err(|e| IpcError::Service {
            service: "camera/frame".into(),
            operation: "receive",
            reason: format!("{e:?}"),
        })?;
        let Some(sample) = sample else { return Ok(count) };
        count += 1;
        match FrameView::new(sample.user_header(), sample.payload()) {
            Ok(view) => on_frame(&view),
            Err(e) => on_rejected(&e),
        }
    }
}

/// The newest pending frame, still in shared memory, and what was passed over to
/// reach it.
pub struct NewestFrame {
    pub sample: iceoryx2::sample::Sample<iceoryx2::prelude::ipc::Service, [u8], FrameHeader>,
    /// Older pending frames received and released unread.
    pub passed_over: usize,
}

impl NewestFrame {
    /// The frame, validated against the contract.
    pub fn view(&self) -> Result<FrameView<'_>, cell_contract::ContractError> {
        FrameView::new(self.sample.user_header(), self.sample.payload())
    }
}

/// Receives pending frames until the queue is empty and keeps only the last: a
/// consumer slower than the camera works on the newest frame. One frame is borrowed
/// at a time (the frame QoS allows one), so each older one is released before its
/// successor is taken.
pub fn receive_newest_frame(subscriber: &FrameSubscriber) -> Result<Option<NewestFrame>, IpcError> {
    let err = |operation, e: &dyn core::fmt::Debug| IpcError::Service {
        service: "camera/frame".into(),
        operation,
        reason: format!("{e:?}"),
    };
    let mut passed_over = 0;
    loop {
        let Some(sample) = subscriber.receive().map_err(|e| err("receive", &e))? else { return Ok(None) };
        if subscriber.has_samples().map_err(|e| err("has_samples", &e))? {
            passed_over += 1;
            continue;
        }
        return Ok(Some(NewestFrame { sample, passed_over }));
    }
}
