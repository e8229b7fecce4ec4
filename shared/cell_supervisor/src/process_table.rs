use std::time::{Duration, Instant};

use cell_contract::supervisor::MAX_SUPERVISED_PROCESSES;
use cell_contract::{HealthMessage, MessageHeader, ProcessStatus, SupervisorStatus};

use crate::{ProcessSpec, SupervisedProcess, SupervisionEvent};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SupervisionTimings {
    pub heartbeat_timeout: Duration,
    /// Allowance for the first heartbeat after a start.
    pub startup_timeout: Duration,
    pub backoff_initial: Duration,
    pub backoff_max: Duration,
    pub stable_after: Duration,
    pub shutdown_grace: Duration,
}

/// All supervised processes of a cell, in start order.
pub struct ProcessTable {
    processes: Vec<SupervisedProcess>,
    timings: SupervisionTimings,
    status_sequence: u64,
}

impl ProcessTable {
    /// At most [`MAX_SUPERVISED_PROCESSES`] specs are accepted (the status
    /// message is fixed-size); config validation keeps the list shorter.
    pub fn new(specs: Vec<ProcessSpec>, timings: SupervisionTimings) -> Result<Self, String> {
        if specs.len() > MAX_SUPERVISED_PROCESSES {
            return Err(format!("{} processes configured; at most {MAX_SUPERVISED_PROCESSES} are supported", specs.len()));
        }
        let processes = specs.into_iter().map(|s| SupervisedProcess::new(s, &timings)).collect();
        Ok(Self { processes, timings, status_sequence: 0 })
    }

    pub fn processes(&self) -> &[SupervisedProcess] {
        &self.processes
    }

    /// Restarts the named process (SIGTERM; it comes back as after an exit);
    /// false when it does not run.
    pub fn restart(&mut self, name: &str) -> bool {
        self.processes.iter_mut().find(|p| p.name() == name).is_some_and(SupervisedProcess::request_restart)
    }

    pub fn poll(&mut self, now: Instant) -> Vec<SupervisionEvent> {
        let timings = self.timings;
        self.processes.iter_mut().filter_map(|p| p.poll(now, &timings)).collect()
    }

    pub fn on_health(&mut self, message: &HealthMessage, now: Instant) -> bool {
        self.processes.iter_mut().any(|p| p.on_health(message, now))
    }

    pub fn status(&mut self, supervisor_pid: u32, uptime: Duration, now: Instant) -> SupervisorStatus {
        let mut processes = [ProcessStatus::default(); MAX_SUPERVISED_PROCESSES];
        for (slot, p) in processes.iter_mut().zip(&self.processes) {
            *slot = p.status(now);
        }
        let status = SupervisorStatus {
            header: MessageHeader::now(self.status_sequence),
            supervisor_pid,
            process_count: self.processes.len() as u32,
            uptime_ms: uptime.as_millis() as u64,
            processes,
        };
        self.status_sequence += 1;
        status
    }

