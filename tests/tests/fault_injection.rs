//! The fault-injection suite: the whole simulated cell runs `cell demo` trials while
//! this driver, from a seed it prints, SIGKILLs and SIGSTOP/SIGCONTs every process
//! but the torque loops at random moments (FAULT_SEED=N replays a run;
//! FAULT_INJECTIONS=N sets how many, 100 by default, the CI run). For each
//! injection it checks the outcome the cell promises:
//!
//! | fault | expected outcome |
//! |---|---|
//! | SIGKILL | the supervisor restarts the process (new pid, beating) |
//! | SIGSTOP shorter than the heartbeat timeout, then SIGCONT | the same process beats on, not restarted |
//! | SIGSTOP longer than the heartbeat timeout | the supervisor kills it as hung and restarts it |
//!
//! and, over the whole run: each torque loop's ticks are continuous (a tick count
//! that only restarts when the trial runner resets the simulated arms between trials),
//! no commanded torque or torque rate exceeds the FR3's limits, no arm takes a robot
//! reflex (joint limits, velocity, torque, discontinuity, lost commands), every trial
//! ends with an outcome (a failure with its reason), and the trial log keeps every
//! record written before each fault. It prints a table (fault, process, count,
//! outcome) and fails on any unexpected outcome.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use cell_contract::{ArmId, ProcessRunState};
use cell_system_tests::{bin, check_arm_states, run_cell, shipped_config, tolerate_vm_stalls, unique_cell, ArmWatch, StatusWatch};
use seeded_rng::SplitMix64;
use serde_json::Value;

const VICTIMS: [&str; 3] = ["camera", "inference", "planner"];

/// One cell at a time: beside the 100-injection run, a second cell's processes
/// (and its four 1 kHz loops) starve this 2-core machine, and what a test waits for
/// (a process's last words reaching its supervisor) arrives late.
static SERIAL: Mutex<()> = Mutex::new(());

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Fault {
    Kill,
    ShortStop,
    LongStop,
}

impl Fault {
    fn name(self) -> &'static str {
        match self {
            Fault::Kill => "SIGKILL",
            Fault::ShortStop => "SIGSTOP < timeout, SIGCONT",
            Fault::LongStop => "SIGSTOP > timeout",
        }
    }

    fn expected(self) -> &'static str {
        match self {
            Fault::Kill => "restarted",
            Fault::ShortStop => "resumed, not restarted",
            Fault::LongStop => "killed as hung, restarted",
        }
    }
}

fn process(status: &mut StatusWatch, name: &str) -> Option<cell_contract::ProcessStatus> {
    status.latest()?.as_slice().iter().find(|p| p.name.as_str() == name).copied()
}

fn beating(p: &cell_contract::ProcessStatus) -> bool {
    p.state == ProcessRunState::Running as u32 && p.pid != 0 && p.last_heartbeat_ms < 500
}

/// Waits for `done` on the process's status; `None` when it does not come.
fn wait_process(status: &mut StatusWatch, name: &str, limit: Duration, mut done: impl FnMut(&cell_contract::ProcessStatus) -> bool) -> Option<cell_contract::ProcessStatus> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Some(p) = process(status, name).filter(|p| done(p)) {
            return Some(p);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    None
}

/// The log's complete lines (a line being written is left out).
fn log_prefix(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.rfind('\n').map_or(String::new(), |end| text[..=end].to_owned())
}

