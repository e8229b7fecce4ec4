//! What the real-time thread shares with its helper threads: atomics and one
//! fixed-capacity lock-free queue, so the loop never blocks or allocates to report.

use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};

use arm_control::Rejection;
use crossbeam_queue::ArrayQueue;

/// Something the loop wants logged and sent to the supervisor as an error event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoopEvent {
    Rejected(Rejection),
    /// Faults newly latched this tick (bits of `arm_faults`).
    FaultsRaised(u32),
    BackendError,
    RecoveryFailed,
}

const EVENT_CAPACITY: usize = 256;

pub struct LoopShared {
    pub events: ArrayQueue<LoopEvent>,
    /// Events dropped because the queue was full (a flood of bad input).
    pub events_dropped: AtomicU64,
    pub ticks: AtomicU64,
    pub states_published: AtomicU64,
    pub inputs_received: AtomicU64,
    pub inputs_rejected: AtomicU64,
    pub missed_deadlines: AtomicU64,
    pub mode: AtomicU32,
    pub faults: AtomicU32,
    /// Set by the reporter on SIGTERM/SIGINT: stop in a controlled way, then exit.
    pub shutdown_requested: AtomicBool,
    /// Set by the loop when it has stopped the arm and left.
    pub finished: AtomicBool,
    pub gripper_width_bits: AtomicU64,
    pub gripper_grasped: AtomicBool,
}

impl Default for LoopShared {
    fn default() -> Self {
        Self {
            events: ArrayQueue::new(EVENT_CAPACITY),
            events_dropped: AtomicU64::new(0),
            ticks: AtomicU64::new(0),
            states_published: AtomicU64::new(0),
            inputs_received: AtomicU64::new(0),
            inputs_rejected: AtomicU64::new(0),
            missed_deadlines: AtomicU64::new(0),
            mode: AtomicU32::new(0),
            faults: AtomicU32::new(0),
            shutdown_requested: AtomicBool::new(false),
            finished: AtomicBool::new(false),
            gripper_width_bits: AtomicU64::new(0),
            gripper_grasped: AtomicBool::new(false),
        }
    }
}

impl LoopShared {
    pub fn report(&self, event: LoopEvent) {
        if self.events.push(event).is_err() {
            self.events_dropped.fetch_add(1, Ordering::Relaxed);
        }
    }

    pub fn gripper_width_m(&self) -> f64 {
        f64::from_bits(self.gripper_width_bits.load(Ordering::Relaxed))
    }

    pub fn set_gripper(&self, width_m: f64, grasped: bool) {
        self.gripper_width_bits.store(width_m.to_bits(), Ordering::Relaxed);
        self.gripper_grasped.store(grasped, Ordering::Relaxed);
    }
}
