//! Timing of the control loop over one-second windows, without allocation: a fixed
//! 1 µs histogram up to 2 ms (the FCI period is 1 ms, so everything that matters
//! fits) plus the exact maximum.

const BUCKETS: usize = 2048;
const WINDOW_NS: u64 = 1_000_000_000;

/// A histogram of nanosecond durations at 1 µs resolution.
pub struct LatencyHistogram {
    counts: [u32; BUCKETS],
    overflow: u32,
    total: u32,
    max_ns: u64,
}

impl Default for LatencyHistogram {
    fn default() -> Self {
        Self { counts: [0; BUCKETS], overflow: 0, total: 0, max_ns: 0 }
    }
}

impl LatencyHistogram {
    pub fn record(&mut self, ns: u64) {
        let bucket = (ns / 1000) as usize;
        match self.counts.get_mut(bucket) {
            Some(c) => *c += 1,
            None => self.overflow += 1,
        }
        self.total += 1;
        self.max_ns = self.max_ns.max(ns);
    }

    /// Upper edge of the bucket holding the `p`-quantile (0 < p <= 1), ns; values
    /// beyond the histogram report the maximum.
    pub fn quantile_ns(&self, p: f64) -> u64 {
        if self.total == 0 {
            return 0;
        }
        let rank = ((self.total as f64) * p).ceil().max(1.0) as u32;
        let mut seen = 0;
        for (bucket, count) in self.counts.iter().enumerate() {
            seen += count;
            if seen >= rank {
                return ((bucket as u64 + 1) * 1000).min(self.max_ns);
            }
        }
        self.max_ns
    }

    pub fn max_ns(&self) -> u64 {
        self.max_ns
    }

    pub fn count(&self) -> u32 {
        self.total
    }

    pub fn clear(&mut self) {
        self.counts = [0; BUCKETS];
        self.overflow = 0;
        self.total = 0;
        self.max_ns = 0;
    }
}

/// Statistics of the last complete window, as published in the arm state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WindowSummary {
    pub rate_hz: f64,
    pub lateness_p99_ns: u64,
    pub lateness_max_ns: u64,
    pub compute_p999_ns: u64,
    pub compute_max_ns: u64,
}

/// Collects per-tick lateness and compute time; every second of wall time it
/// summarises the window and starts a new one.
#[derive(Default)]
pub struct LoopStatistics {
    lateness: LatencyHistogram,
    compute: LatencyHistogram,
    window_start_ns: Option<u64>,
    last: WindowSummary,
}

impl LoopStatistics {
    /// Records one tick that woke at `now_ns`.
    pub fn record(&mut self, now_ns: u64, lateness_ns: u64, compute_ns: u64) {
        let start = *self.window_start_ns.get_or_insert(now_ns);
        if now_ns.saturating_sub(start) >= WINDOW_NS {
            let elapsed_s = (now_ns - start) as f64 * 1e-9;
            self.last = WindowSummary {
                rate_hz: f64::from(self.lateness.count()) / elapsed_s,
                lateness_p99_ns: self.lateness.quantile_ns(0.99),
                lateness_max_ns: self.lateness.max_ns(),
                compute_p999_ns: self.compute.quantile_ns(0.999),
                compute_max_ns: self.compute.max_ns(),
            };
            self.lateness.clear();
            self.compute.clear();
            self.window_start_ns = Some(now_ns);
        }
        self.lateness.record(lateness_ns);
        self.compute.record(compute_ns);
    }

    pub fn last_window(&self) -> WindowSummary {
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_a_known_distribution() {
        let mut h = LatencyHistogram::default();
        for us in 1..=1000u64 {
            h.record(us * 1000 - 500);
        }
        assert_eq!(h.quantile_ns(0.5), 500_000);
        assert_eq!(h.quantile_ns(0.99), 990_000);
        assert_eq!(h.max_ns(), 999_500);
    }

    #[test]
    fn overflow_reports_the_maximum() {
        let mut h = LatencyHistogram::default();
        h.record(10);
        h.record(50_000_000);
        assert_eq!(h.quantile_ns(1.0), 50_000_000);
        assert_eq!(h.quantile_ns(0.5), 1_000, "upper edge of the 1 µs bucket");
    }

    #[test]
    fn window_rate_counts_ticks_per_wall_second() {
        let mut s = LoopStatistics::default();
        for tick in 0..=2000u64 {
            s.record(tick * 1_000_000, 20_000, 5_000);
        }
        let w = s.last_window();
        assert!((w.rate_hz - 1000.0).abs() < 1.0, "{w:?}");
        assert_eq!(w.lateness_p99_ns, 20_000);
        assert_eq!(w.compute_max_ns, 5_000);
    }
}
