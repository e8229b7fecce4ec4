use std::time::{Duration, Instant};

use cell_contract::supervisor::ProcessStatus;
use cell_contract::{FixedString, HealthEvent, HealthMessage, ProcessRunState};

use crate::{Backoff, ChildProcess, ExitReason, ProcessSpec, SupervisionTimings};

/// What happened to a process during one poll; the caller logs it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SupervisionEvent {
    Started { name: String, pid: u32 },
    Exited { name: String, pid: u32, reason: ExitReason, restart_in: Duration },
    Hung { name: String, pid: u32, silent_for: Duration },
    SpawnFailed { name: String, error: String, restart_in: Duration },
}

/// One process under supervision and its restart state.
pub struct SupervisedProcess {
    spec: ProcessSpec,
    child: Option<ChildProcess>,
    state: ProcessRunState,
    restarts: u32,
    backoff: Backoff,
    started_at: Option<Instant>,
    restart_at: Option<Instant>,
    last_heartbeat: Option<Instant>,
    last_health: Option<HealthMessage>,
    detail: String,
    /// The current child's last Error event: kept in the detail after it exits, so
    /// `cell status` says why a process keeps failing (a model file gone, say).
    last_error: Option<String>,
    /// The child that exited last: its final Error event may arrive after its exit.
    exited_pid: Option<u32>,
    kill_sent: bool,
}

impl SupervisedProcess {
    pub fn new(spec: ProcessSpec, timings: &SupervisionTimings) -> Self {
        Self {
            spec,
            child: None,
            state: ProcessRunState::Starting,
            restarts: 0,
            backoff: Backoff::new(timings.backoff_initial, timings.backoff_max, timings.stable_after),
            started_at: None,
            restart_at: None,
            last_heartbeat: None,
            last_health: None,
            detail: String::new(),
            last_error: None,
            exited_pid: None,
            kill_sent: false,
        }
    }

    pub fn name(&self) -> &str {
        &self.spec.name
    }

    pub fn pid(&self) -> Option<u32> {
        self.child.as_ref().map(ChildProcess::pid)
    }

    pub fn state(&self) -> ProcessRunState {
        self.state
    }

    pub fn restarts(&self) -> u32 {
        self.restarts
    }

    /// Advances this process's state machine: reap, detect hangs, (re)start.
    pub fn poll(&mut self, now: Instant, timings: &SupervisionTimings) -> Option<SupervisionEvent> {
        if matches!(self.state, ProcessRunState::Stopped | ProcessRunState::Disabled) {
            return None;
        }
        if let Some(child) = self.child.as_mut() {
            if let Some(reason) = child.try_exit() {
                let pid = child.pid();
                self.child = None;
                let ran_for = self.started_at.map_or(Duration::ZERO, |t| now - t);
                let restart_in = self.backoff.on_exit(ran_for);
                self.restarts += 1;
                self.state = ProcessRunState::Restarting;
                self.restart_at = Some(now + restart_in);
                self.exited_pid = Some(pid);
                self.detail = match self.last_error.take() {
                    Some(error) => format!("{error} (last exit: {reason})"),
                    None => format!("last exit: {reason}"),
                };
                return Some(SupervisionEvent::Exited { name: self.spec.name.clone(), pid, reason, restart_in });
            }
            // A process that never sent a heartbeat gets the startup allowance.
            let (since, limit) = match self.last_heartbeat {
                Some(t) => (t, timings.heartbeat_timeout),
                None => (self.started_at.unwrap_or(now), timings.startup_timeout),
            };
            let silent_for = now.saturating_duration_since(since);
            if silent_for > limit && !self.kill_sent {
                // SIGKILL also ends a SIGSTOPped process; the exit is reaped next poll.
                child.signal(libc::SIGKILL);
                self.kill_sent = true;
                return Some(SupervisionEvent::Hung { name: self.spec.name.clone(), pid: child.pid(), silent_for });
            }
            return None;
        }
        if self.restart_at.is_none_or(|t| t <= now) {
            return Some(self.start(now));
        }
        None
    }

    fn start(&mut self, now: Instant) -> SupervisionEvent {
        self.last_heartbeat = None;
        self.last_health = None;
        self.last_error = None;
        self.kill_sent = false;
        match ChildProcess::spawn(&self.spec) {
            Ok(child) => {
                let pid = child.pid();
                self.child = Some(child);
                self.started_at = Some(now);
                self.restart_at = None;
                self.state = ProcessRunState::Starting;
                SupervisionEvent::Started { name: self.spec.name.clone(), pid }
            }
            Err(e) => {
                let restart_in = self.backoff.on_exit(Duration::ZERO);
                self.restart_at = Some(now + restart_in);
                self.state = ProcessRunState::Restarting;
                self.detail = format!("spawn {}: {e}", self.spec.program.display());
                SupervisionEvent::SpawnFailed { name: self.spec.name.clone(), error: self.detail.clone(), restart_in }
            }
        }
    }

    /// Takes a health message if it is from this process's current child (a
    /// message from a previous, killed instance must not keep a hung one alive).
    pub fn on_health(&mut self, message: &HealthMessage, now: Instant) -> bool {
        if self.pid() != Some(message.pid) {
            // The last words of the child that just exited still say why.
            if self.exited_pid == Some(message.pid) && message.event() == Some(HealthEvent::Error) && !self.detail.starts_with(message.detail.as_str()) {
                self.detail = format!("{} ({})", message.detail.as_str(), self.detail);
            }
            return false;
        }
        self.last_heartbeat = Some(now);
        self.state = ProcessRunState::Running;
        if matches!(message.event(), Some(HealthEvent::Warning | HealthEvent::Error)) {
            self.detail = message.detail.as_str().to_owned();
        }
        if message.event() == Some(HealthEvent::Error) {
            self.last_error = Some(message.detail.as_str().to_owned());
        }
        self.last_health = Some(*message);
        true
    }

    pub fn spec(&self) -> &ProcessSpec {
        &self.spec
    }

    /// Sends SIGTERM; [`Self::poll`] restarts it once it has exited (a reload).
    pub fn request_restart(&mut self) -> bool {
        match &self.child {
            Some(child) if self.state != ProcessRunState::Stopped => {
                child.signal(libc::SIGTERM);
                true
            }
            _ => false,
        }
    }

    /// Sends SIGTERM; [`Self::poll`] is no longer restarting it.
    pub fn request_stop(&mut self) {
        self.state = ProcessRunState::Stopped;
        if let Some(child) = &self.child {
            child.signal(libc::SIGTERM);
        }
    }

    /// Reaps the child if it has exited; true when no child is left.
    pub fn reap(&mut self) -> bool {
        if let Some(child) = self.child.as_mut() {
            if child.try_exit().is_some() {
                self.child = None;
            }
        }
        self.child.is_none()
    }

    pub fn kill(&mut self) {
        if let Some(child) = &self.child {
            child.signal(libc::SIGKILL);
        }
    }

    pub fn status(&self, now: Instant) -> ProcessStatus {
        let mut s = ProcessStatus::new(&self.spec.name, self.state);
        s.pid = self.pid().unwrap_or(0);
        s.restarts = self.restarts;
        s.last_heartbeat_ms = self
            .last_heartbeat
            .map_or(u64::MAX, |t| now.saturating_duration_since(t).as_millis() as u64);
        if let Some(h) = &self.last_health {
            s.published = h.published;
            s.received = h.received;
            s.rejected = h.rejected;
            s.sequence_gaps = h.sequence_gaps;
            s.skipped = h.skipped;
        }
        s.detail = FixedString::new(&self.detail);
        s
    }
}
