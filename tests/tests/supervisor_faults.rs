//! The supervisor survives the death of any process: kill -9 and SIGSTOP of
//! each supervised process, and `cell down`.

use std::process::Command;
use std::time::Duration;

use cell_contract::{ProcessRunState, ServiceNames};
use cell_ipc::{list_cell_nodes, NodeLiveness};
use cell_system_tests::{bin, is_alive, run_cell, unique_cell, RunningCell};

const PROCESSES: [&str; 5] = ["camera", "inference", "planner", "torque_loop_left", "torque_loop_right"];

fn pid_of(cell: &mut RunningCell, name: &str) -> u32 {
    cell.process(name).unwrap().pid
}

/// Dead nodes of this cell, from the iceoryx2 API and from the `iox2` CLI.
fn assert_no_dead_nodes(cell: &str) {
    let dead: Vec<_> = list_cell_nodes(&ServiceNames::new(cell).unwrap()).into_iter().filter(|n| n.liveness == NodeLiveness::Dead).collect();
    assert!(dead.is_empty(), "dead nodes left: {dead:?}");
    let iox2 = std::env::var_os("HOME").map(|h| std::path::Path::new(&h).join(".cargo/bin/iox2")).filter(|p| p.is_file());
    match iox2.or_else(|| which("iox2")) {
        Some(iox2) => {
            // The CLI reads `config/iceoryx2.toml` from its working directory first:
            // there it finds the cell's own root and file prefix.
            let dir = tempfile::tempdir().unwrap();
            std::fs::create_dir(dir.path().join("config")).unwrap();
            let names = ServiceNames::new(cell).unwrap();
            let toml = format!("[global]\nroot-path = {:?}\nprefix = {:?}\n", cell_ipc::cell_root(&names).display().to_string(), cell_ipc::cell_file_prefix(&names));
            std::fs::write(dir.path().join("config/iceoryx2.toml"), toml).unwrap();
            // The listing is a snapshot from another process: a node being created (a
            // process between its restart and its ports) may be missing from one, so
            // the cell's camera node is looked for a few times before it counts as gone.
            let start = std::time::Instant::now();
            loop {
                let out = Command::new(&iox2).args(["node", "--format", "JSON", "list"]).current_dir(dir.path()).output().expect("iox2 node list");
                let list: serde_json::Value = serde_json::from_slice(&out.stdout).expect("iox2 JSON output");
                let ours: Vec<_> = list["details"].as_array().unwrap().iter().filter(|n| n["name"].as_str().is_some_and(|s| s.starts_with(&format!("{cell}/")))).collect();
                let dead: Vec<_> = ours.iter().filter(|n| n["state"] != "Alive").collect();
                assert!(dead.is_empty(), "iox2 node list shows nodes that are not alive: {dead:?}");
                if ours.iter().any(|n| n["name"] == format!("{cell}/camera").as_str()) {
                    break;
                }
                assert!(start.elapsed() < Duration::from_secs(3), "iox2 node list lacks the cell's nodes: {list}");
                std::thread::sleep(Duration::from_millis(100));
            }
        }
        None if std::env::var_os("CI").is_some() => panic!("iox2 (crate iceoryx2-cli) is not installed; .ci/run installs it"),
        None => eprintln!("note: iox2 not installed; checked dead nodes through the iceoryx2 API only"),
    }
}

fn which(name: &str) -> Option<std::path::PathBuf> {
    std::env::split_paths(&std::env::var_os("PATH")?).map(|d| d.join(name)).find(|p| p.is_file())
}