/// One injection and its outcome; `Err` says what happened instead.
fn inject(status: &mut StatusWatch, fault: Fault, victim: &str, stop: Duration) -> Result<(), String> {
    let Some(before) = wait_process(status, victim, Duration::from_secs(30), beating) else {
        return Err(format!("{victim} not running before the fault"));
    };
    let pid = before.pid as i32;
    match fault {
        Fault::Kill => {
            unsafe { libc::kill(pid, libc::SIGKILL) };
            wait_process(status, victim, Duration::from_secs(20), |p| p.pid != before.pid && beating(p))
                .map(|_| ())
                .ok_or_else(|| format!("{victim} (pid {pid}) not restarted within 20 s"))
        }
        Fault::ShortStop => {
            unsafe { libc::kill(pid, libc::SIGSTOP) };
            std::thread::sleep(stop);
            unsafe { libc::kill(pid, libc::SIGCONT) };
            let after = wait_process(status, victim, Duration::from_secs(5), |p| p.pid == before.pid && beating(p) && p.restarts == before.restarts);
            after.map(|_| ()).ok_or_else(|| format!("{victim} (pid {pid}) stopped {stop:?}: not beating on as the same process; now {:?}", process(status, victim)))
        }
        Fault::LongStop => {
            unsafe { libc::kill(pid, libc::SIGSTOP) };
            let restarted = wait_process(status, victim, Duration::from_secs(20), |p| p.pid != before.pid && beating(p));
            // The supervisor killed the stopped process; a SIGCONT to it is moot.
            unsafe { libc::kill(pid, libc::SIGCONT) };
            restarted.map(|_| ()).ok_or_else(|| format!("{victim} (pid {pid}) stopped: not restarted as hung within 20 s"))
        }
    }
}

