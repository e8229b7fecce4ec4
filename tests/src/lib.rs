//! Harness for system tests: runs the real `cell` binaries against real iceoryx2
//! shared memory. Binaries come from the same cargo target directory as the test
//! (`cargo build --bins` first; the README's test command does).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use cell_contract::{ProcessRunState, ProcessStatus, SupervisorStatus};
use cell_ipc::{CellNode, StatusSubscriber};

mod arm_checks;
mod arm_rig;
mod shipped_config;
pub use arm_checks::{check_arm_states, ArmStateCheck};
pub use arm_rig::{arms_only_config, ArmWatch, TestPlanner};
pub use shipped_config::{replay_camera, shipped_config, shipped_frame_qos, tolerate_vm_stalls};

pub fn shared_samples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/icra2024")
}

/// A binary of the workspace, from the target directory this test runs from.
pub fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(Path::parent).expect("target/<profile>/deps");
    let path = dir.join(name);
    assert!(path.is_file(), "{} not built: run `cargo build --bins` before the system tests", path.display());
    path
}

/// A cell name no other test (or parallel run) uses.
pub fn unique_cell(tag: &str) -> String {
    static NEXT: AtomicU32 = AtomicU32::new(0);
    format!("t{tag}{}x{}", std::process::id(), NEXT.fetch_add(1, Ordering::Relaxed))
}

pub fn run_cell(args: &[&str]) -> Output {
    Command::new(bin("cell")).args(args).output().expect("running cell")
}

/// A supervisor (`cell up --sim --quiet`) running for one test.
pub struct RunningCell {
    pub name: String,
    child: Option<Child>,
    watch: StatusWatch,
}

impl RunningCell {
    pub fn start(name: &str, extra: &[&str]) -> Self {
        use std::os::unix::process::CommandExt;
        let mut command = Command::new(bin("cell"));
        command.args(["up", "--sim", "--quiet", "--name", name]).args(extra).stdout(Stdio::null());
        // SAFETY: prctl is async-signal-safe. An aborted test (no Drop) must not leave
        // a cell with 1 kHz SCHED_FIFO loops running behind.
        unsafe {
            command.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                Ok(())
            })
        };
        let child = command.spawn().expect("starting cell up");
        Self { name: name.to_owned(), child: Some(child), watch: StatusWatch::new(name) }
    }

    /// The supervisor's pid.
    pub fn pid(&self) -> u32 {
        self.child.as_ref().expect("running").id()
    }

    pub fn status(&mut self) -> Option<SupervisorStatus> {
        self.watch.latest()
    }

    pub fn process(&mut self, name: &str) -> Option<ProcessStatus> {
        self.status()?.as_slice().iter().find(|p| p.name.as_str() == name).copied()
    }

    /// Polls the status until `done` holds, returning it and the time it took.
    pub fn wait_for(&mut self, limit: Duration, mut done: impl FnMut(&SupervisorStatus) -> bool) -> (SupervisorStatus, Duration) {
        let start = Instant::now();
        loop {
            if let Some(status) = self.status() {
                if done(&status) {
                    return (status, start.elapsed());
                }
            }
            if start.elapsed() >= limit {
                let last = self.status().map(|s| summary(&s));
                panic!("cell {}: condition not reached within {limit:?}; last status: {last:?}", self.name);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    pub fn wait_all_running(&mut self, limit: Duration) -> SupervisorStatus {
        self.wait_for(limit, |s| {
            s.process_count > 0
                && s.as_slice().iter().all(|p| p.state == ProcessRunState::Running as u32 && p.last_heartbeat_ms < 500)
        })
        .0
    }

    /// Waits for the supervisor to exit; returns its exit status.
    pub fn wait_exit(&mut self, limit: Duration) -> std::process::ExitStatus {
        let child = self.child.as_mut().expect("running");
        let start = Instant::now();
        loop {
            if let Some(status) = child.try_wait().expect("waitpid") {
                self.child = None;
                return status;
            }
            assert!(start.elapsed() < limit, "supervisor did not exit within {limit:?}");
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

impl Drop for RunningCell {
    fn drop(&mut self) {
        if let Some(child) = self.child.as_mut() {
            // SIGTERM lets the supervisor stop its children in order.
            unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
            let start = Instant::now();
            while start.elapsed() < Duration::from_secs(5) {
                if let Ok(Some(_)) = child.try_wait() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

pub fn summary(status: &SupervisorStatus) -> Vec<String> {
    status
        .as_slice()
        .iter()
        .map(|p| format!("{} state {} pid {} restarts {} hb {}ms", p.name.as_str(), p.state, p.pid, p.restarts, p.last_heartbeat_ms))
        .collect()
}

/// Reads `<cell>/supervisor/status` directly over iceoryx2 from the test process.
pub struct StatusWatch {
    _node: CellNode,
    subscriber: StatusSubscriber,
    last: Option<SupervisorStatus>,
}

impl StatusWatch {
    pub fn new(cell: &str) -> Self {
        let node = CellNode::create(cell, &format!("test-{}", std::process::id())).expect("test node");
        let subscriber = node.status_subscriber().expect("status subscriber");
        Self { _node: node, subscriber, last: None }
    }

    /// The newest status received so far (the supervisor publishes every tick).
    pub fn latest(&mut self) -> Option<SupervisorStatus> {
        while let Ok(Some(sample)) = self.subscriber.receive() {
            self.last = Some(*sample.payload());
        }
        self.last
    }
}

/// True when `pid` names a live process.
pub fn is_alive(pid: u32) -> bool {
    unsafe { libc::kill(pid as i32, 0) == 0 }
}

/// The path of the mapping that contains `address` in this process.
pub fn mapping_of(address: usize) -> Option<String> {
    let maps = std::fs::read_to_string("/proc/self/maps").ok()?;
    maps.lines().find_map(|line| {
        let mut parts = line.split_whitespace();
        let range = parts.next()?;
        let (lo, hi) = range.split_once('-')?;
        let (lo, hi) = (usize::from_str_radix(lo, 16).ok()?, usize::from_str_radix(hi, 16).ok()?);
        (lo..hi).contains(&address).then(|| parts.nth(4).unwrap_or("").to_owned())
    })
}

pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
            let mut perms = std::fs::metadata(&target).unwrap().permissions();
            #[allow(clippy::permissions_set_readonly_false)]
            perms.set_readonly(false);
            std::fs::set_permissions(&target, perms).unwrap();
        }
    }
}
