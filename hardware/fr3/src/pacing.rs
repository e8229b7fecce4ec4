//! The robot's 1 kHz clock, as the simulated FR3 keeps it: absolute wake-ups with
//! `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)` so lateness never accumulates, or
//! a virtual clock for fast deterministic tests.

/// How the simulated robot paces `read()`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pacing {
    /// Wall-clock periods on CLOCK_MONOTONIC, as the real robot sends states.
    RealTime,
    /// No sleeping: each `read()` is the next period of a virtual clock.
    FreeRunning,
}

/// One wake-up of the [`PeriodClock`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Wakeup {
    /// When this period was due (monotonic ns; virtual time when free-running).
    pub due_ns: u64,
    /// Wake-up time minus `due_ns`.
    pub lateness_ns: u64,
    /// Whole periods that passed unserved before this wake-up (the robot ran them
    /// on the previous command).
    pub missed_periods: u64,
}

pub struct PeriodClock {
    pacing: Pacing,
    period_ns: u64,
    /// None until the first wait: the robot starts its clock when control starts.
    next_due_ns: Option<u64>,
}

impl PeriodClock {
    /// The first period is due one period after the first `wait`.
    pub fn new(pacing: Pacing, period_ns: u64) -> Self {
        Self { pacing, period_ns, next_due_ns: None }
    }

    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Sleeps until the next period is due. A wake-up that overran whole periods
    /// skips them (counted in `missed_periods`) instead of bursting to catch up.
    pub fn wait(&mut self) -> Wakeup {
        let due = *self.next_due_ns.get_or_insert_with(|| match self.pacing {
            Pacing::RealTime => monotonic_ns() + self.period_ns,
            Pacing::FreeRunning => self.period_ns,
        });
        match self.pacing {
            Pacing::FreeRunning => {
                self.next_due_ns = Some(due + self.period_ns);
                Wakeup { due_ns: due, lateness_ns: 0, missed_periods: 0 }
            }
            Pacing::RealTime => {
                sleep_until(due);
                let now = monotonic_ns();
                let late = now.saturating_sub(due);
                let missed = late / self.period_ns;
                let served_due = due + missed * self.period_ns;
                self.next_due_ns = Some(served_due + self.period_ns);
                Wakeup { due_ns: served_due, lateness_ns: now - served_due, missed_periods: missed }
            }
        }
    }
}

pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid out-pointer; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

fn sleep_until(due_ns: u64) {
    let ts = libc::timespec { tv_sec: (due_ns / 1_000_000_000) as libc::time_t, tv_nsec: (due_ns % 1_000_000_000) as libc::c_long };
    // EINTR (a signal) just ends the sleep early; loop until due.
    loop {
        // SAFETY: `ts` is valid for the call; a null remainder is allowed with TIMER_ABSTIME.
        let rc = unsafe { libc::clock_nanosleep(libc::CLOCK_MONOTONIC, libc::TIMER_ABSTIME, &ts, std::ptr::null_mut()) };
        if rc != libc::EINTR {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_running_advances_one_period_per_wait() {
        let mut clock = PeriodClock::new(Pacing::FreeRunning, 1_000_000);
        let a = clock.wait();
        let b = clock.wait();
        assert_eq!(b.due_ns - a.due_ns, 1_000_000);
        assert_eq!(b.lateness_ns, 0);
    }

    #[test]
    fn real_time_skips_overrun_periods() {
        let mut clock = PeriodClock::new(Pacing::RealTime, 1_000_000);
        clock.wait();
        std::thread::sleep(std::time::Duration::from_millis(5));
        let w = clock.wait();
        assert!(w.missed_periods >= 3, "{w:?}");
        assert!(w.lateness_ns < 1_000_000 * 2, "served period is the latest one: {w:?}");
        let next = clock.wait();
        assert_eq!(next.due_ns - w.due_ns, 1_000_000);
    }
}
