//! How the parent (publisher) and the re-executed child (subscriber) talk besides the
//! measured transport: command-line arguments down, two stdout lines up (ready, then
//! one JSON report). Other stdout lines are ignored.

use std::path::PathBuf;

use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};

use crate::Transport;

/// Name of the hidden subcommand that runs the subscriber side.
pub const CHILD_SUBCOMMAND: &str = "handoff-child";
pub const READY_LINE: &str = "FRAME_HANDOFF_READY";
pub const REPORT_PREFIX: &str = "FRAME_HANDOFF_REPORT ";

/// Arguments of the subscriber child.
#[derive(Debug, Clone, clap::Args)]
pub struct ChildArgs {
    #[arg(long, value_enum)]
    pub transport: Transport,
    /// Frame width and height: the child checks frames against this layout.
    #[arg(long)]
    pub width: u32,
    #[arg(long)]
    pub height: u32,
    /// Messages to receive (warm-up included) before reporting.
    #[arg(long)]
    pub count: u64,
    /// iceoryx2: the cell whose `<cell>/camera/frame` service to subscribe to.
    #[arg(long)]
    pub cell: Option<String>,
    /// Unix domain socket path to connect to.
    #[arg(long)]
    pub socket: Option<PathBuf>,
    /// Give up when nothing arrives for this long.
    #[arg(long, default_value_t = 5000)]
    pub idle_timeout_ms: u64,
}

impl ChildArgs {
    pub fn to_args(&self) -> Vec<String> {
        let mut args = vec![
            CHILD_SUBCOMMAND.to_owned(),
            "--transport".into(),
            self.transport.name().into(),
            "--width".into(),
            self.width.to_string(),
            "--height".into(),
            self.height.to_string(),
            "--count".into(),
            self.count.to_string(),
            "--idle-timeout-ms".into(),
            self.idle_timeout_ms.to_string(),
        ];
        if let Some(cell) = &self.cell {
            args.extend(["--cell".into(), cell.clone()]);
        }
        if let Some(socket) = &self.socket {
            args.extend(["--socket".into(), socket.display().to_string()]);
        }
        args
    }
}

/// What the child received. One entry per validated frame, in arrival order.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ChildReport {
    pub transport: String,
    pub expected: u64,
    pub sequences: Vec<u64>,
    /// Hand-off latency of each entry of `sequences`, in nanoseconds.
    pub latencies_ns: Vec<u64>,
    /// Part of it until the child was woken: iceoryx2, the WaitSet ran the frame-event callback;
    /// uds, the header (the first bytes) had been read.
    pub woken_ns: Vec<u64>,
    /// Frames that failed `FrameView::new` (never counted in `sequences`).
    pub rejected: u64,
    pub first_rejection: Option<String>,
    /// Validated frames whose payload did not carry their sequence's pattern.
    pub content_mismatches: u64,
    /// Why the child stopped receiving: "complete", or what went wrong.
    pub stop_reason: String,
}

impl ChildReport {
    /// An empty report for `expected` messages over `transport`.
    pub fn started(transport: &str, expected: u64) -> Self {
        Self { transport: transport.into(), expected, stop_reason: "complete".into(), ..Default::default() }
    }

    /// Every message arrived exactly once, in order, validated, with the right content.
    pub fn check(&self) -> Result<()> {
        if self.rejected > 0 {
            bail!(
                "{}: {} frames failed validation (first: {})",
                self.transport,
                self.rejected,
                self.first_rejection.as_deref().unwrap_or("?")
            );
        }
        if self.content_mismatches > 0 {
            bail!(
                "{}: {} frames carried the wrong payload",
                self.transport,
                self.content_mismatches
            );
        }
        if self.latencies_ns.len() != self.sequences.len()
            || self.woken_ns.len() != self.sequences.len()
        {
            bail!(
                "{}: report has {} latencies and {} wake-up times for {} frames",
                self.transport,
                self.latencies_ns.len(),
                self.woken_ns.len(),
                self.sequences.len()
            );
        }
        let in_order = self.sequences.iter().copied().eq(0..self.expected);
        if !in_order {
            let missing = (0..self.expected)
                .filter(|s| !self.sequences.contains(s))
                .count();
            bail!(
                "{}: received {} of {} frames ({missing} missing, stop reason: {})",
                self.transport,
                self.sequences.len(),
                self.expected,
                self.stop_reason
            );
        }
        Ok(())
    }

    /// Latencies of the frames with sequence >= `warmup`.
    pub fn measured_latencies_ns(&self, warmup: u64) -> Vec<u64> {
        after_warmup(&self.sequences, &self.latencies_ns, warmup)
    }

    /// Wake-up times of the frames with sequence >= `warmup`.
    pub fn measured_woken_ns(&self, warmup: u64) -> Vec<u64> {
        after_warmup(&self.sequences, &self.woken_ns, warmup)
    }

    pub fn to_line(&self) -> String {
        format!(
            "{REPORT_PREFIX}{}",
            serde_json::to_string(self).expect("report serialises")
        )
    }
}

fn after_warmup(sequences: &[u64], values: &[u64], warmup: u64) -> Vec<u64> {
    sequences
        .iter()
        .zip(values)
        .filter(|(s, _)| **s >= warmup)
        .map(|(_, v)| *v)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(sequences: Vec<u64>) -> ChildReport {
        ChildReport {
            transport: "uds".into(),
            expected: 3,
            latencies_ns: sequences.iter().map(|s| 100 + s).collect(),
            woken_ns: sequences.iter().map(|s| 50 + s).collect(),
            sequences,
            stop_reason: "complete".into(),
            ..Default::default()
        }
    }

    #[test]
    fn complete_report_passes_and_drops_warmup() {
        let r = report(vec![0, 1, 2]);
        r.check().unwrap();
        assert_eq!(r.measured_latencies_ns(1), vec![101, 102]);
        assert_eq!(r.measured_woken_ns(2), vec![52]);
    }

    #[test]
    fn gaps_duplicates_and_rejections_fail() {
        assert!(report(vec![0, 2]).check().is_err());
        assert!(report(vec![0, 1, 1]).check().is_err());
        let mut r = report(vec![0, 1, 2]);
        r.rejected = 1;
        assert!(r.check().is_err());
    }
}
