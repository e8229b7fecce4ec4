//! `cell reload [--config FILE] [--name CELL]`: a running cell takes its description
//! again. The file (the one the cell was started with) is validated here first, so
//! an invalid value is named with its file and line and the cell is not touched;
//! a valid one makes the supervisor restart every process but the torque loops
//! with it, and this waits until they run again.

use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use cell_contract::{ProcessRunState, SupervisorControl};
use cell_ipc::iceoryx2::prelude::EventId;
use cell_ipc::{list_cell_nodes, CellNode, NodeLiveness};
use cell_process::ProcessArgs;

const RESTART_LIMIT: Duration = Duration::from_secs(60);

pub fn run(args: &ProcessArgs) -> anyhow::Result<ExitCode> {
    let (loaded, cell) = args.load().map_err(|e| anyhow::anyhow!("not reloaded, the cell runs on unchanged: {e}"))?;
    let node = CellNode::create(&cell, &format!("reload-{}", std::process::id()))?;
    let supervisor = node.names().node("supervisor");
    anyhow::ensure!(
        list_cell_nodes(node.names()).iter().any(|n| n.name == supervisor && n.liveness == NodeLiveness::Alive),
        "no supervisor of cell `{cell}` is running"
    );
    let status = node.status_subscriber()?;
    let latest = || -> anyhow::Result<Option<cell_contract::SupervisorStatus>> {
        let mut last = None;
        while let Some(s) = status.receive().context("receiving the supervisor status")? {
            last = Some(*s.payload());
        }
        Ok(last)
    };
    let start = Instant::now();
    let before = loop {
        if let Some(s) = latest()? {
            break s;
        }
        anyhow::ensure!(start.elapsed() < Duration::from_secs(5), "no status from the supervisor of `{cell}`");
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut running: Vec<&str> = before.as_slice().iter().map(|p| p.name.as_str()).collect();
    let mut described: Vec<&str> = loaded.config.enabled_processes().map(|p| p.name.as_str()).collect();
    running.sort_unstable();
    described.sort_unstable();
    anyhow::ensure!(
        running == described,
        "not reloaded: {} describes the processes [{}], the cell runs [{}]; a changed process graph needs cell down, cell up",
        loaded.source,
        described.join(", "),
        running.join(", ")
    );
    let restarting: Vec<(String, u32)> = before
        .as_slice()
        .iter()
        .filter(|p| !p.name.as_str().starts_with("torque_loop") && p.state == ProcessRunState::Running as u32)
        .map(|p| (p.name.as_str().to_owned(), p.pid))
        .collect();
    node.notifier(&node.names().supervisor_control())?
        .notify_with_custom_event_id(EventId::new(SupervisorControl::Reload as usize))
        .context("sending the reload request")?;
    let start = Instant::now();
    loop {
        if let Some(s) = latest()? {
            let back = restarting.iter().all(|(name, old)| {
                s.as_slice().iter().any(|p| p.name.as_str() == name && p.pid != *old && p.state == ProcessRunState::Running as u32 && p.last_heartbeat_ms < 500)
            });
            if back {
                let names: Vec<&str> = restarting.iter().map(|(n, _)| n.as_str()).collect();
                println!("cell `{cell}` reloaded {}: restarted {} (torque loops left running)", loaded.source, names.join(", "));
                return Ok(ExitCode::SUCCESS);
            }
        }
        anyhow::ensure!(
            start.elapsed() < RESTART_LIMIT,
            "the processes of `{cell}` did not all come back within {RESTART_LIMIT:?} after the reload (the supervisor's log says why; a changed process graph needs cell down, cell up)"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}