    /// Stops every process, last started first, SIGKILLing what outlives the grace.
    pub fn shutdown(&mut self) {
        for p in self.processes.iter_mut().rev() {
            p.request_stop();
        }
        let deadline = Instant::now() + self.timings.shutdown_grace;
        while Instant::now() < deadline {
            if self.processes.iter_mut().all(SupervisedProcess::reap) {
                return;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        for p in self.processes.iter_mut() {
            if !p.reap() {
                tracing::warn!(process = p.name(), "did not stop within the grace period; killing it");
                p.kill();
            }
        }
        while !self.processes.iter_mut().all(SupervisedProcess::reap) {
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cell_contract::{HealthEvent, ProcessRunState};
    use std::path::PathBuf;

    fn timings() -> SupervisionTimings {
        SupervisionTimings {
            heartbeat_timeout: Duration::from_millis(300),
            startup_timeout: Duration::from_millis(300),
            backoff_initial: Duration::from_millis(20),
            backoff_max: Duration::from_millis(100),
            stable_after: Duration::from_secs(10),
            shutdown_grace: Duration::from_millis(500),
        }
    }

    fn spec(name: &str, program: &str, args: &[&str]) -> ProcessSpec {
        ProcessSpec {
            name: name.into(),
            program: PathBuf::from(program),
            args: args.iter().map(|s| s.to_string()).collect(),
            cpu_affinity: vec![],
            nice: 0,
        }
    }

    fn poll_until(table: &mut ProcessTable, limit: Duration, mut done: impl FnMut(&SupervisionEvent) -> bool) -> Vec<SupervisionEvent> {
        let start = Instant::now();
        let mut seen = Vec::new();
        while start.elapsed() < limit {
            for e in table.poll(Instant::now()) {
                let stop = done(&e);
                seen.push(e);
                if stop {
                    return seen;
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        panic!("condition not reached in {limit:?}; events: {seen:?}");
    }

    #[test]
    fn a_crashing_process_is_restarted_with_backoff() {
        let mut table = ProcessTable::new(vec![spec("crasher", "/bin/sh", &["-c", "exit 3"])], timings()).unwrap();
        let mut exits = 0;
        let events = poll_until(&mut table, Duration::from_secs(5), |e| {
            if let SupervisionEvent::Exited { reason, .. } = e {
                assert_eq!(*reason, crate::ExitReason::Code(3));
                exits += 1;
            }
            exits == 3
        });
        let delays: Vec<_> = events
            .iter()
            .filter_map(|e| match e {
                SupervisionEvent::Exited { restart_in, .. } => Some(restart_in.as_millis()),
                _ => None,
            })
            .collect();
        assert_eq!(delays, [20, 40, 80]);
        assert_eq!(table.processes()[0].restarts(), 3);
        table.shutdown();
    }

    #[test]
    fn a_silent_process_is_killed_as_hung_and_restarted() {
        let mut table = ProcessTable::new(vec![spec("sleeper", "/bin/sleep", &["30"])], timings()).unwrap();
        let events = poll_until(&mut table, Duration::from_secs(5), |e| matches!(e, SupervisionEvent::Exited { .. }));
        assert!(events.iter().any(|e| matches!(e, SupervisionEvent::Hung { .. })), "{events:?}");
        assert!(events.iter().any(|e| matches!(e, SupervisionEvent::Exited { reason: crate::ExitReason::Signal(9), .. })));
        table.shutdown();
        assert!(table.processes()[0].pid().is_none());
    }

    #[test]
    fn heartbeats_from_the_current_child_keep_it_running() {
        let mut table = ProcessTable::new(vec![spec("sleeper", "/bin/sleep", &["30"])], timings()).unwrap();
        table.poll(Instant::now());
        let pid = table.processes()[0].pid().unwrap();
        let stale = HealthMessage::new(MessageHeader::now(0), "sleeper", pid + 100_000, HealthEvent::Heartbeat);
        assert!(!table.on_health(&stale, Instant::now()));
        let start = Instant::now();
        while start.elapsed() < Duration::from_millis(900) {
            let beat = HealthMessage::new(MessageHeader::now(0), "sleeper", pid, HealthEvent::Heartbeat);
            assert!(table.on_health(&beat, Instant::now()));
            assert!(table.poll(Instant::now()).is_empty(), "a beating process must not be touched");
            std::thread::sleep(Duration::from_millis(50));
        }
        assert_eq!(table.processes()[0].state(), ProcessRunState::Running);
        let status = table.status(1, Duration::from_secs(1), Instant::now());
        assert_eq!(status.as_slice()[0].pid, pid);
        assert!(status.as_slice()[0].last_heartbeat_ms < 100);
        table.shutdown();
    }

    #[test]
    fn a_missing_binary_is_reported_and_retried() {
        let mut table = ProcessTable::new(vec![spec("ghost", "/nonexistent/cell-ghost", &[])], timings()).unwrap();
        let events = table.poll(Instant::now());
        match &events[..] {
            [SupervisionEvent::SpawnFailed { error, .. }] => assert!(error.contains("/nonexistent/cell-ghost"), "{error}"),
            other => panic!("{other:?}"),
        }
        table.shutdown();
    }
}
