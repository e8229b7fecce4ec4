use cell_contract::{clock, HealthEvent, HealthMessage, MessageHeader};

use crate::{HealthPublisher, IpcError};

/// Cumulative counters a process reports with every heartbeat.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct HealthCounters {
    pub published: u64,
    pub received: u64,
    pub rejected: u64,
    pub sequence_gaps: u64,
    pub skipped: u64,
    pub last_sequence: u64,
}

/// Publishes a process's heartbeats and events on `<cell>/health`.
pub struct HealthReporter {
    publisher: HealthPublisher,
    process: String,
    pid: u32,
    started_ns: u64,
    sequence: u64,
}

impl HealthReporter {
    pub fn new(publisher: HealthPublisher, process: &str) -> Self {
        Self {
            publisher,
            process: process.to_owned(),
            pid: std::process::id(),
            started_ns: clock::monotonic_ns(),
            sequence: 0,
        }
    }

    pub fn heartbeat(&mut self, counters: &HealthCounters) -> Result<(), IpcError> {
        self.send(HealthEvent::Heartbeat, counters, "")
    }

    /// An event with a human-readable detail (warnings show up in `cell status`).
    pub fn event(&mut self, event: HealthEvent, counters: &HealthCounters, detail: &str) -> Result<(), IpcError> {
        self.send(event, counters, detail)
    }

    /// The reason a process is about to exit on, as an Error event the supervisor
    /// keeps in its status; then a second's wait, because the sample lives in this
    /// process's segment and the exit unmaps it (a loaded machine delays the
    /// supervisor's ticks).
    pub fn last_words(&mut self, counters: &HealthCounters, reason: &str) {
        if self.send(HealthEvent::Error, counters, reason).is_ok() {
            std::thread::sleep(std::time::Duration::from_secs(1));
        }
    }

    fn send(&mut self, event: HealthEvent, c: &HealthCounters, detail: &str) -> Result<(), IpcError> {
        let now = clock::monotonic_ns();
        let mut message = HealthMessage::new(MessageHeader::new(self.sequence, now), &self.process, self.pid, event);
        message.uptime_ms = (now - self.started_ns) / 1_000_000;
        message.published = c.published;
        message.received = c.received;
        message.rejected = c.rejected;
        message.sequence_gaps = c.sequence_gaps;
        message.skipped = c.skipped;
        message.last_sequence = c.last_sequence;
        message.detail = cell_contract::FixedString::new(detail);
        self.sequence += 1;
        self.publisher.send_copy(message).map(|_| ()).map_err(|e| IpcError::Service {
            service: "health".into(),
            operation: "send",
            reason: format!("{e:?}"),
        })
    }
}