#[test]
fn the_cell_survives_random_process_faults_during_trials() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let seed = std::env::var("FAULT_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or_else(|| {
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(1, |d| d.as_nanos() as u64)
    });
    let injections: usize = std::env::var("FAULT_INJECTIONS").ok().and_then(|s| s.parse().ok()).unwrap_or(100);
    cell_ipc::iceoryx2::prelude::set_log_level(cell_ipc::iceoryx2::prelude::LogLevel::Error);
    println!("fault injection: seed {seed} (FAULT_SEED={seed} replays this run), {injections} injections");
    let mut rng = SplitMix64::new(seed);

    let dir = tempfile::tempdir().unwrap();
    let config = shipped_config(dir.path(), tolerate_vm_stalls);
    // Short stops stay well inside the supervisor's heartbeat timeout.
    let timeout_ms = cell_config::load_file(&config).unwrap().config.supervisor.heartbeat_timeout_ms;
    let short_stop_ms = (timeout_ms / 3).max(20);
    let runs = dir.path().join("runs");
    let cell = unique_cell("faults");
    let (left, right) = (ArmWatch::start(&cell, ArmId::Left), ArmWatch::start(&cell, ArmId::Right));
    let mut demo = Command::new(bin("cell"))
        .args(["demo", "--trials", "1000", "--name", &cell, "--config", config.to_str().unwrap(), "--runs-dir", runs.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let lines = Arc::new(Mutex::new(Vec::<String>::new()));
    let reader = {
        let (stdout, lines) = (demo.stdout.take().unwrap(), lines.clone());
        std::thread::spawn(move || BufReader::new(stdout).lines().map_while(Result::ok).for_each(|l| lines.lock().unwrap().push(l)))
    };
    let start = Instant::now();
    let run_dir: PathBuf = loop {
        if let Some(first) = lines.lock().unwrap().first() {
            break PathBuf::from(first.rsplit("run directory ").next().unwrap());
        }
        assert!(start.elapsed() < Duration::from_secs(30), "cell demo printed nothing");
        std::thread::sleep(Duration::from_millis(20));
    };
    let log = run_dir.join("trials.jsonl");
    let mut status = StatusWatch::new(&cell);
    for victim in VICTIMS {
        assert!(wait_process(&mut status, victim, Duration::from_secs(60), beating).is_some(), "{victim} never started");
    }

    let mut outcomes: BTreeMap<(Fault, &str), (usize, Vec<String>)> = BTreeMap::new();
    let mut snapshots = Vec::new();
    for _ in 0..injections {
        std::thread::sleep(Duration::from_millis(100 + rng.next_u64() % 500));
        let victim = VICTIMS[(rng.next_u64() % VICTIMS.len() as u64) as usize];
        let fault = match rng.next_u64() % 20 {
            0..=7 => Fault::Kill,
            8..=16 => Fault::ShortStop,
            _ => Fault::LongStop,
        };
        let stop = Duration::from_millis(10 + rng.next_u64() % short_stop_ms);
        snapshots.push(log_prefix(&log));
        let result = inject(&mut status, fault, victim, stop);
        let entry = outcomes.entry((fault, victim)).or_default();
        entry.0 += 1;
        if let Err(e) = result {
            entry.1.push(e);
        }
    }
    assert!(stop_demo(&cell, &mut demo), "cell demo did not stop after `cell down`");
    reader.join().unwrap();

    // The whole run.
    let mut problems = Vec::new();
    let resets = lines.lock().unwrap().iter().filter(|l| l.starts_with("simulated cell reset")).count();
    for (arm, watch) in [(ArmId::Left, &left), (ArmId::Right, &right)] {
        let states = watch.snapshot();
        let lives = check_arm_states(arm, &states, &mut problems);
        // One torque loop per trial: resets restart both loops; nothing else may.
        if lives > resets + 1 {
            problems.push(format!("{} torque loop restarted {} times, the trial runner reset the arms {resets} times", arm.name(), lives - 1));
        }
    }
    let final_log = std::fs::read_to_string(&log).unwrap();
    for (k, snapshot) in snapshots.iter().enumerate() {
        if !final_log.starts_with(snapshot.as_str()) {
            problems.push(format!("the trial log lost records written before injection {}", k + 1));
        }
    }
    let records: Vec<Value> = final_log.lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("a broken record {l:?}: {e}"))).collect();
    let ends: Vec<&Value> = records.iter().filter(|r| r["event"] == "trial_end").collect();
    for end in &ends {
        let r = &end["report"];
        let ok = match r["outcome"].as_str() {
            Some("succeeded") => true,
            Some("failed") => r["reason"].as_str().is_some_and(|s| !s.is_empty()),
            _ => false,
        };
        if !ok {
            problems.push(format!("trial {} ended without an outcome and reason: {r}", r["trial"]));
        }
    }
    let failed_reasons: BTreeMap<String, usize> = ends
        .iter()
        .filter(|e| e["report"]["outcome"] == "failed")
        .map(|e| e["report"]["reason"].as_str().unwrap_or("").chars().take(160).collect::<String>())
        .fold(BTreeMap::new(), |mut m, r| {
            *m.entry(r).or_insert(0) += 1;
            m
        });

    println!("\n {:<28} {:<10} {:>5}  {:<28} unexpected", "fault", "process", "count", "expected outcome");
    let mut unexpected = 0;
    for ((fault, victim), (count, errors)) in &outcomes {
        println!(" {:<28} {:<10} {:>5}  {:<28} {}", fault.name(), victim, count, fault.expected(), errors.len());
        unexpected += errors.len();
    }
    println!(" {:<28} {:<10} {:>5}  {:<28} {}", "(whole run)", "torque loops", resets + 1, "continuous, within limits", problems.len());
    println!(
        "\n trials ended: {} ({} succeeded); failures by reason: {failed_reasons:#?}; torque-loop resets between trials: {resets}; records: {}",
        ends.len(),
        ends.iter().filter(|e| e["report"]["outcome"] == "succeeded").count(),
        records.len()
    );
    let details: Vec<&String> = outcomes.values().flat_map(|(_, e)| e).chain(&problems).collect();
    assert!(unexpected == 0 && problems.is_empty(), "seed {seed}: {} unexpected outcomes:\n{}", unexpected + problems.len(), details.iter().map(|s| s.as_str()).collect::<Vec<_>>().join("\n"));
    assert!(outcomes.values().map(|(n, _)| n).sum::<usize>() == injections);
    let _ = run_cell(&["down", "--name", &cell]);
}

