//! The soak run: the whole simulated cell (`cell up --sim`: camera, inference on
//! every frame it can take, planner, both 1 kHz torque loops) for SOAK_SECONDS
//! (1800 for the documented run), reporting each process's resident memory growth
//! after a warm-up minute, its restarts, the arms' faults and tick continuity.
//! Targets: growth at most 1 MB per process, no restart, no robot reflex, ticks
//! continuous within the limits. Not part of CI (too long):
//!
//!     SOAK_SECONDS=1800 cargo test --release -p cell_system_tests --test soak -- --ignored --nocapture

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use cell_contract::ArmId;
use cell_ipc::CellNode;
use cell_system_tests::{shipped_config, tolerate_vm_stalls, unique_cell, ArmStateCheck, RunningCell};

/// Growth allowed per process over the run, kB.
const MAX_GROWTH_KB: u64 = 1024;
const WARM_UP: Duration = Duration::from_secs(60);

fn rss_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status.lines().find_map(|l| l.strip_prefix("VmRSS:")).and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

/// Streams one arm's states through the checks on its own thread.
fn watch(cell: &str, arm: ArmId, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<ArmStateCheck> {
    let cell = cell.to_owned();
    std::thread::spawn(move || {
        let node = CellNode::create(&cell, &format!("soak-{}-{}", arm.name(), std::process::id())).expect("node");
        let sub = node.arm_state_subscriber(arm).expect("arm state subscriber");
        let mut check = ArmStateCheck::new(arm);
        while !stop.load(Ordering::Relaxed) {
            while let Ok(Some(s)) = sub.receive() {
                check.observe(s.payload());
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        check
    })
}

#[test]
#[ignore = "a long run: SOAK_SECONDS=1800 ... -- --ignored"]
fn the_cell_runs_for_a_long_time_without_growing_or_faulting() {
    cell_ipc::iceoryx2::prelude::set_log_level(cell_ipc::iceoryx2::prelude::LogLevel::Error);
    let seconds: u64 = std::env::var("SOAK_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(120);
    let dir = tempfile::tempdir().unwrap();
    let config = shipped_config(dir.path(), tolerate_vm_stalls);
    let name = unique_cell("soak");
    let stop = Arc::new(AtomicBool::new(false));
    let watchers = [watch(&name, ArmId::Left, stop.clone()), watch(&name, ArmId::Right, stop.clone())];
    let mut cell = RunningCell::start(&name, &["--config", config.to_str().unwrap()]);
    cell.wait_all_running(Duration::from_secs(60));
    std::thread::sleep(WARM_UP);
    let supervisor = cell.pid();
    let first = cell.wait_all_running(Duration::from_secs(10));
    let rss = |status: &cell_contract::SupervisorStatus| -> Vec<(String, u32, Option<u64>)> {
        std::iter::once(("supervisor".to_owned(), supervisor, rss_kb(supervisor)))
            .chain(status.as_slice().iter().map(|p| (p.name.as_str().to_owned(), p.pid, rss_kb(p.pid))))
            .collect()
    };
    let before = rss(&first);
    let start = Instant::now();
    println!("soak: {seconds} s after a {} s warm-up", WARM_UP.as_secs());
    while start.elapsed() < Duration::from_secs(seconds) {
        std::thread::sleep(Duration::from_secs(10).min(Duration::from_secs(seconds).saturating_sub(start.elapsed())));
    }
    let last = cell.wait_all_running(Duration::from_secs(10));
    let after = rss(&last);
    stop.store(true, Ordering::Relaxed);
    let checks: Vec<ArmStateCheck> = watchers.into_iter().map(|w| w.join().unwrap()).collect();

    let mut problems = Vec::new();
    println!("\n {:<18} {:>8} {:>12} {:>12} {:>10} {:>9}", "process", "pid", "RSS start kB", "RSS end kB", "growth kB", "restarts");
    for ((name, pid, start_kb), (_, end_pid, end_kb)) in before.iter().zip(&after) {
        let restarts = last.as_slice().iter().find(|p| p.name.as_str() == name).map_or(0, |p| p.restarts)
            - first.as_slice().iter().find(|p| p.name.as_str() == name).map_or(0, |p| p.restarts);
        let growth = match (start_kb, end_kb) {
            (Some(a), Some(b)) => b.saturating_sub(*a),
            _ => 0,
        };
        println!(" {name:<18} {pid:>8} {:>12} {:>12} {growth:>10} {restarts:>9}", start_kb.unwrap_or(0), end_kb.unwrap_or(0));
        if pid != end_pid || restarts > 0 {
            problems.push(format!("{name} restarted {restarts} times"));
        }
        if growth > MAX_GROWTH_KB {
            problems.push(format!("{name} grew {growth} kB (limit {MAX_GROWTH_KB} kB)"));
        }
    }
    for c in &checks {
        println!(" arm states checked: {} ({} loop lives), problems {}", c.states, c.lives, c.problem_count);
        if c.lives != 1 {
            problems.push(format!("a torque loop restarted ({} lives)", c.lives));
        }
        problems.extend(c.problems.iter().cloned());
    }
    assert!(problems.is_empty(), "soak: {}", problems.join("\n"));
}
