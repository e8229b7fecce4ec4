use std::process::ExitCode;
use std::time::{Duration, Instant};

use cell_contract::{ProcessRunState, SupervisorStatus};
use cell_ipc::{list_cell_services, CellNode};
use serde_json::json;

pub fn run(cell: &str, as_json: bool) -> anyhow::Result<ExitCode> {
    let node = CellNode::create(cell, &format!("status-{}", std::process::id()))?;
    let subscriber = node.status_subscriber()?;
    // The status service keeps its last sample (history 1), so a running
    // supervisor answers at once; the wait covers a supervisor that is starting.
    let start = Instant::now();
    let status: SupervisorStatus = loop {
        let mut latest = None;
        while let Some(sample) = subscriber.receive().map_err(|e| anyhow::anyhow!("{e:?}"))? {
            latest = Some(*sample.payload());
        }
        if let Some(status) = latest {
            break status;
        }
        anyhow::ensure!(
            start.elapsed() < Duration::from_millis(1500),
            "no supervisor of cell `{cell}` is running (nothing on {})",
            node.names().supervisor_status()
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    status.header.validate()?;

    let processes: Vec<_> = status
        .as_slice()
        .iter()
        .map(|p| {
            json!({
                "name": p.name.as_str(),
                "pid": p.pid,
                "state": ProcessRunState::from_raw(p.state).map_or("unknown", ProcessRunState::name),
                "restarts": p.restarts,
                "last_heartbeat_ms": (p.last_heartbeat_ms != u64::MAX).then_some(p.last_heartbeat_ms),
                "published": p.published,
                "received": p.received,
                "rejected": p.rejected,
                "sequence_gaps": p.sequence_gaps,
                "detail": p.detail.as_str(),
            })
        })
        .collect();
    let services: Vec<_> = list_cell_services(&node.names().prefix())
        .into_iter()
        .filter(|s| s.pattern == "publish_subscribe")
        .map(|s| {
            let counts = node.port_counts(&s.name);
            json!({
                "name": s.name,
                "publishers": counts.map(|c| c.0),
                "subscribers": counts.map(|c| c.1),
                "nodes": s.nodes,
            })
        })
        .collect();
    let report = json!({
        "cell": cell,
        "supervisor_pid": status.supervisor_pid,
        "uptime_ms": status.uptime_ms,
        "processes": processes,
        "services": services,
        "arms": [],
    });
    if as_json {
        println!("{report}");
    } else {
        println!("cell {cell}: supervisor pid {}, up {:.1} s", status.supervisor_pid, status.uptime_ms as f64 / 1000.0);
        for p in report["processes"].as_array().into_iter().flatten() {
            println!(
                "  {:<12} {:<10} pid {:<8} restarts {:<3} heartbeat {} ms  pub {} recv {} rejected {} gaps {}  {}",
                p["name"].as_str().unwrap_or(""),
                p["state"].as_str().unwrap_or(""),
                p["pid"],
                p["restarts"],
                p["last_heartbeat_ms"],
                p["published"],
                p["received"],
                p["rejected"],
                p["sequence_gaps"],
                p["detail"].as_str().unwrap_or("")
            );
        }
        for s in report["services"].as_array().into_iter().flatten() {
            println!("  service {:<32} publishers {} subscribers {}", s["name"].as_str().unwrap_or(""), s["publishers"], s["subscribers"]);
        }
    }
    Ok(ExitCode::SUCCESS)
}
