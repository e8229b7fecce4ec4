//! The torque loops in a running cell (`cell up --sim`, camera and inference off):
//! 1 kHz on both arms, a controlled stop within limits and a hold when the planner
//! or the supervisor dies or hangs mid-trajectory, bad trajectories rejected with an
//! error event while the arm holds, and a 10 kHz command flood that does not slow
//! the loop. The stand-in planner is the real `cell arm test-trajectory` tool.

// Per-joint checks index several arrays with the same joint number.
#![allow(clippy::needless_range_loop)]

use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use arm_control::point_to_point::{append_quintic, standard_test_trajectory};
use cell_contract::{arm_faults, commander_flags, ArmCommandKind, ArmId, ArmMode, ArmState, CommandSource};
use cell_system_tests::{arms_only_config, bin, unique_cell, ArmWatch, RunningCell, TestPlanner};
use fr3_model::limits::DDQ_MAX;

/// One cell at a time: two 1 kHz SCHED_FIFO loops per cell on a 2-core machine.
static SERIAL: Mutex<()> = Mutex::new(());

struct ArmCell {
    cell: RunningCell,
    _dir: tempfile::TempDir,
    config: String,
}

fn start(tag: &str) -> ArmCell {
    let dir = tempfile::tempdir().unwrap();
    let config = arms_only_config(dir.path()).display().to_string();
    let name = unique_cell(tag);
    let mut cell = RunningCell::start(&name, &["--config", &config]);
    cell.wait_all_running(Duration::from_secs(20));
    ArmCell { cell, _dir: dir, config }
}

fn planner_tool(c: &ArmCell, arm: ArmId) -> Child {
    Command::new(bin("cell"))
        .args(["arm", "--name", &c.cell.name, "--config", &c.config, "test-trajectory", "--arm", arm.name()])
        .stdout(Stdio::piped())
        .spawn()
        .expect("cell arm test-trajectory")
}

fn signal(pid: u32, sig: i32) {
    assert_eq!(unsafe { libc::kill(pid as i32, sig) }, 0, "kill({pid}, {sig})");
}

/// Fraction of the FR3 acceleration limit a controlled stop plans with
/// (`torque_loop.stop_limit_fraction` in rt_config).
const STOP_LIMIT_FRACTION: f64 = 0.5;
/// The measured arm follows the planned stop through the joint impedance. At the
/// switch from the trajectory to the stop the light wrist joints overshoot the plan
/// for a few milliseconds (observed up to 1.26 x the FR3 limit on joint 5); the
/// robot checks torque, torque rate and velocity in torque mode, which stay inside.
const MEASURED_OVERSHOOT: f64 = 1.5;

