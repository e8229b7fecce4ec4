//! The torque loop's iceoryx2 side, on its own thread: iceoryx2 0.10 allocates per
//! loaned sample and maps a new peer's memory inside `receive`/`send`, so none of it
//! runs on the real-time thread (the `realtime_tools::RealtimePublisher` pattern).
//! Every millisecond it publishes the states the loop queued and forwards new
//! commands, the newest trajectory and the partner arm's TCP.

use std::sync::atomic::Ordering;
use std::sync::Arc;

use cell_contract::ArmId;
use cell_ipc::{ArmCommandSubscriber, ArmStatePublisher, ArmStateSubscriber, CellNode, IpcError, TrajectorySubscriber};
use fr3_hardware::pacing::{PeriodClock, Wakeup};
use fr3_hardware::Pacing;

use crate::loop_shared::LoopShared;

pub struct IoPorts {
    pub state: ArmStatePublisher,
    pub trajectory: TrajectorySubscriber,
    pub command: ArmCommandSubscriber,
    /// The other arm's state: in simulation, where the cloth's other end is.
    pub partner: Option<ArmStateSubscriber>,
}

/// Commands forwarded per millisecond at most; a flood beyond stays in (and
/// overflows) the iceoryx2 buffer instead of crowding the loop's queue.
const MAX_COMMANDS_PER_PERIOD: usize = 32;

pub struct IoBridge {
    /// Keeps the ports' node alive.
    _node: CellNode,
    ports: IoPorts,
    shared: Arc<LoopShared>,
    /// A received trajectory the mailbox had no room for yet.
    pending: Option<Box<cell_contract::JointTrajectory>>,
}

impl IoBridge {
    /// Opens the node `<cell>/<node_name>` and the arm's ports. iceoryx2 ports stay
    /// on the thread that made them, so call this on the I/O thread.
    pub fn open(cell: &str, node_name: &str, arm: ArmId, with_partner: bool, shared: Arc<LoopShared>) -> Result<Self, IpcError> {
        let node = CellNode::create(cell, node_name)?;
        let ports = IoPorts {
            state: node.arm_state_publisher(arm)?,
            trajectory: node.trajectory_subscriber(arm)?,
            command: node.arm_command_subscriber(arm)?,
            partner: if with_partner { Some(node.arm_state_subscriber(arm.other())?) } else { None },
        };
        Ok(Self { _node: node, ports, shared, pending: None })
    }

    pub fn run(mut self) {
        let mut clock = PeriodClock::new(Pacing::RealTime, 1_000_000);
        while !self.shared.finished.load(Ordering::Acquire) {
            let Wakeup { .. } = clock.wait();
            self.exchange();
        }
        // The final states (the arm at rest) still go out.
        self.exchange();
    }

    /// One exchange in both directions.
    pub fn exchange(&mut self) {
        let shared = &self.shared;
        while let Some(state) = shared.states.pop() {
            let sent = self.ports.state.loan_uninit().ok().and_then(|s| s.write_payload(state).send().ok());
            if sent.is_some() {
                shared.states_published.fetch_add(1, Ordering::Relaxed);
            }
        }
        for _ in 0..MAX_COMMANDS_PER_PERIOD {
            match self.ports.command.receive() {
                Ok(Some(sample)) => {
                    if shared.commands.push(*sample.payload()).is_err() {
                        shared.commands_dropped.fetch_add(1, Ordering::Relaxed);
                    }
                }
                _ => break,
            }
        }
        if self.pending.is_none() {
            if let Ok(Some(sample)) = self.ports.trajectory.receive() {
                let mut copy = cell_contract::JointTrajectory::new_boxed();
                copy.copy_from(sample.payload());
                self.pending = Some(copy);
            }
        }
        if let Some(t) = &self.pending {
            if shared.trajectory.offer(t) {
                self.pending = None;
            }
        }
        if let Some(partner) = &self.ports.partner {
            let mut newest = None;
            while let Ok(Some(sample)) = partner.receive() {
                // A state that fails its checks never reaches the cloth model.
                if sample.validate().is_ok() {
                    newest = Some((sample.base_from_tcp.translation(), sample.gripper_grasped != 0));
                } else {
                    shared.inputs_rejected.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                }
            }
            if let Some((tcp, grasped)) = newest {
                shared.partner.store(tcp, grasped);
            }
        }
    }
}
