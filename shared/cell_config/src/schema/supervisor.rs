use std::time::Duration;

use serde::{Deserialize, Serialize};

/// `[supervisor]`: timing of the process supervisor, all in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupervisorConfig {
    /// Main loop period, 5..=1000.
    pub tick_ms: u64,
    /// How often each process reports on `health`, 10..=5000.
    pub heartbeat_period_ms: u64,
    /// A process silent this long is considered hung; >= 3 * heartbeat_period_ms, <= 60000.
    pub heartbeat_timeout_ms: u64,
    /// First restart delay, 10..=60000; doubles on each consecutive failure.
    pub restart_backoff_initial_ms: u64,
    /// Cap of the restart delay, >= initial, <= 600000.
    pub restart_backoff_max_ms: u64,
    /// A process that ran this long resets its backoff, 100..=3600000.
    pub stable_after_ms: u64,
    /// Time between SIGTERM and SIGKILL at shutdown, 100..=60000.
    pub shutdown_grace_ms: u64,
}

impl SupervisorConfig {
    pub fn tick(&self) -> Duration {
        Duration::from_millis(self.tick_ms)
    }
    pub fn heartbeat_period(&self) -> Duration {
        Duration::from_millis(self.heartbeat_period_ms)
    }
    pub fn heartbeat_timeout(&self) -> Duration {
        Duration::from_millis(self.heartbeat_timeout_ms)
    }
    pub fn restart_backoff_initial(&self) -> Duration {
        Duration::from_millis(self.restart_backoff_initial_ms)
    }
    pub fn restart_backoff_max(&self) -> Duration {
        Duration::from_millis(self.restart_backoff_max_ms)
    }
    pub fn stable_after(&self) -> Duration {
        Duration::from_millis(self.stable_after_ms)
    }
    pub fn shutdown_grace(&self) -> Duration {
        Duration::from_millis(self.shutdown_grace_ms)
    }
}
