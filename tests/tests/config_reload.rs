//! `cell reload` on a running cell: an invalid value in its description is named
//! with file and line and the cell runs on untouched; a valid change restarts every
//! process but the torque loops, which keep holding the arms.

use std::time::Duration;

use cell_system_tests::{run_cell, shipped_config, tolerate_vm_stalls, unique_cell, RunningCell};

fn pids(cell: &mut RunningCell) -> Vec<(String, u32)> {
    cell.status().unwrap().as_slice().iter().map(|p| (p.name.as_str().to_owned(), p.pid)).collect()
}

#[test]
fn an_invalid_reload_is_refused_and_a_valid_one_restarts_all_but_the_torque_loops() {
    let dir = tempfile::tempdir().unwrap();
    let config = shipped_config(dir.path(), tolerate_vm_stalls);
    let name = unique_cell("reload");
    let mut cell = RunningCell::start(&name, &["--config", config.to_str().unwrap()]);
    cell.wait_all_running(Duration::from_secs(60));
    let before = pids(&mut cell);
    let text = std::fs::read_to_string(&config).unwrap();

    // An invalid value: named with its line, nothing restarted.
    let invalid = text.replacen("max_candidates = 64", "max_candidates = 640", 1);
    std::fs::write(&config, &invalid).unwrap();
    let out = run_cell(&["reload", "--name", &name, "--config", config.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line = invalid.lines().position(|l| l == "max_candidates = 640").unwrap() + 1;
    assert!(!out.status.success(), "an invalid reload succeeded");
    assert!(stderr.contains(&format!("{}:{line}: inference.max_candidates = 640", config.display())) && stderr.contains("unchanged"), "{stderr}");
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(pids(&mut cell), before, "an invalid reload touched the cell");

    // A valid change: the non-real-time processes restart, the torque loops do not.
    std::fs::write(&config, text.replacen("max_candidates = 64", "max_candidates = 16", 1)).unwrap();
    let out = run_cell(&["reload", "--name", &name, "--config", config.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    println!("{}", String::from_utf8_lossy(&out.stdout).trim());
    let status = cell.wait_all_running(Duration::from_secs(30));
    for (process, old) in &before {
        let now = status.as_slice().iter().find(|p| p.name.as_str() == process).unwrap().pid;
        if process.starts_with("torque_loop") {
            assert_eq!(now, *old, "{process} was restarted by the reload");
        } else {
            assert_ne!(now, *old, "{process} was not restarted by the reload");
        }
    }
}
