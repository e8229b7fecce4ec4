//! The torque loop's voice, off the real-time thread: heartbeats with the loop's
//! counters, an error event (and a log line) for every rejection or fault the loop
//! queued, the systemd watchdog, and SIGTERM/SIGINT turned into a controlled stop.

use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::{Duration, Instant};

use cell_contract::{arm_faults, HealthEvent};
use cell_ipc::{CellNode, HealthCounters, HealthReporter};
use iceoryx2_bb_posix::signal::SignalHandler;

use crate::loop_shared::{LoopEvent, LoopShared};

const POLL: Duration = Duration::from_millis(5);
const WARNING_PERIOD: Duration = Duration::from_secs(5);

pub struct ReporterConfig {
    pub cell: String,
    pub process: String,
    pub health_qos: cell_contract::qos::ServiceQos,
    pub heartbeat_period: Duration,
    /// Real-time set-up steps that were refused, reported as warnings. The loop's
    /// thread sets itself up after this thread started, so they arrive later.
    pub realtime_warnings: std::sync::mpsc::Receiver<String>,
}

pub fn run(config: ReporterConfig, shared: Arc<LoopShared>) -> anyhow::Result<()> {
    let node = CellNode::create(&config.cell, &format!("{}_reporter", config.process))?;
    let mut health = HealthReporter::new(node.health_publisher(&config.health_qos)?, &config.process);
    let mut counters = counters_of(&shared);
    health.event(HealthEvent::Started, &counters, "")?;
    let mut next_heartbeat = Instant::now() + config.heartbeat_period;
    let mut ticks_at_last_heartbeat = u64::MAX;
    let mut reported_drops = [0u64; 3];
    let mut last_drop_warning = Instant::now() - WARNING_PERIOD;
    let mut reported_missed = 0;
    let mut last_missed_warning = Instant::now();
    while !shared.finished.load(Ordering::Acquire) {
        if SignalHandler::termination_requested() {
            tracing::info!("termination requested: stopping the arm, then exiting");
            shared.shutdown_requested.store(true, Ordering::Relaxed);
        }
        counters = counters_of(&shared);
        while let Ok(warning) = config.realtime_warnings.try_recv() {
            tracing::warn!("real-time set-up: {warning}");
            health.event(HealthEvent::Warning, &counters, &format!("realtime: {warning}"))?;
        }
        while let Some(event) = shared.events.pop() {
            let detail = describe(&event);
            tracing::error!("{detail}");
            health.event(HealthEvent::Error, &counters, &detail)?;
        }
        let drop_counters = [
            (&shared.events_dropped, "error events (a flood of bad input)"),
            (&shared.commands_dropped, "arm commands (a command flood)"),
            (&shared.states_dropped, "arm states (the I/O thread fell behind)"),
        ];
        for ((counter, what), reported) in drop_counters.into_iter().zip(reported_drops.iter_mut()) {
            let dropped = counter.load(Ordering::Relaxed);
            if dropped != *reported && last_drop_warning.elapsed() >= WARNING_PERIOD {
                last_drop_warning = Instant::now();
                tracing::warn!("{} {what} dropped", dropped - *reported);
                *reported = dropped;
            }
        }
        let missed = shared.missed_deadlines.load(Ordering::Relaxed);
        if missed != reported_missed && last_missed_warning.elapsed() >= WARNING_PERIOD {
            // Throttled, like ros2_control's overrun warnings.
            tracing::warn!(
                tick = shared.ticks.load(Ordering::Relaxed),
                "{} robot periods got no command in time (the robot reused the previous torque)",
                missed - reported_missed
            );
            reported_missed = missed;
            last_missed_warning = Instant::now();
        }
        if Instant::now() >= next_heartbeat {
            // The heartbeat vouches for the real-time loop, not for this thread: a
            // loop that stopped ticking goes silent and the supervisor restarts it.
            let ticks = shared.ticks.load(Ordering::Relaxed);
            if ticks != ticks_at_last_heartbeat {
                cell_process::heartbeat(&mut health, &counters);
            } else {
                tracing::error!(ticks, "the real-time loop has not ticked for a heartbeat period");
            }
            ticks_at_last_heartbeat = ticks;
            next_heartbeat += config.heartbeat_period;
        }
        std::thread::sleep(POLL);
    }
    health.event(HealthEvent::Stopping, &counters, "arm stopped and holding")?;
    Ok(())
}

fn counters_of(shared: &LoopShared) -> HealthCounters {
    HealthCounters {
        published: shared.states_published.load(Ordering::Relaxed),
        received: shared.inputs_received.load(Ordering::Relaxed),
        rejected: shared.inputs_rejected.load(Ordering::Relaxed),
        sequence_gaps: shared.missed_deadlines.load(Ordering::Relaxed),
        skipped: 0,
        last_sequence: shared.ticks.load(Ordering::Relaxed),
    }
}

fn describe(event: &LoopEvent) -> String {
    match event {
        LoopEvent::Rejected(r) => r.to_string(),
        LoopEvent::FaultsRaised(bits) => {
            format!("fault latched: {}", arm_faults::names(*bits).collect::<Vec<_>>().join(", "))
        }
        LoopEvent::BackendError => "arm backend failed; the loop ends".into(),
        LoopEvent::RecoveryFailed => "robot error recovery failed".into(),
    }
}