/// The states from the first one in `Stopping` on: a planned stop within the FR3
/// limits, the arm following it, no robot reflex, torque rate within 1 Nm per tick,
/// and a still arm at the end.
fn assert_controlled_stop_and_hold(states: &[ArmState], expected_fault: u32) {
    let first_stop = states.iter().position(|s| s.mode == ArmMode::Stopping as u32).expect("the arm never entered a controlled stop");
    let moving_before = &states[first_stop.saturating_sub(1)];
    let speed = moving_before.dq.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(speed > 0.05, "the arm was not moving when it stopped ({speed} rad/s)");
    let stop = &states[first_stop.saturating_sub(2)..];
    for w in stop.windows(2) {
        assert_eq!(w[1].tick, w[0].tick + 1, "arm states not contiguous: tick {} then {}", w[0].tick, w[1].tick);
    }
    // Robot time, not loop ticks: a period the robot ran on the previous command
    // (a late wake-up on this non-RT machine) advances the plan by two steps.
    let dt = |a: &ArmState, b: &ArmState| (b.robot_tick - a.robot_tick) as f64 * 1e-3;
    for w in stop.windows(3) {
        let (dt1, dt2) = (dt(&w[0], &w[1]), dt(&w[1], &w[2]));
        for j in 0..7 {
            let v1 = (w[1].q_desired[j] - w[0].q_desired[j]) / dt1;
            let v2 = (w[2].q_desired[j] - w[1].q_desired[j]) / dt2;
            let planned = (v2 - v1) / ((dt1 + dt2) / 2.0);
            assert!(
                planned.abs() <= DDQ_MAX[j] * STOP_LIMIT_FRACTION * 1.05,
                "tick {}: joint {} planned deceleration {planned:.2} rad/s^2 (q_desired {:?}, modes {:?})",
                w[2].tick,
                j + 1,
                w.iter().map(|s| s.q_desired[j]).collect::<Vec<_>>(),
                w.iter().map(|s| s.mode).collect::<Vec<_>>()
            );
        }
    }
    for w in stop.windows(2) {
        for j in 0..7 {
            let acc = (w[1].dq[j] - w[0].dq[j]) / dt(&w[0], &w[1]);
            if acc.abs() > DDQ_MAX[j] * MEASURED_OVERSHOOT {
                let around: Vec<_> = stop
                    .iter()
                    .filter(|s| s.tick + 6 >= w[1].tick && s.tick <= w[1].tick + 3)
                    .map(|s| (s.tick, s.robot_tick, s.mode, s.dq[j], s.q_desired[j]))
                    .collect();
                panic!("tick {} (stop began at tick {}): joint {} decelerates at {acc:.2} rad/s^2; around: {around:?}", w[1].tick, states[first_stop].tick, j + 1);
            }
            let dtau = (w[1].tau_commanded[j] - w[0].tau_commanded[j]).abs();
            assert!(dtau <= 1.0 + 1e-9, "tick {}: joint {} torque step {dtau:.3} Nm in one tick (> 1000 Nm/s)", w[1].tick, j + 1);
        }
        assert_eq!(w[1].fault_flags & arm_faults::ROBOT_REFLEXES, 0, "robot reflex during the stop: {:?}", arm_faults::names(w[1].fault_flags).collect::<Vec<_>>());
    }
    let last = states.last().unwrap();
    assert_eq!(last.mode, ArmMode::Faulted as u32, "the arm does not hold with a latched fault");
    assert_ne!(last.fault_flags & expected_fault, 0, "faults {:?}", arm_faults::names(last.fault_flags).collect::<Vec<_>>());
    let tail = &states[states.len().saturating_sub(300)..];
    for j in 0..7 {
        assert!(last.dq[j].abs() < 0.01, "joint {} still moving at {} rad/s", j + 1, last.dq[j]);
        let drift = tail.iter().map(|s| (s.q[j] - last.q[j]).abs()).fold(0.0, f64::max);
        assert!(drift < 2e-3, "joint {} drifts {drift} rad while holding", j + 1);
    }
}

/// Waits until the arm has tracked trajectory motion for `into`.
fn wait_tracking(watch: &ArmWatch, into: Duration) {
    watch.wait_until(Duration::from_secs(5), "trajectory accepted", |s| s.trajectory_id != 0);
    std::thread::sleep(into);
    let s = watch.latest().unwrap();
    assert_eq!(
        s.mode,
        ArmMode::Tracking as u32,
        "the trajectory did not run on: faults {:?}, missed periods {}",
        arm_faults::names(s.fault_flags).collect::<Vec<_>>(),
        s.timing.missed_deadlines
    );
}

fn wait_stopped(watch: &ArmWatch) -> Vec<ArmState> {
    watch.wait_until(Duration::from_secs(5), "controlled stop and hold", |s| s.mode == ArmMode::Faulted as u32);
    std::thread::sleep(Duration::from_millis(500));
    watch.snapshot()
}