#[test]
fn kill_9_of_any_process_is_detected_restarted_and_cleaned_up() {
    let name = unique_cell("kill");
    let mut cell = RunningCell::start(&name, &[]);
    cell.wait_all_running(Duration::from_secs(30));
    for victim in PROCESSES {
        let old = cell.process(victim).unwrap();
        let others: Vec<(String, u32)> = PROCESSES.iter().filter(|p| **p != victim).map(|p| (p.to_string(), pid_of(&mut cell, p))).collect();
        unsafe { libc::kill(old.pid as i32, libc::SIGKILL) };

        let (_, detected) = cell.wait_for(Duration::from_secs(5), |s| {
            s.as_slice().iter().any(|p| p.name.as_str() == victim && p.restarts > old.restarts)
        });
        let (status, restarted) = cell.wait_for(Duration::from_secs(10), |s| {
            s.as_slice().iter().any(|p| {
                p.name.as_str() == victim && p.pid != old.pid && p.pid != 0 && p.state == ProcessRunState::Running as u32 && p.last_heartbeat_ms < 500
            })
        });
        println!("{victim}: kill -9 detected after {detected:?}, running again after {restarted:?}");
        assert!(detected < Duration::from_millis(500), "{victim}: detection took {detected:?}");
        assert!(restarted < Duration::from_secs(2), "{victim}: restart took {restarted:?}");
        for (other, pid) in &others {
            let now = status.as_slice().iter().find(|p| p.name.as_str() == other).unwrap();
            assert_eq!(now.pid, *pid, "{other} was disturbed by the death of {victim}");
            assert!(is_alive(*pid));
        }
        assert_no_dead_nodes(&name);
    }
    // Frames flow again after both restarts.
    let before = cell.process("inference").unwrap().received;
    cell.wait_for(Duration::from_secs(10), |s| s.as_slice().iter().any(|p| p.name.as_str() == "inference" && p.received >= before + 10));
}

#[test]
fn a_hung_process_is_killed_and_restarted() {
    let name = unique_cell("hang");
    let mut cell = RunningCell::start(&name, &[]);
    cell.wait_all_running(Duration::from_secs(30));
    let old = cell.process("camera").unwrap();
    unsafe { libc::kill(old.pid as i32, libc::SIGSTOP) };
    // heartbeat_timeout_ms = 1000 in rt_config/cell.toml.
    let (_, restarted) = cell.wait_for(Duration::from_secs(10), |s| {
        s.as_slice().iter().any(|p| p.name.as_str() == "camera" && p.pid != old.pid && p.pid != 0 && p.state == ProcessRunState::Running as u32)
    });
    println!("SIGSTOPped camera replaced after {restarted:?}");
    assert!(!is_alive(old.pid), "the hung instance must be gone");
    assert_no_dead_nodes(&name);
}

#[test]
fn cell_down_stops_every_process_and_leaves_no_node() {
    let name = unique_cell("down");
    let mut cell = RunningCell::start(&name, &[]);
    let status = cell.wait_all_running(Duration::from_secs(30));
    let pids: Vec<u32> = status.as_slice().iter().map(|p| p.pid).collect();

    let json = run_cell(&["status", "--name", &name, "--json"]);
    assert!(json.status.success(), "{}", String::from_utf8_lossy(&json.stderr));
    let report: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(report["cell"], name.as_str());
    let names: Vec<_> = report["processes"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap().to_owned()).collect();
    assert_eq!(names, PROCESSES);
    for p in report["processes"].as_array().unwrap() {
        assert_eq!(p["state"], "running");
        assert!(p["last_heartbeat_ms"].as_u64().unwrap() < 1000);
        assert_eq!(p["restarts"], 0);
    }
    let frame = report["services"].as_array().unwrap().iter().find(|s| s["name"] == format!("{name}/camera/frame")).expect("frame service listed");
    assert_eq!(frame["publishers"], 1);
    assert!(frame["subscribers"].as_u64().unwrap() >= 1);

    let down = run_cell(&["down", "--name", &name]);
    assert!(down.status.success(), "{}", String::from_utf8_lossy(&down.stderr));
    assert!(cell.wait_exit(Duration::from_secs(10)).success());
    for pid in pids {
        assert!(!is_alive(pid), "process {pid} outlived cell down");
    }
    let left = list_cell_nodes(&ServiceNames::new(&name).unwrap());
    assert!(left.iter().all(|n| n.liveness != NodeLiveness::Dead), "{left:?}");
    assert!(left.iter().all(|n| !n.name.ends_with("/camera") && !n.name.ends_with("/inference") && !n.name.contains("/torque_loop")), "{left:?}");

    let gone = run_cell(&["status", "--name", &name]);
    assert!(!gone.status.success());
    assert!(String::from_utf8_lossy(&gone.stderr).contains("no supervisor"));
    let again = run_cell(&["down", "--name", &name]);
    assert!(!again.status.success(), "down of a stopped cell is an error");
    let _ = bin("cell-camera");
}
