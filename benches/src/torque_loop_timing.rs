//! Timing of the real torque loop (simulated FR3 paced by clock_nanosleep, the real
//! controller tracking the standard trajectory over and over, the I/O thread
//! publishing states) against `cyclictest` — the reference for what this kernel can
//! do at 1 kHz — run on the same machine in the same invocation.

use std::process::Command;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use anyhow::Context;
use arm_control::point_to_point::standard_test_trajectory;
use arm_control::ArmController;
use cell_contract::{ArmCommand, ArmCommandKind, ArmId, ArmMode, CommandSource, JointTrajectory, MessageHeader};
use cell_process::realtime::{apply_to_current_thread, RealtimeRequest, RealtimeOutcome};
use fr3_hardware::sim::SimFr3;
use fr3_hardware::{ArmInterface, Pacing};
use fr3_model::Fr3Model;
use torque_loop::{ArmBackend, IoBridge, LoopShared, RtLoop, TorqueLoopSettings};

/// Per-tick samples of one loop run, nanoseconds.
pub struct LoopSamples {
    pub lateness_ns: Vec<u64>,
    pub compute_ns: Vec<u64>,
    pub missed_periods: u64,
    pub trajectories_completed: u64,
    pub realtime: RealtimeOutcome,
    /// Faults the loop latched during the run (empty on a clean run).
    pub latched_faults: Vec<&'static str>,
}

pub const FIFO_PRIORITY: i32 = 80;

/// Runs the loop for `ticks` ticks on the calling thread (set to SCHED_FIFO 80 and
/// mlockall where permitted).
pub fn run_torque_loop(ticks: usize, cell: &str) -> anyhow::Result<LoopSamples> {
    let loaded = cell_config::load_embedded_default().map_err(|e| anyhow::anyhow!("{e}"))?;
    let arm = ArmId::Right;
    let settings = TorqueLoopSettings::from_config(&loaded.config, arm, Pacing::RealTime);
    let model = Fr3Model::with_franka_hand();
    let shared = Arc::new(LoopShared::default());
    let io = {
        let (shared, cell) = (shared.clone(), cell.to_owned());
        let (tx, rx) = std::sync::mpsc::channel();
        let thread = std::thread::spawn(move || match IoBridge::open(&cell, "torque_loop_right", arm, false, shared) {
            Ok(bridge) => {
                let _ = tx.send(Ok(()));
                bridge.run();
            }
            Err(e) => {
                let _ = tx.send(Err(e));
            }
        });
        rx.recv().context("io thread")??;
        thread
    };
    let realtime = apply_to_current_thread(&RealtimeRequest { fifo_priority: FIFO_PRIORITY, lock_memory: true, stack_prefault_bytes: 512 * 1024 });
    let mut backend = ArmBackend::Sim(Box::new(SimFr3::new(settings.sim.clone(), model)));
    let first = backend.read()?;
    let controller = ArmController::new(settings.controller, model, first.q);
    let mut rt = RtLoop::new(backend, controller, shared.clone(), None, 0);

    let mut trajectory = JointTrajectory::new_boxed();
    let (mut lateness_ns, mut compute_ns) = (Vec::with_capacity(ticks), Vec::with_capacity(ticks));
    let mut completed = 0;
    let mut was_tracking = false;
    for tick in 0..ticks {
        // The commanders, as the supervisor and planner would send them.
        if tick % 50 == 0 {
            for source in [CommandSource::Supervisor, CommandSource::Planner] {
                let _ = shared.commands.push(ArmCommand::new(MessageHeader::now(0), ArmCommandKind::Keepalive, source));
            }
        }
        let mode = rt.controller().mode();
        if mode == ArmMode::Holding && tick % 50 == 1 {
            let points = standard_test_trajectory(&rt.controller().measured_q());
            trajectory.header = MessageHeader::now(0);
            trajectory.trajectory_id = tick as u64 + 1;
            trajectory.count = points.len() as u32;
            trajectory.points[..points.len()].copy_from_slice(&points);
            shared.trajectory.offer(&trajectory);
        }
        if was_tracking && mode == ArmMode::Holding {
            completed += 1;
        }
        was_tracking = mode == ArmMode::Tracking;
        anyhow::ensure!(rt.tick_once(), "the arm backend failed");
        let (late, compute) = rt.last_tick_timing();
        lateness_ns.push(late);
        compute_ns.push(compute);
    }
    let missed_periods = shared.missed_deadlines.load(Ordering::Relaxed);
    // A fault here is a measurement too: on a machine without PREEMPT_RT a stall of
    // 20 periods raises communication_constraints, as it would on a real FR3.
    let latched_faults: Vec<&'static str> = cell_contract::arm_faults::names(rt.controller().faults()).collect();
    shared.finished.store(true, Ordering::Release);
    let _ = io.join();
    Ok(LoopSamples { lateness_ns, compute_ns, missed_periods, trajectories_completed: completed, realtime, latched_faults })
}

/// cyclictest's wake-up latencies at 1 kHz, same priority, same duration.
pub struct CyclictestSamples {
    /// Histogram: (latency µs, count); the last bucket also counts overflows.
    pub histogram_us: Vec<(u64, u64)>,
    pub max_us: u64,
    pub command: String,
}

pub fn run_cyclictest(loops: usize) -> anyhow::Result<CyclictestSamples> {
    let args = ["-m", "-q", "-p", &FIFO_PRIORITY.to_string(), "-i", "1000", "-l", &loops.to_string(), "-h", "5000"].map(String::from);
    let out = Command::new("cyclictest")
        .args(&args)
        .output()
        .context("running cyclictest (Debian package rt-tests: apt-get install rt-tests)")?;
    anyhow::ensure!(out.status.success(), "cyclictest failed: {}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let mut histogram_us = Vec::new();
    let mut max_us = 0;
    let mut overflows = 0;
    for line in text.lines() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        if line.starts_with("# Max Latencies:") {
            max_us = fields.last().and_then(|v| v.parse().ok()).unwrap_or(0);
        } else if line.starts_with("# Histogram Overflows:") {
            overflows = fields.last().and_then(|v| v.parse().ok()).unwrap_or(0);
        } else if !line.starts_with('#') && fields.len() == 2 {
            if let (Ok(us), Ok(count)) = (fields[0].parse::<u64>(), fields[1].parse::<u64>()) {
                if count > 0 {
                    histogram_us.push((us, count));
                }
            }
        }
    }
    anyhow::ensure!(!histogram_us.is_empty() || overflows > 0, "no histogram in cyclictest output:\n{text}");
    if overflows > 0 {
        histogram_us.push((max_us, overflows));
    }
    Ok(CyclictestSamples { histogram_us, max_us, command: format!("cyclictest {}", args.join(" ")) })
}

/// Nearest-rank quantile of a histogram.
pub fn histogram_quantile_us(histogram: &[(u64, u64)], q: f64) -> u64 {
    let total: u64 = histogram.iter().map(|(_, c)| c).sum();
    let rank = ((q * total as f64).ceil() as u64).max(1);
    let mut seen = 0;
    for (us, count) in histogram {
        seen += count;
        if seen >= rank {
            return *us;
        }
    }
    histogram.last().map_or(0, |(us, _)| *us)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_quantiles() {
        let h = [(10, 50), (20, 49), (300, 1)];
        assert_eq!(histogram_quantile_us(&h, 0.5), 10);
        assert_eq!(histogram_quantile_us(&h, 0.99), 20);
        assert_eq!(histogram_quantile_us(&h, 1.0), 300);
    }
}
