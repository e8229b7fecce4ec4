//! What the real-time thread shares with its helper threads: atomics, fixed-capacity
//! lock-free queues and a trajectory mailbox, so the loop never blocks, allocates or
//! makes a syscall to talk to the rest of the cell.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use arm_control::Rejection;
use cell_contract::{ArmCommand, ArmState};
use crossbeam_queue::ArrayQueue;

use crate::trajectory_mailbox::TrajectoryMailbox;

/// Something the loop wants logged and sent to the supervisor as an error event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoopEvent {
    Rejected(Rejection),
    /// Faults newly latched (bits of `arm_faults`).
    FaultsRaised(u32),
    BackendError,
    RecoveryFailed,
}

const EVENT_CAPACITY: usize = 256;
/// Commands waiting for the loop; a flood beyond this is dropped (oldest kept).
pub const COMMAND_CAPACITY: usize = 64;
/// States waiting to be published: 128 ms of slack for the I/O thread.
const STATE_CAPACITY: usize = 128;

/// The other arm's TCP (its base frame) and whether its gripper holds the cloth.
#[derive(Default)]
pub struct PartnerTcp {
    xyz_bits: [AtomicU64; 3],
    grasped: AtomicBool,
    known: AtomicBool,
}

impl PartnerTcp {
    pub fn store(&self, tcp: [f64; 3], grasped: bool) {
        for (slot, v) in self.xyz_bits.iter().zip(tcp) {
            slot.store(v.to_bits(), Ordering::Relaxed);
        }
        self.grasped.store(grasped, Ordering::Relaxed);
        self.known.store(true, Ordering::Release);
    }

    /// A component may be one update older than another: harmless for a cloth
    /// spring, and it keeps this lock-free.
    pub fn load(&self) -> Option<([f64; 3], bool)> {
        if !self.known.load(Ordering::Acquire) {
            return None;
        }
        let xyz = [0, 1, 2].map(|i| f64::from_bits(self.xyz_bits[i].load(Ordering::Relaxed)));
        Some((xyz, self.grasped.load(Ordering::Relaxed)))
    }
}

pub struct LoopShared {
    pub events: ArrayQueue<LoopEvent>,
    /// Events dropped because the queue was full (a flood of bad input).
    pub events_dropped: AtomicU64,
    pub commands: ArrayQueue<ArmCommand>,
    pub commands_dropped: AtomicU64,
    pub trajectory: TrajectoryMailbox,
    pub states: ArrayQueue<ArmState>,
    pub states_dropped: AtomicU64,
    pub partner: PartnerTcp,
    pub ticks: AtomicU64,
    pub states_published: AtomicU64,
    pub inputs_received: AtomicU64,
    pub inputs_rejected: AtomicU64,
    pub missed_deadlines: AtomicU64,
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
            commands: ArrayQueue::new(COMMAND_CAPACITY),
            commands_dropped: AtomicU64::new(0),
            trajectory: TrajectoryMailbox::default(),
            states: ArrayQueue::new(STATE_CAPACITY),
            states_dropped: AtomicU64::new(0),
            partner: PartnerTcp::default(),
            ticks: AtomicU64::new(0),
            states_published: AtomicU64::new(0),
            inputs_received: AtomicU64::new(0),
            inputs_rejected: AtomicU64::new(0),
            missed_deadlines: AtomicU64::new(0),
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
