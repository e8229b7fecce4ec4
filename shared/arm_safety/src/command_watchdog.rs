//! Detecting a commander (planner, supervisor) that went silent.
//!
//! During a motion the torque loop expects a steady stream of commands or heartbeats;
//! if they stop, the commander may have crashed with the arm moving, and the loop must
//! stop on its own. Times are CLOCK_MONOTONIC nanoseconds passed in by the caller, so
//! the watchdog itself never reads a clock (no syscall) and is trivially testable.

/// Tracks the time of the last command and whether it is older than a timeout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CommandWatchdog {
    timeout_ns: u64,
    last_feed_ns: Option<u64>,
}

impl CommandWatchdog {
    /// A watchdog that expires after more than `timeout_ns` without a feed. It starts
    /// never fed.
    pub const fn new(timeout_ns: u64) -> Self {
        Self { timeout_ns, last_feed_ns: None }
    }

    /// Records a command received at `now_ns`. A feed older than the last one (from
    /// out-of-order delivery) is ignored: the watchdog never moves backwards.
    pub fn feed(&mut self, now_ns: u64) {
        self.last_feed_ns = Some(match self.last_feed_ns {
            Some(last) => last.max(now_ns),
            None => now_ns,
        });
    }

    /// Forgets the last feed, e.g. when a motion ends and silence becomes normal.
    pub fn forget(&mut self) {
        self.last_feed_ns = None;
    }

    /// Whether the watchdog was fed and has since been silent for more than the timeout.
    /// Never fed is not expired: use this where commands are optional (idle).
    pub fn is_expired(&self, now_ns: u64) -> bool {
        self.silent_for_ns(now_ns).is_some_and(|silent| silent > self.timeout_ns)
    }

    /// Like [`Self::is_expired`], but never fed also counts as expired: use this where
    /// a command stream is required (during a motion).
    pub fn expired_or_never_fed(&self, now_ns: u64) -> bool {
        self.silent_for_ns(now_ns).is_none_or(|silent| silent > self.timeout_ns)
    }

    /// Nanoseconds since the last feed (0 if `now_ns` is before it), `None` if never fed.
    pub fn silent_for_ns(&self, now_ns: u64) -> Option<u64> {
        self.last_feed_ns.map(|last| now_ns.saturating_sub(last))
    }

    /// The configured timeout, ns.
    pub const fn timeout_ns(&self) -> u64 {
        self.timeout_ns
    }

    /// When the watchdog was last fed, ns, if ever.
    pub const fn last_feed_ns(&self) -> Option<u64> {
        self.last_feed_ns
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expires_strictly_after_the_timeout() {
        let mut w = CommandWatchdog::new(100);
        w.feed(1_000);
        assert!(!w.is_expired(1_100));
        assert!(w.is_expired(1_101));
        assert_eq!(w.silent_for_ns(1_150), Some(150));
        w.feed(1_150);
        assert!(!w.is_expired(1_200));
    }

    #[test]
    fn never_fed_depends_on_the_question() {
        let mut w = CommandWatchdog::new(100);
        assert!(!w.is_expired(u64::MAX));
        assert!(w.expired_or_never_fed(0));
        assert_eq!(w.silent_for_ns(5), None);
        w.feed(0);
        assert!(!w.expired_or_never_fed(100));
        assert!(w.expired_or_never_fed(101));
        w.forget();
        assert!(!w.is_expired(1_000) && w.expired_or_never_fed(1_000));
    }

    #[test]
    fn clock_edge_cases_do_not_panic_or_go_backwards() {
        let mut w = CommandWatchdog::new(0);
        w.feed(u64::MAX);
        assert_eq!(w.silent_for_ns(0), Some(0));
        assert!(!w.is_expired(u64::MAX));
        w.feed(10); // older feed: ignored
        assert_eq!(w.last_feed_ns(), Some(u64::MAX));
        let mut w = CommandWatchdog::new(u64::MAX);
        w.feed(0);
        assert!(!w.is_expired(u64::MAX));
        assert_eq!(w.timeout_ns(), u64::MAX);
    }
}
