//! One measurement: a payload size over one transport, publisher in this process,
//! subscriber in a re-executed child.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use cell_ipc::CellNode;

use crate::child_process::ChildProcess;
use crate::iceoryx_handoff::IceoryxPublisher;
use crate::pacing::Pacer;
use crate::protocol::{ChildArgs, ChildReport};
use crate::uds_handoff::UdsPublisher;
use crate::{SizeCase, Summary, Transport};

/// How long the child may take to start and open its ports.
const START_TIMEOUT: Duration = Duration::from_secs(30);
/// How long the child may take to exit after reporting.
const EXIT_TIMEOUT: Duration = Duration::from_secs(10);

#[derive(Debug, Clone)]
pub struct HandoffConfig {
    /// The `frame_handoff` binary (re-executed as the subscriber child).
    pub child_exe: PathBuf,
    /// Measured messages per case.
    pub messages: u64,
    /// Messages sent first and left out of the statistics.
    pub warmup: u64,
    /// Time between two messages.
    pub period: Duration,
}

impl HandoffConfig {
    pub fn total_messages(&self) -> u64 {
        self.warmup + self.messages
    }

    fn child_idle_timeout(&self) -> Duration {
        (self.period * 50).max(Duration::from_secs(5))
    }
}

#[derive(Debug, Clone)]
pub struct CaseResult {
    pub case: SizeCase,
    pub transport: Transport,
    pub report: ChildReport,
    pub summary: Summary,
    /// The part until the child was woken (see [`ChildReport::woken_ns`]).
    pub woken: Summary,
    /// iceoryx2 only: what `send()` and `notify()` cost the publisher.
    pub publisher_side: Option<PublisherSide>,
}

#[derive(Debug, Clone, Copy)]
pub struct PublisherSide {
    pub send: Option<Summary>,
    pub notify: Option<Summary>,
}

static RUN_COUNTER: AtomicUsize = AtomicUsize::new(0);

/// State shared by the cases of one run: unique names and the node whose
/// `wait` paces the publisher and notices SIGINT/SIGTERM.
pub struct RunContext {
    node: CellNode,
    base: String,
    cases: AtomicUsize,
}

impl RunContext {
    pub fn new() -> Result<Self> {
        let run = RUN_COUNTER.fetch_add(1, Ordering::Relaxed);
        let base = format!("bench{}n{run}", std::process::id());
        let node = CellNode::create(&base, "handoff_main")
            .context("creating the benchmark's iceoryx2 node")?;
        Ok(Self {
            node,
            base,
            cases: AtomicUsize::new(0),
        })
    }

    /// A cell name no other case, run or process uses: `bench<pid>n<run>c<case>`.
    fn unique_cell(&self) -> String {
        format!(
            "{}c{}",
            self.base,
            self.cases.fetch_add(1, Ordering::Relaxed)
        )
    }
}

pub fn run_case(
    ctx: &RunContext,
    config: &HandoffConfig,
    case: &SizeCase,
    transport: Transport,
) -> Result<CaseResult> {
    if config.messages == 0 {
        bail!("at least one measured message is needed");
    }
    let total = config.total_messages();
    let cell = ctx.unique_cell();
    let idle = config.child_idle_timeout();
    let mut args = ChildArgs {
        transport,
        width: case.layout.width,
        height: case.layout.height,
        count: total,
        cell: None,
        socket: None,
        idle_timeout_ms: idle.as_millis() as u64,
    };
    let report_timeout = idle + Duration::from_secs(10);
    let what = || {
        format!(
            "{} ({} bytes) over {transport}",
            case.label,
            case.payload_bytes()
        )
    };

    let mut publisher_side = None;
    let report = match transport {
        Transport::Iceoryx2 | Transport::Iceoryx2Poll => {
            let publisher = IceoryxPublisher::create(&cell, case.layout).with_context(what)?;
            args.cell = Some(cell.clone());
            let mut child = ChildProcess::spawn(&config.child_exe, &args.to_args())?;
            child.expect_ready(START_TIMEOUT).with_context(what)?;
            let mut pacer = Pacer::new(&ctx.node, config.period);
            let timings = publisher.publish(total, &mut pacer).with_context(what)?;
            let report = child.expect_report(report_timeout).with_context(what)?;
            child.finish(EXIT_TIMEOUT).with_context(what)?;
            publisher_side = Some(PublisherSide {
                send: Summary::from_ns(&timings.send_after_warmup(config.warmup)),
                notify: Summary::from_ns(&timings.notify_after_warmup(config.warmup)),
            });
            report
        }
        Transport::Uds => {
            let mut publisher = UdsPublisher::bind(&cell, case.layout).with_context(what)?;
            args.socket = Some(publisher.socket_path().to_owned());
            let mut child = ChildProcess::spawn(&config.child_exe, &args.to_args())?;
            let mut stream = publisher
                .accept(&mut child, START_TIMEOUT)
                .with_context(what)?;
            child.expect_ready(START_TIMEOUT).with_context(what)?;
            let mut pacer = Pacer::new(&ctx.node, config.period);
            publisher
                .publish(&mut stream, total, &mut pacer)
                .with_context(what)?;
            let report = child.expect_report(report_timeout).with_context(what)?;
            child.finish(EXIT_TIMEOUT).with_context(what)?;
            report
        }
    };
    report.check().with_context(what)?;
    let summary = Summary::from_ns(&report.measured_latencies_ns(config.warmup))
        .with_context(|| format!("{}: no measured messages", what()))?;
    let woken = Summary::from_ns(&report.measured_woken_ns(config.warmup))
        .with_context(|| format!("{}: no measured messages", what()))?;
    Ok(CaseResult {
        case: *case,
        transport,
        report,
        summary,
        woken,
        publisher_side,
    })
}