/// `cell down`, then the demo's exit (its report written for the trials that ended).
fn stop_demo(cell: &str, demo: &mut std::process::Child) -> bool {
    let _ = run_cell(&["down", "--name", cell]);
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(60) {
        if demo.try_wait().unwrap().is_some() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = demo.kill();
    let _ = demo.wait();
    false
}

/// The shipped description with its grasp models copied into `dir`, which the test
/// may then take away.
fn config_with_own_models(dir: &Path) -> (PathBuf, PathBuf) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for name in ["cedirnet_atto_synthetic.onnx", "cedirnet_atto_synthetic.card.json", "locnet.onnx", "locnet.card.json"] {
        std::fs::copy(repo.join("models").join(name), dir.join(name)).unwrap();
    }
    let dense = dir.join("cedirnet_atto_synthetic.onnx");
    let config = shipped_config(dir, |text| {
        let text = tolerate_vm_stalls(text);
        let shipped = format!("{:?}", repo.join("models/cedirnet_atto_synthetic.onnx").display().to_string());
        text.replacen(&shipped, &format!("{:?}", dense.display().to_string()), 1)
    });
    (config, dense)
}

#[test]
fn a_model_file_that_disappears_keeps_inference_restarting_with_the_reason_until_it_is_back() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    cell_ipc::iceoryx2::prelude::set_log_level(cell_ipc::iceoryx2::prelude::LogLevel::Error);
    let dir = tempfile::tempdir().unwrap();
    let (config, dense) = config_with_own_models(dir.path());
    let name = unique_cell("nomodel");
    let right = ArmWatch::start(&name, ArmId::Right);
    let mut cell = cell_system_tests::RunningCell::start(&name, &["--config", config.to_str().unwrap()]);
    let before = cell.wait_all_running(Duration::from_secs(60));
    let pid_of = |s: &cell_contract::SupervisorStatus, p: &str| s.as_slice().iter().find(|q| q.name.as_str() == p).unwrap().pid;

    // The model file goes; the running process keeps its model, a restarted one cannot load it.
    let aside = dir.path().join("moved.onnx");
    std::fs::rename(&dense, &aside).unwrap();
    unsafe { libc::kill(pid_of(&before, "inference") as i32, libc::SIGKILL) };
    let (failing, _) = cell.wait_for(Duration::from_secs(30), |s| {
        s.as_slice().iter().any(|p| p.name.as_str() == "inference" && p.restarts >= 2 && p.detail.as_str().contains("cedirnet_atto_synthetic.onnx"))
    });
    let detail = failing.as_slice().iter().find(|p| p.name.as_str() == "inference").unwrap().detail;
    println!("inference without its model: {}", detail.as_str());
    for other in ["camera", "planner", "torque_loop_left", "torque_loop_right"] {
        assert_eq!(pid_of(&failing, other), pid_of(&before, other), "{other} was disturbed");
    }

    // Back: the next restart loads it and frames flow again.
    std::fs::rename(&aside, &dense).unwrap();
    let (back, took) = cell.wait_for(Duration::from_secs(30), |s| s.as_slice().iter().any(|p| p.name.as_str() == "inference" && beating(p)));
    let received = back.as_slice().iter().find(|p| p.name.as_str() == "inference").unwrap().received;
    cell.wait_for(Duration::from_secs(20), |s| s.as_slice().iter().any(|p| p.name.as_str() == "inference" && p.received > received + 3));
    println!("inference running again {took:?} after the model came back");
    let mut problems = Vec::new();
    check_arm_states(ArmId::Right, &right.snapshot(), &mut problems);
    assert!(problems.is_empty(), "{problems:?}");
}

/// Set in the re-executed test inside its own mount namespace.
const SHM_INNER: &str = "CELL_TEST_SHM_FULL_INNER";

