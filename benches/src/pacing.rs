//! Paces the publisher (one message per period, so the measurement sees hand-off
//! latency, not queueing) and stops on SIGINT/SIGTERM: once a process has an
//! iceoryx2 node, iceoryx2's signal handler owns those signals and `Node::wait`
//! is how they are observed.

use std::time::{Duration, Instant};

use anyhow::{anyhow, Result};
use cell_ipc::CellNode;

pub struct Pacer<'a> {
    node: &'a CellNode,
    period: Duration,
    next: Instant,
}

impl<'a> Pacer<'a> {
    /// The first [`Pacer::wait`] returns after one period.
    pub fn new(node: &'a CellNode, period: Duration) -> Self {
        Self {
            node,
            period,
            next: Instant::now() + period,
        }
    }

    /// Sleeps until the next slot; a late caller is not made to catch up with a burst.
    pub fn wait(&mut self) -> Result<()> {
        let left = self.next.saturating_duration_since(Instant::now());
        self.node
            .node()
            .wait(left)
            .map_err(|e| anyhow!("interrupted ({e:?})"))?;
        let after = Instant::now();
        self.next += self.period;
        if self.next < after {
            self.next = after + self.period;
        }
        Ok(())
    }
}
