use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use cell_contract::SupervisorControl;
use cell_ipc::iceoryx2::prelude::EventId;
use cell_ipc::{list_cell_nodes, CellNode, NodeLiveness};

pub fn run(cell: &str) -> anyhow::Result<ExitCode> {
    let node = CellNode::create(cell, &format!("down-{}", std::process::id()))?;
    let supervisor = node.names().node("supervisor");
    let alive = || list_cell_nodes(node.names()).iter().any(|n| n.name == supervisor && n.liveness == NodeLiveness::Alive);
    anyhow::ensure!(alive(), "no supervisor of cell `{cell}` is running");
    let notifier = node.notifier(&node.names().supervisor_control())?;
    notifier
        .notify_with_custom_event_id(EventId::new(SupervisorControl::Shutdown as usize))
        .context("sending the shutdown request")?;
    let start = Instant::now();
    while alive() {
        anyhow::ensure!(start.elapsed() < Duration::from_secs(30), "cell `{cell}` did not stop within 30 s");
        std::thread::sleep(Duration::from_millis(50));
    }
    println!("cell `{cell}` stopped");
    Ok(ExitCode::SUCCESS)
}
