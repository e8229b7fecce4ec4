use std::process::ExitCode;
use std::time::{Duration, Instant};

use cell_contract::{arm_faults, realtime_flags, ArmId, ArmMode, ArmState, ProcessRunState, SupervisorStatus};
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
                "skipped": p.skipped,
                "detail": p.detail.as_str(),
            })
        })
        .collect();
    let services: Vec<_> = list_cell_services(node.names())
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
    let arms: Vec<_> = ArmId::ALL
        .into_iter()
        .filter_map(|arm| latest_arm_state(&node, arm).map(|s| arm_json(arm, &s)))
        .collect();
    let report = json!({
        "cell": cell,
        "supervisor_pid": status.supervisor_pid,
        "uptime_ms": status.uptime_ms,
        "processes": processes,
        "services": services,
        "arms": arms,
    });
    if as_json {
        println!("{report}");
    } else {
        println!("cell {cell}: supervisor pid {}, up {:.1} s", status.supervisor_pid, status.uptime_ms as f64 / 1000.0);
        for p in report["processes"].as_array().into_iter().flatten() {
            println!(
                "  {:<12} {:<10} pid {:<8} restarts {:<3} heartbeat {} ms  pub {} recv {} rejected {} gaps {} skipped {}  {}",
                p["name"].as_str().unwrap_or(""),
                p["state"].as_str().unwrap_or(""),
                p["pid"],
                p["restarts"],
                p["last_heartbeat_ms"],
                p["published"],
                p["received"],
                p["rejected"],
                p["sequence_gaps"],
                p["skipped"],
                p["detail"].as_str().unwrap_or("")
            );
        }
        for a in report["arms"].as_array().into_iter().flatten() {
            println!(
                "  arm {:<6} {:<10} ticks {} rate {:.1} Hz  late p99 {} us max {} us  compute p99.9 {} us  missed {}  faults {}  realtime {}",
                a["name"].as_str().unwrap_or(""),
                a["mode"].as_str().unwrap_or(""),
                a["ticks"],
                a["rate_hz"].as_f64().unwrap_or(0.0),
                a["late_p99_us"],
                a["late_max_us"],
                a["compute_p999_us"],
                a["missed_deadlines"],
                a["faults"],
                a["realtime"],
            );
        }
        for s in report["services"].as_array().into_iter().flatten() {
            println!("  service {:<32} publishers {} subscribers {}", s["name"].as_str().unwrap_or(""), s["publishers"], s["subscribers"]);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The arm state service keeps its last sample, so a running torque loop answers at
/// once; none within a moment means that arm is not running.
fn latest_arm_state(node: &CellNode, arm: ArmId) -> Option<ArmState> {
    let subscriber = node.arm_state_subscriber(arm).ok()?;
    let start = Instant::now();
    while start.elapsed() < Duration::from_millis(200) {
        let mut latest = None;
        while let Ok(Some(sample)) = subscriber.receive() {
            latest = Some(*sample.payload());
        }
        if latest.is_some() {
            return latest;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    None
}

fn arm_json(arm: ArmId, s: &ArmState) -> serde_json::Value {
    let t = &s.timing;
    json!({
        "name": arm.name(),
        "ticks": s.tick,
        "rate_hz": t.rate_hz,
        "late_p99_us": t.lateness_p99_ns as f64 / 1000.0,
        "late_max_us": t.lateness_max_ns as f64 / 1000.0,
        "compute_p999_us": t.compute_p999_ns as f64 / 1000.0,
        "missed_deadlines": t.missed_deadlines,
        "mode": s.mode().map_or("unknown", ArmMode::name),
        "faults": arm_faults::names(s.fault_flags).collect::<Vec<_>>(),
        "realtime": {
            "fifo": s.realtime_flags & realtime_flags::FIFO != 0,
            "mlocked": s.realtime_flags & realtime_flags::MLOCKED != 0,
            "pinned": s.realtime_flags & realtime_flags::PINNED != 0,
        },
        "age_ms": s.header.age_ns(cell_contract::clock::monotonic_ns()) as f64 / 1e6,
    })
}