#[test]
fn both_arms_run_at_1_khz_and_report_in_cell_status() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let c = start("rate");
    std::thread::sleep(Duration::from_millis(2500));
    let status = |c: &ArmCell| -> serde_json::Value {
        let out = Command::new(bin("cell")).args(["status", "--name", &c.cell.name, "--json"]).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    // Five status samples 1.1 s apart: every one-second window is seen at least once.
    let mut samples = Vec::new();
    for _ in 0..5 {
        samples.push((status(&c), Instant::now()));
        std::thread::sleep(Duration::from_millis(1100));
    }
    for arm in 0..2 {
        let at = |k: usize| &samples[k].0["arms"][arm];
        let name = at(0)["name"].as_str().unwrap().to_owned();
        let mut rates: Vec<f64> = (0..5).map(|k| at(k)["rate_hz"].as_f64().unwrap()).collect();
        rates.sort_by(f64::total_cmp);
        // One window may lose periods to a stall of this shared VM; the median may not.
        assert!((rates[2] - 1000.0).abs() <= 10.0, "{name}: median rate {} Hz ({rates:?})", rates[2]);
        for k in 1..5 {
            assert!(at(k)["ticks"].as_u64() > at(k - 1)["ticks"].as_u64(), "{name}: ticks did not increase");
        }
        // Every robot period is either a loop tick or a period the robot ran on the
        // previous command (counted as missed): none vanish.
        let periods = |k: usize| at(k)["ticks"].as_u64().unwrap() + at(k)["missed_deadlines"].as_u64().unwrap();
        let elapsed_ms = (samples[4].1 - samples[0].1).as_secs_f64() * 1000.0;
        let counted = (periods(4) - periods(0)) as f64;
        assert!((counted - elapsed_ms).abs() < 0.02 * elapsed_ms + 50.0, "{name}: {counted} robot periods in {elapsed_ms:.0} ms");
        let last = at(4);
        for key in ["late_p99_us", "late_max_us", "compute_p999_us", "missed_deadlines"] {
            assert!(last[key].as_f64().is_some(), "{name}: {key} missing in {last}");
        }
        assert_eq!(last["mode"], "holding");
        assert_eq!(last["faults"].as_array().unwrap().len(), 0, "{last}");
        assert!(last["realtime"]["fifo"].is_boolean() && last["realtime"]["mlocked"].is_boolean());
        println!(
            "{name}: rates {rates:?} Hz, {counted} periods in {elapsed_ms:.0} ms, late p99 {} us, compute p99.9 {} us",
            last["late_p99_us"], last["compute_p999_us"]
        );
    }
}

fn planner_dies_mid_trajectory(sig: i32, tag: &str) {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let c = start(tag);
    let watch = ArmWatch::start(&c.cell.name, ArmId::Right);
    let mut tool = planner_tool(&c, ArmId::Right);
    wait_tracking(&watch, Duration::from_millis(400));
    signal(tool.id(), sig);
    let states = wait_stopped(&watch);
    assert_controlled_stop_and_hold(&states, arm_faults::COMMAND_TIMEOUT);
    if sig == libc::SIGSTOP {
        signal(tool.id(), libc::SIGCONT);
    }
    let status = tool.wait().unwrap();
    assert!(!status.success(), "the planner tool must not report success for a stopped motion");
}

#[test]
fn kill_9_of_the_planner_mid_trajectory_stops_the_arm_within_limits_and_it_holds() {
    planner_dies_mid_trajectory(libc::SIGKILL, "pk");
}

#[test]
fn sigstop_of_the_planner_mid_trajectory_stops_the_arm_within_limits_and_it_holds() {
    planner_dies_mid_trajectory(libc::SIGSTOP, "ps");
}

#[test]
fn sigstop_of_the_supervisor_mid_trajectory_stops_the_arm_and_it_holds() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let c = start("ss");
    let watch = ArmWatch::start(&c.cell.name, ArmId::Right);
    let mut tool = planner_tool(&c, ArmId::Right);
    wait_tracking(&watch, Duration::from_millis(400));
    signal(c.cell.pid(), libc::SIGSTOP);
    let states = wait_stopped(&watch);
    signal(c.cell.pid(), libc::SIGCONT);
    assert_controlled_stop_and_hold(&states, arm_faults::COMMAND_TIMEOUT);
    let _ = tool.wait();
}