#[test]
fn a_nearly_full_dev_shm_keeps_the_camera_restarting_with_the_reason_until_space_is_back() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    if std::env::var_os(SHM_INNER).is_some() {
        return shm_full_inside_namespace();
    }
    // The cell runs in a private mount namespace with its own 400 MB /dev/shm, which
    // the test then fills; the machine's /dev/shm is not touched.
    let probe = Command::new("unshare").args(["-m", "true"]).status();
    if !probe.map(|s| s.success()).unwrap_or(false) {
        assert!(std::env::var_os("CI").is_none(), "CI runs as root and must be able to run this test");
        eprintln!("skipped: unshare -m is not permitted here");
        return;
    }
    let exe = std::env::current_exe().unwrap();
    let script = format!(
        "mount -t tmpfs -o size=400m tmpfs /dev/shm && exec {} --exact a_nearly_full_dev_shm_keeps_the_camera_restarting_with_the_reason_until_space_is_back --nocapture",
        exe.display()
    );
    let out = Command::new("unshare").args(["-m", "sh", "-c", &script]).env(SHM_INNER, "1").output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{}", stdout.lines().filter(|l| l.starts_with("shm:")).collect::<Vec<_>>().join("\n"));
    assert!(out.status.success() && stdout.contains("test result: ok. 1 passed"), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
}

fn shm_full_inside_namespace() {
    cell_ipc::iceoryx2::prelude::set_log_level(cell_ipc::iceoryx2::prelude::LogLevel::Error);
    let dir = tempfile::tempdir().unwrap();
    let config = shipped_config(dir.path(), |text| {
        tolerate_vm_stalls(text).replace("name = \"inference\"\n", "name = \"inference\"\nenabled = false\n").replace("name = \"planner\"\n", "name = \"planner\"\nenabled = false\n")
    });
    let name = unique_cell("shmfull");
    let mut cell = cell_system_tests::RunningCell::start(&name, &["--config", config.to_str().unwrap()]);
    let before = cell.wait_all_running(Duration::from_secs(60));
    let pid_of = |s: &cell_contract::SupervisorStatus, p: &str| s.as_slice().iter().find(|q| q.name.as_str() == p).unwrap().pid;

    // All but 16 MB of /dev/shm taken, then the camera restarted into it.
    let free = |path: &str| -> u64 {
        let c = std::ffi::CString::new(path).unwrap();
        let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
        assert_eq!(unsafe { libc::statvfs(c.as_ptr(), &mut st) }, 0);
        st.f_bavail as u64 * st.f_frsize as u64
    };
    let filler = Path::new("/dev/shm/test_filler");
    let file = std::fs::File::create(filler).unwrap();
    // What the cell holds may still grow while we fill: take it in 4 MB steps.
    use std::os::fd::AsRawFd;
    let mut take = 0u64;
    while free("/dev/shm") > 24 << 20 {
        let step = (free("/dev/shm") - (16 << 20)).min(4 << 20);
        if unsafe { libc::posix_fallocate(file.as_raw_fd(), take as i64, step as i64) } != 0 {
            break;
        }
        take += step;
    }
    println!("shm: {} MB of /dev/shm taken, {} MB left", take >> 20, free("/dev/shm") >> 20);
    unsafe { libc::kill(pid_of(&before, "camera") as i32, libc::SIGKILL) };
    // Each failed start says why; one that got less far (no room even for its
    // node) would only show its exit, so the reason is waited for.
    let (failing, _) = cell.wait_for(Duration::from_secs(40), |s| {
        s.as_slice().iter().any(|p| p.name.as_str() == "camera" && p.restarts >= 2 && p.detail.as_str().contains("MB free"))
    });
    let detail = failing.as_slice().iter().find(|p| p.name.as_str() == "camera").unwrap().detail;
    println!("shm: camera: {}", detail.as_str());
    for other in ["torque_loop_left", "torque_loop_right"] {
        assert_eq!(pid_of(&failing, other), pid_of(&before, other), "{other} was disturbed");
    }

    // Space back: the camera runs again.
    drop(file);
    std::fs::remove_file(filler).unwrap();
    let (_, took) = cell.wait_for(Duration::from_secs(30), |s| s.as_slice().iter().any(|p| p.name.as_str() == "camera" && beating(p)));
    println!("shm: camera running again {took:?} after the space came back");
}
