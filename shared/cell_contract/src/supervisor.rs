//! `<cell>/supervisor/status` (the process table, for `cell status`) and
//! `<cell>/supervisor/control` (an event service: `cell down`).

use iceoryx2::prelude::ZeroCopySend;

use crate::{FixedString, MessageHeader, ProcessName};

pub const MAX_SUPERVISED_PROCESSES: usize = 16;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ProcessRunState {
    Starting = 1,
    Running = 2,
    /// Exited or was killed; waiting out its restart backoff.
    Restarting = 3,
    Stopped = 4,
    Disabled = 5,
}

impl ProcessRunState {
    pub fn from_raw(raw: u32) -> Option<Self> {
        use ProcessRunState::*;
        [Starting, Running, Restarting, Stopped, Disabled].into_iter().find(|s| *s as u32 == raw)
    }

    pub fn name(self) -> &'static str {
        match self {
            ProcessRunState::Starting => "starting",
            ProcessRunState::Running => "running",
            ProcessRunState::Restarting => "restarting",
            ProcessRunState::Stopped => "stopped",
            ProcessRunState::Disabled => "disabled",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
pub struct ProcessStatus {
    pub name: ProcessName,
    pub pid: u32,
    /// A [`ProcessRunState`] value.
    pub state: u32,
    pub restarts: u32,
    _reserved: u32,
    /// Milliseconds since the last heartbeat; `u64::MAX` before the first.
    pub last_heartbeat_ms: u64,
    pub published: u64,
    pub received: u64,
    pub rejected: u64,
    pub sequence_gaps: u64,
    pub skipped: u64,
    /// Last warning or error the process reported.
    pub detail: FixedString<128>,
}

impl ProcessStatus {
    pub fn new(name: &str, state: ProcessRunState) -> Self {
        Self {
            name: ProcessName::new(name),
            state: state as u32,
            last_heartbeat_ms: u64::MAX,
            ..Self::default()
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct SupervisorStatus {
    pub header: MessageHeader,
    pub supervisor_pid: u32,
    pub process_count: u32,
    pub uptime_ms: u64,
    pub processes: [ProcessStatus; MAX_SUPERVISED_PROCESSES],
}

impl SupervisorStatus {
    pub fn as_slice(&self) -> &[ProcessStatus] {
        &self.processes[..(self.process_count as usize).min(MAX_SUPERVISED_PROCESSES)]
    }
}

/// Event ids on `<cell>/supervisor/control`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum SupervisorControl {
    Shutdown = 1,
    /// Re-read the cell description and restart the processes outside the torque
    /// loops with it (`cell reload`).
    Reload = 2,
}