#[test]
fn kill_9_of_the_supervisor_mid_trajectory_stops_the_arm_before_its_loop_exits() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut c = start("sk");
    let watch = ArmWatch::start(&c.cell.name, ArmId::Right);
    let mut tool = planner_tool(&c, ArmId::Right);
    let loop_pid = c.cell.process("torque_loop_right").unwrap().pid;
    wait_tracking(&watch, Duration::from_millis(400));
    signal(c.cell.pid(), libc::SIGKILL);
    c.cell.wait_exit(Duration::from_secs(2));
    // The loop's parent-death signal asks for a controlled stop; it exits holding.
    let start = Instant::now();
    while cell_system_tests::is_alive(loop_pid) {
        assert!(start.elapsed() < Duration::from_secs(5), "the torque loop did not stop and exit after its supervisor died");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(100));
    let states = watch.snapshot();
    let first_stop = states.iter().position(|s| s.mode == ArmMode::Stopping as u32).expect("no controlled stop");
    let mut tail = states[first_stop..].to_vec();
    // The last states show the arm at rest; hold them as "holding" for the check.
    let last = *tail.last().unwrap();
    assert!(last.dq.iter().all(|v| v.abs() < 0.01), "the loop exited with the arm moving: {:?}", last.dq);
    tail.iter_mut().for_each(|s| {
        if s.mode != ArmMode::Stopping as u32 {
            s.mode = ArmMode::Faulted as u32
        }
    });
    assert_controlled_stop_and_hold(&states[..first_stop].iter().copied().chain(tail).collect::<Vec<_>>(), arm_faults::STOP_REQUESTED);
    let _ = tool.wait();
}

/// Sends one bad trajectory and checks: rejected with an error event naming why,
/// the fault latched and published, the arm holding still; then clears it.
fn rejected(tag: &str, expected_words: &str, make: impl FnOnce(&[f64; 7]) -> (Vec<cell_contract::TrajectoryPoint>, Duration)) {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut c = start(tag);
    let watch = ArmWatch::start(&c.cell.name, ArmId::Right);
    let before = watch.wait_until(Duration::from_secs(3), "supervisor keepalives", |s| s.commanders & commander_flags::SUPERVISOR != 0);
    let mut planner = TestPlanner::new(&c.cell.name, ArmId::Right);
    let (points, age) = make(&before.q);
    planner.send(7, &points, age);
    let faulted = watch.wait_until(Duration::from_secs(3), "trajectory rejected", |s| s.fault_flags & arm_faults::TRAJECTORY_REJECTED != 0);
    assert_eq!(faulted.trajectory_id, 0, "a rejected trajectory must not run");
    std::thread::sleep(Duration::from_millis(300));
    let after = watch.latest().unwrap();
    for j in 0..7 {
        assert!((after.q[j] - before.q[j]).abs() < 2e-3, "joint {} moved {} rad after the rejection", j + 1, after.q[j] - before.q[j]);
    }
    assert!(watch.snapshot().iter().all(|s| s.trajectory_id == 0 && s.mode != ArmMode::Tracking as u32));
    let (status, _) = c.cell.wait_for(Duration::from_secs(3), |s| {
        s.as_slice().iter().any(|p| p.name.as_str() == "torque_loop_right" && p.detail.as_str().contains("trajectory rejected"))
    });
    let detail = status.as_slice().iter().find(|p| p.name.as_str() == "torque_loop_right").unwrap().detail.as_str().to_owned();
    assert!(detail.contains(expected_words), "error event `{detail}` does not say `{expected_words}`");
    println!("{tag}: {detail}");
    planner.command(ArmCommandKind::ClearFaults, CommandSource::Supervisor);
    watch.wait_until(Duration::from_secs(2), "faults cleared", |s| s.fault_flags == 0 && s.mode == ArmMode::Holding as u32);
}

#[test]
fn a_trajectory_with_nan_is_rejected_and_the_arm_holds() {
    rejected("nan", "not finite", |q| {
        let mut p = standard_test_trajectory(q);
        p[30].dq[4] = f64::NAN;
        (p, Duration::ZERO)
    });
}

