//! What the frame loop has done, shared with the heartbeat thread: counters for the
//! supervisor and the start of the frame in progress, so a hung model shows as a
//! silent process.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use cell_contract::clock;
use cell_ipc::HealthCounters;

#[derive(Default)]
pub struct Progress {
    /// Candidate lists published (one per frame processed).
    pub published: AtomicU64,
    /// Frames received: processed or passed over in the queue.
    pub received: AtomicU64,
    /// Frames rejected (contract, size) or failed in the model.
    pub rejected: AtomicU64,
    /// Frames overwritten in the subscriber queue while the model ran.
    pub sequence_gaps: AtomicU64,
    /// Every camera frame not run through the model: passed over or overwritten.
    pub skipped: AtomicU64,
    pub last_sequence: AtomicU64,
    /// CLOCK_MONOTONIC ns at which the current frame (or the model load) began; 0 idle.
    busy_since_ns: AtomicU64,
    /// The last warning, for the supervisor's status.
    warning: Mutex<Option<String>>,
    /// Why the process is about to exit (a start that failed), sent as its last event.
    failure: Mutex<Option<String>>,
}

impl Progress {
    pub fn begin(&self) {
        self.busy_since_ns.store(clock::monotonic_ns().max(1), Ordering::Release);
    }

    pub fn end(&self) {
        self.busy_since_ns.store(0, Ordering::Release);
    }

    /// How long the current frame has been running, ns; 0 when idle.
    pub fn busy_for_ns(&self) -> u64 {
        match self.busy_since_ns.load(Ordering::Acquire) {
            0 => 0,
            since => clock::monotonic_ns().saturating_sub(since),
        }
    }

    pub fn warn(&self, message: String) {
        if let Ok(mut w) = self.warning.lock() {
            *w = Some(message);
        }
    }

    /// The reason the process stops on, reported as an Error event before it exits.
    pub fn fail(&self, message: String) {
        if let Ok(mut f) = self.failure.lock() {
            *f = Some(message);
        }
    }

    pub fn take_failure(&self) -> Option<String> {
        self.failure.lock().ok().and_then(|mut f| f.take())
    }

    /// The warning reported since the last call, if any.
    pub fn take_warning(&self) -> Option<String> {
        self.warning.lock().ok().and_then(|mut w| w.take())
    }

    pub fn counters(&self) -> HealthCounters {
        let get = |a: &AtomicU64| a.load(Ordering::Relaxed);
        HealthCounters {
            published: get(&self.published),
            received: get(&self.received),
            rejected: get(&self.rejected),
            sequence_gaps: get(&self.sequence_gaps),
            skipped: get(&self.skipped),
            last_sequence: get(&self.last_sequence),
        }
    }

    pub fn add(counter: &AtomicU64, n: u64) {
        counter.fetch_add(n, Ordering::Relaxed);
    }
}
