//! Another Unix user on the robot PC cannot command the cell: with the cell running
//! (as this test's user, as the systemd units run it as `cell`), the user
//! `cellrogue` tries to stop an arm (`cell arm stop`), to publish grasp candidates
//! (`cell candidates`) and to inject camera frames (`cell-camera`). Each fails at
//! once with the reason, and the arm holds on undisturbed. The cell's iceoryx2
//! files are its user's only: its root `/tmp/iox2-<cell>/` is 0700, its files
//! in /dev/shm (`iox2_<tag>.…`, the node counter too) 0600; the test prints their
//! modes. Beside it, the other user runs a cell of its own.
//!
//! Creating a user needs root: CI runs as root; elsewhere the test says it skipped.

use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

use cell_contract::{arm_faults, ArmId, ArmMode};
use cell_system_tests::{arms_only_config, bin, shared_samples, unique_cell, ArmWatch, RunningCell};

const OTHER_USER: &str = "cellrogue";

fn ensure_other_user() {
    let exists = Command::new("id").args(["-u", OTHER_USER]).output().is_ok_and(|o| o.status.success());
    if !exists {
        let out = Command::new("useradd").args(["--system", "--no-create-home", "--shell", "/usr/sbin/nologin", OTHER_USER]).output().expect("useradd");
        assert!(out.status.success(), "useradd {OTHER_USER}: {}", String::from_utf8_lossy(&out.stderr));
    }
}

/// Runs `program args` as the other user; its exit status and stderr.
fn as_other_user(program: &Path, args: &[&str]) -> (bool, String) {
    let out = Command::new("timeout")
        .arg("20")
        .args(["runuser", "-u", OTHER_USER, "--"])
        .arg(program)
        .args(args)
        .output()
        .expect("runuser");
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn another_user_cannot_command_an_arm_or_inject_frames() {
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        assert!(std::env::var_os("CI").is_none(), "the access-control test needs root in CI (to create the user {OTHER_USER})");
        eprintln!("skipped: creating the user {OTHER_USER} needs root");
        return;
    }
    ensure_other_user();
    let dir = tempfile::tempdir().unwrap();
    // The test user's files must be readable by the other user's tools (config).
    std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o755)).unwrap();
    let config = arms_only_config(dir.path());
    let name = unique_cell("acl");
    let left = ArmWatch::start(&name, ArmId::Left);
    let mut cell = RunningCell::start(&name, &["--config", config.to_str().unwrap()]);
    cell.wait_all_running(Duration::from_secs(30));
    let holding = left.wait_until(Duration::from_secs(10), "left arm holding", |s| s.mode == ArmMode::Holding as u32 && s.fault_flags == 0);

    let samples = shared_samples();
    let attempts: [(&str, std::path::PathBuf, Vec<&str>); 3] = [
        ("cell arm stop --arm left", bin("cell"), vec!["arm", "stop", "--arm", "left", "--name", &name]),
        ("cell candidates", bin("cell"), vec!["candidates", "--dataset", samples.to_str().unwrap(), "--count", "3", "--name", &name]),
        ("cell-camera (frames)", bin("cell-camera"), vec!["--name", &name]),
    ];
    for (what, program, args) in &attempts {
        let (ok, stderr) = as_other_user(program, args);
        println!("as {OTHER_USER}: {what}: {}", stderr.lines().rfind(|l| l.to_lowercase().contains("error")).unwrap_or("(no error line)"));
        assert!(!ok, "{what} succeeded as {OTHER_USER}: {stderr}");
        assert!(stderr.contains("could not be created") && stderr.contains("run as that user"), "{what}: {stderr}");
    }

    // The arm held on: no stop, no fault, the same loop ticking.
    std::thread::sleep(Duration::from_millis(300));
    let now = left.latest().unwrap();
    assert_eq!(now.mode, ArmMode::Holding as u32);
    assert_eq!(now.fault_flags & arm_faults::STOP_REQUESTED, 0, "the other user's stop took");
    assert!(now.tick > holding.tick + 100);

    // The cell's iceoryx2 files: its own root and its own prefix in /dev/shm.
    let names = cell_contract::ServiceNames::new(&name).unwrap();
    let prefix = cell_ipc::cell_file_prefix(&names);
    let mut segments = 0;
    for entry in std::fs::read_dir("/dev/shm").unwrap().flatten() {
        let meta = entry.metadata().unwrap();
        let file = entry.file_name().to_string_lossy().into_owned();
        if !file.starts_with(&prefix) {
            continue;
        }
        segments += 1;
        let mode = meta.mode() & 0o777;
        // The node counter too: iceoryx2 makes it 0666, the cell tightens its own.
        assert_eq!(mode & 0o077, 0, "/dev/shm/{file} has mode {mode:o}: others may open it");
        if segments <= 3 || file.ends_with(".global_mgmt") {
            println!("/dev/shm/{file}: mode {mode:o}, uid {}", meta.uid());
        }
    }
    assert!(segments > 0, "no iceoryx2 file of the cell in /dev/shm (prefix {prefix})");
    println!("{segments} files of the cell in /dev/shm, every one 0600 or tighter");
    let root = cell_ipc::cell_root(&names);
    let mode = std::fs::metadata(&root).unwrap().mode() & 0o777;
    println!("{}: mode {mode:o}", root.display());
    assert_eq!(mode, 0o700, "{} has mode {mode:o}", root.display());
    for d in ["nodes", "services"] {
        let mode = std::fs::metadata(root.join(d)).unwrap().mode() & 0o777;
        println!("{}: mode {mode:o}", root.join(d).display());
    }

    // Beside it the other user runs a cell of its own: each cell has its own root,
    // so the first user's files do not shut the second out.
    let own = unique_cell("aclown");
    let (ok, stderr) = as_other_user(&bin("cell"), &["candidates", "--dataset", samples.to_str().unwrap(), "--count", "2", "--period-ms", "50", "--name", &own]);
    assert!(ok, "the other user's own cell: {stderr}");
    let own_root = cell_ipc::cell_root(&cell_contract::ServiceNames::new(&own).unwrap());
    let meta = std::fs::metadata(&own_root).unwrap();
    println!("{}: mode {:o}, uid {} (the other user's cell)", own_root.display(), meta.mode() & 0o777, meta.uid());
    assert_ne!(meta.uid(), 0);
    let _ = std::fs::remove_dir_all(&own_root);
}
