/// Counts missing sequence numbers on one input. A publisher restart (sequence
/// going back to a lower value) is a new stream, not a gap.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SequenceTracker {
    last: Option<u64>,
    pub received: u64,
    pub gaps: u64,
    pub restarts: u64,
}

impl SequenceTracker {
    /// Records `sequence`; returns how many messages were missed before it.
    pub fn observe(&mut self, sequence: u64) -> u64 {
        self.received += 1;
        let missed = match self.last {
            Some(last) if sequence > last => sequence - last - 1,
            Some(_) => {
                self.restarts += 1;
                0
            }
            None => 0,
        };
        self.gaps += missed;
        self.last = Some(sequence);
        missed
    }

    pub fn last(&self) -> Option<u64> {
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_gaps_and_publisher_restarts() {
        let mut t = SequenceTracker::default();
        for s in [0, 1, 2, 5, 6] {
            t.observe(s);
        }
        assert_eq!((t.received, t.gaps, t.restarts), (5, 2, 0));
        assert_eq!(t.observe(0), 0, "restart from 0 is not a gap");
        assert_eq!(t.restarts, 1);
        assert_eq!(t.observe(3), 2);
        assert_eq!(t.last(), Some(3));
    }
}
