//! The inference process's heartbeats, from their own thread (and iceoryx2 node):
//! a frame of a large model on CPU takes seconds, longer than the supervisor's
//! heartbeat timeout, and must not read as a hang; a frame that takes longer than
//! `inference.frame_timeout_ms` does, and the heartbeats stop until it ends.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use cell_contract::{qos::ServiceQos, HealthEvent};
use cell_ipc::{CellNode, HealthReporter};

use crate::progress::Progress;

pub struct Heartbeat {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Heartbeat {
    /// Opens the health port (an error stops the start) and begins beating.
    pub fn start(cell: &str, qos: &ServiceQos, period: Duration, frame_timeout: Duration, progress: Arc<Progress>) -> anyhow::Result<Self> {
        let stop = Arc::new(AtomicBool::new(false));
        let (opened, result) = std::sync::mpsc::channel();
        let (cell, qos, flag) = (cell.to_owned(), *qos, stop.clone());
        let thread = std::thread::Builder::new().name("heartbeat".into()).spawn(move || {
            let reporter = CellNode::create(&cell, "inference_heartbeat")
                .and_then(|node| Ok((node.health_publisher(&qos)?, node)))
                .map(|(publisher, node)| (HealthReporter::new(publisher, "inference"), node));
            match reporter {
                Ok((mut health, _node)) => {
                    let _ = opened.send(Ok(()));
                    beat(&mut health, period, frame_timeout, &progress, &flag);
                    if let Some(failure) = progress.take_failure() {
                        health.last_words(&progress.counters(), &failure);
                    }
                    let _ = health.event(HealthEvent::Stopping, &progress.counters(), "");
                }
                Err(e) => {
                    let _ = opened.send(Err(anyhow::Error::from(e)));
                }
            }
        })?;
        result.recv().map_err(|_| anyhow::anyhow!("the heartbeat thread ended before it opened its port"))??;
        Ok(Heartbeat { stop, thread: Some(thread) })
    }
}

impl Drop for Heartbeat {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn beat(health: &mut HealthReporter, period: Duration, frame_timeout: Duration, progress: &Progress, stop: &AtomicBool) {
    if let Err(e) = health.event(HealthEvent::Started, &progress.counters(), "") {
        tracing::warn!("{e}");
    }
    let mut stalled = false;
    while !stop.load(Ordering::Relaxed) {
        std::thread::sleep(period);
        let busy = Duration::from_nanos(progress.busy_for_ns());
        if busy > frame_timeout {
            if !stalled {
                tracing::error!(busy_ms = busy.as_millis() as u64, timeout_ms = frame_timeout.as_millis() as u64, "a frame exceeds inference.frame_timeout_ms: heartbeats stop until it ends");
                stalled = true;
            }
            continue;
        }
        stalled = false;
        if let Some(warning) = progress.take_warning() {
            let _ = health.event(HealthEvent::Warning, &progress.counters(), &warning);
        }
        cell_process::heartbeat(health, &progress.counters());
    }
}
