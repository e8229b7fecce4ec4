//! The Franka Hand on its own thread: its calls block for the whole motion, so they
//! must never run on the real-time thread. Commands come from `arm/<arm>/gripper`;
//! the width and grasp flag go to the loop through [`LoopShared`].

use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;

use cell_contract::{ArmId, GripperCommand};
use cell_ipc::CellNode;
use fr3_hardware::{GripperError, GripperInterface};

use crate::loop_shared::LoopShared;

const POLL: Duration = Duration::from_millis(10);
/// Franka Hand grasp tolerance (SPEC §4: eps_in = eps_out = 0.005).
const GRASP_EPSILON_M: f64 = 0.005;

pub fn run(cell: &str, process: &str, arm: ArmId, mut gripper: Box<dyn GripperInterface>, shared: Arc<LoopShared>) -> anyhow::Result<()> {
    let node = CellNode::create(cell, &format!("{process}_gripper"))?;
    let commands = node.gripper_command_subscriber(arm)?;
    publish_state(gripper.as_mut(), &shared);
    while !shared.finished.load(Ordering::Acquire) {
        while let Some(sample) = commands.receive()? {
            let command = *sample;
            drop(sample);
            if let Err(e) = command.validate() {
                tracing::error!(arm = arm.name(), "gripper command rejected: {e}");
                continue;
            }
            match execute(gripper.as_mut(), &command) {
                Ok(()) => {}
                Err(e) => tracing::error!(arm = arm.name(), "gripper: {e}"),
            }
            publish_state(gripper.as_mut(), &shared);
        }
        std::thread::sleep(POLL);
    }
    Ok(())
}

fn execute(gripper: &mut dyn GripperInterface, c: &GripperCommand) -> Result<(), GripperError> {
    match c.action {
        GripperCommand::MOVE => gripper.move_to(c.width_m, c.speed_m_s),
        GripperCommand::GRASP => {
            let held = gripper.grasp(c.width_m, c.speed_m_s, c.force_n, GRASP_EPSILON_M, GRASP_EPSILON_M)?;
            if !held {
                tracing::warn!("grasp closed on nothing (width outside {} +- {GRASP_EPSILON_M} m)", c.width_m);
            }
            Ok(())
        }
        GripperCommand::STOP => gripper.stop(),
        _ => gripper.homing(),
    }
}

fn publish_state(gripper: &mut dyn GripperInterface, shared: &LoopShared) {
    match gripper.read_state() {
        Ok(s) => shared.set_gripper(s.width_m, s.is_grasped),
        Err(e) => tracing::warn!("gripper state: {e}"),
    }
}
