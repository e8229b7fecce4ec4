//! The one-line-per-second view `cell up` prints: frame rates from the
//! difference of the processes' cumulative counters between two status ticks.

use std::collections::HashMap;
use std::io::Write;
use std::time::{Duration, Instant};

use cell_contract::{ProcessRunState, SupervisorStatus};

pub struct LiveView {
    last_print: Instant,
    last_counts: HashMap<String, (u64, u64)>,
}

impl LiveView {
    pub fn new() -> Self {
        Self { last_print: Instant::now(), last_counts: HashMap::new() }
    }

    pub fn update(&mut self, status: &SupervisorStatus, now: Instant) {
        let dt = now.duration_since(self.last_print);
        if dt < Duration::from_secs(1) {
            return;
        }
        self.last_print = now;
        let mut line = format!("[{:>7.1}s]", status.uptime_ms as f64 / 1000.0);
        for p in status.as_slice() {
            let name = p.name.as_str().to_owned();
            let (pub0, recv0) = self.last_counts.get(&name).copied().unwrap_or((p.published, p.received));
            let rate = |now: u64, before: u64| now.saturating_sub(before) as f64 / dt.as_secs_f64();
            let state = ProcessRunState::from_raw(p.state).map_or("?", ProcessRunState::name);
            line.push_str(&format!(" | {name} {state} pid {}", p.pid));
            if p.published > 0 {
                line.push_str(&format!(" out {:.1}/s", rate(p.published, pub0)));
            }
            if p.received > 0 {
                line.push_str(&format!(" in {:.1}/s gaps {} rejected {}", rate(p.received, recv0), p.sequence_gaps, p.rejected));
                if p.skipped > 0 {
                    line.push_str(&format!(" skipped {}", p.skipped));
                }
            }
            if p.restarts > 0 {
                line.push_str(&format!(" restarts {}", p.restarts));
            }
            self.last_counts.insert(name, (p.published, p.received));
        }
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "{line}");
        let _ = out.flush();
    }
}
