use std::time::Duration;

/// Restart delay that doubles on every crash and resets once a run lasted
/// `stable_after`, so a crash loop slows down but a rare crash restarts at once.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Backoff {
    initial: Duration,
    max: Duration,
    stable_after: Duration,
    next: Duration,
}

impl Backoff {
    pub fn new(initial: Duration, max: Duration, stable_after: Duration) -> Self {
        Self { initial, max: max.max(initial), stable_after, next: initial }
    }

    /// Delay before restarting a process that ran for `ran_for`.
    pub fn on_exit(&mut self, ran_for: Duration) -> Duration {
        if ran_for >= self.stable_after {
            self.next = self.initial;
        }
        let delay = self.next;
        self.next = (self.next * 2).min(self.max);
        delay
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: Duration = Duration::from_millis(1);

    #[test]
    fn doubles_up_to_max_then_resets_after_a_stable_run() {
        let mut b = Backoff::new(100 * MS, 500 * MS, 10_000 * MS);
        let delays: Vec<_> = (0..5).map(|_| b.on_exit(MS)).collect();
        assert_eq!(delays, [100 * MS, 200 * MS, 400 * MS, 500 * MS, 500 * MS]);
        assert_eq!(b.on_exit(10_000 * MS), 100 * MS);
        assert_eq!(b.on_exit(MS), 200 * MS);
    }
}
