//! `<cell>/health`: heartbeats and events from every process to the supervisor.

use iceoryx2::prelude::ZeroCopySend;

use crate::{FixedString, MessageHeader};

pub type ProcessName = FixedString<32>;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum HealthEvent {
    Heartbeat = 1,
    Started = 2,
    Warning = 3,
    Error = 4,
    Stopping = 5,
}

impl HealthEvent {
    pub fn from_raw(raw: u32) -> Option<Self> {
        use HealthEvent::*;
        [Heartbeat, Started, Warning, Error, Stopping].into_iter().find(|e| *e as u32 == raw)
    }
}

/// Counters are cumulative since the process started, so a lost heartbeat loses
/// no information and rates are differences between two heartbeats.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct HealthMessage {
    pub header: MessageHeader,
    pub process: ProcessName,
    pub pid: u32,
    /// A [`HealthEvent`] value.
    pub event: u32,
    pub uptime_ms: u64,
    /// Messages this process published on its main output.
    pub published: u64,
    /// Messages received on its main input.
    pub received: u64,
    /// Received messages rejected by validation.
    pub rejected: u64,
    /// Missing sequence numbers on its main input.
    pub sequence_gaps: u64,
    /// Input messages received but deliberately not processed: a consumer slower
    /// than its input takes the newest and skips the rest (inference).
    pub skipped: u64,
    /// Last sequence number published (or received, for pure consumers).
    pub last_sequence: u64,
    pub detail: FixedString<128>,
}

impl HealthMessage {
    pub fn new(header: MessageHeader, process: &str, pid: u32, event: HealthEvent) -> Self {
        Self {
            header,
            process: ProcessName::new(process),
            pid,
            event: event as u32,
            uptime_ms: 0,
            published: 0,
            received: 0,
            rejected: 0,
            sequence_gaps: 0,
            skipped: 0,
            last_sequence: 0,
            detail: FixedString::empty(),
        }
    }

    pub fn event(&self) -> Option<HealthEvent> {
        HealthEvent::from_raw(self.event)
    }
}