#[test]
fn a_jumping_trajectory_is_rejected_and_the_arm_holds() {
    rejected("jump", "joint 3", |q| {
        let mut p = standard_test_trajectory(q);
        p[30].q[2] += 0.2;
        (p, Duration::ZERO)
    });
}

#[test]
fn an_over_limit_trajectory_is_rejected_and_the_arm_holds() {
    rejected("limit", "joint 4", |q| {
        let mut goal = *q;
        goal[3] = -0.05; // past the FR3 upper limit of joint 4 (-0.1518)
        let mut p = Vec::new();
        append_quintic(&mut p, q, &goal, 0.5, 0.01);
        (p, Duration::ZERO)
    });
}

#[test]
fn a_stale_trajectory_is_rejected_and_the_arm_holds() {
    rejected("stale", "stale", |q| (standard_test_trajectory(q), Duration::from_secs(1)));
}

#[test]
fn a_10_khz_command_flood_does_not_slow_the_loop() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let c = start("flood");
    let watch = ArmWatch::start(&c.cell.name, ArmId::Right);
    watch.wait_until(Duration::from_secs(3), "first state", |_| true);
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let rogue = {
        let (cell, stop) = (c.cell.name.clone(), stop.clone());
        std::thread::spawn(move || {
            let mut rogue = TestPlanner::new(&cell, ArmId::Right);
            let (mut sent, start) = (0u64, Instant::now());
            // Bursts every millisecond: 10 kHz on average without a spinning core.
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                let due = (start.elapsed().as_secs_f64() * 10_000.0) as u64;
                while sent < due {
                    rogue.command(ArmCommandKind::Keepalive, CommandSource::Supervisor);
                    sent += 1;
                }
                std::thread::sleep(Duration::from_micros(500));
            }
            sent as f64 / start.elapsed().as_secs_f64()
        })
    };
    std::thread::sleep(Duration::from_millis(1500));
    let out = Command::new(bin("cell"))
        .args(["arm", "--name", &c.cell.name, "--config", &c.config, "test-trajectory", "--arm", "right"])
        .output()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1200));
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let rate_sent = rogue.join().unwrap();
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|_| panic!("{}", String::from_utf8_lossy(&out.stderr)));
    println!("flood at {rate_sent:.0} commands/s; tracking under flood: {report}");
    assert!(rate_sent > 9000.0, "the flood ran at only {rate_sent:.0}/s");
    assert_eq!(report["result"], "completed", "{report}");
    assert!(report["rms_error_rad"].as_f64().unwrap() <= 1e-3, "{report}");
    let states = watch.snapshot();
    // One entry per completed one-second window that lay inside the flood (it began
    // 1.5 s into the recording and ran to its end).
    let mut windows: Vec<(f64, u64)> = Vec::new();
    for s in &states[1500.min(states.len())..] {
        let w = (s.timing.rate_hz, s.timing.compute_p999_ns);
        if w.0 > 0.0 && windows.last() != Some(&w) {
            windows.push(w);
        }
    }
    windows.remove(0); // the window that began before the flood
    assert!(windows.len() >= 3, "too few windows under the flood: {windows:?}");
    let mut rates: Vec<f64> = windows.iter().map(|w| w.0).collect();
    rates.sort_by(f64::total_cmp);
    println!("loop rate under the flood, per second: {rates:?}");
    // A single window can lose periods to a stall of this shared VM (the flood is not
    // the cause: the loop's own compute time, below, stays far inside the period).
    assert!(rates[rates.len() / 2] >= 990.0, "median loop rate {} Hz under the flood", rates[rates.len() / 2]);
    for (rate, compute_p999_ns) in &windows {
        assert!(*compute_p999_ns < 300_000, "compute p99.9 {} us (rate {rate} Hz): the flood eats the loop's period", compute_p999_ns / 1000);
    }
    for w in states.windows(2) {
        assert_eq!(w[1].tick, w[0].tick + 1, "states lost under the flood");
    }
}
