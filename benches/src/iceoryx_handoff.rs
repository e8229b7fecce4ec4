//! Frame hand-off through iceoryx2, the way the cell's camera and consumers do it:
//! the publisher loans a sample in shared memory, writes header and payload in place,
//! stamps, sends and notifies; the subscriber sleeps on the event listener, receives
//! and validates. Latency = subscriber holds the validated [`FrameView`] minus the
//! stamp taken just before `send()`. Both sides use the cell's own ports
//! (`cell_ipc::CellNode`), so service, QoS, alignment and validation are the cell's.

use std::mem::MaybeUninit;
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Result};
use cell_contract::clock::monotonic_ns;
use cell_contract::{FrameLayout, ServiceQos};
use cell_ipc::iceoryx2::prelude::{ipc, CallbackProgression, WaitSetBuilder};
use cell_ipc::iceoryx2::waitset::WaitSetRunResult;
use cell_ipc::{check_shared_memory, drain_frames, CellNode, SHM_DIR};

use crate::frame_content::{fill_payload, frame_header, payload_matches};
use crate::pacing::Pacer;
use crate::protocol::ChildReport;

/// One subscriber (the child), the contract's frame QoS with a buffer of 2.
pub const QOS: ServiceQos = ServiceQos::frame(1, 2);

/// Shared memory the publisher will map for `payload_bytes` frames, with a margin
/// for iceoryx2's management data.
pub fn shared_memory_needed(payload_bytes: usize) -> u64 {
    (QOS.shared_memory_bytes(payload_bytes) as u64) * 5 / 4 + (16 << 20)
}

/// Publisher-side cost of each message, in nanoseconds (parallel vectors).
#[derive(Debug, Clone, Default)]
pub struct PublisherTimings {
    pub sequences: Vec<u64>,
    pub send_ns: Vec<u64>,
    pub notify_ns: Vec<u64>,
}

impl PublisherTimings {
    fn measured(&self, values: &[u64], warmup: u64) -> Vec<u64> {
        self.sequences
            .iter()
            .zip(values)
            .filter(|(s, _)| **s >= warmup)
            .map(|(_, v)| *v)
            .collect()
    }

    pub fn send_after_warmup(&self, warmup: u64) -> Vec<u64> {
        self.measured(&self.send_ns, warmup)
    }

    pub fn notify_after_warmup(&self, warmup: u64) -> Vec<u64> {
        self.measured(&self.notify_ns, warmup)
    }
}

/// Fails with an actionable message when /dev/shm cannot hold the publisher's
/// samples (iceoryx2 itself would die with a bus error or an opaque failure).
pub fn check_shared_memory_for(layout: &FrameLayout) -> Result<()> {
    let len = layout.payload_len();
    check_shared_memory(
        Path::new(SHM_DIR),
        shared_memory_needed(len),
        &format!("frame_handoff: iceoryx2 frame service for {len}-byte frames"),
    )?;
    Ok(())
}

/// The publisher side, created before the child starts so the child finds the service.
pub struct IceoryxPublisher {
    _node: CellNode,
    publisher: cell_ipc::FramePublisher,
    notifier: cell_ipc::ControlNotifier,
    layout: FrameLayout,
}

impl IceoryxPublisher {
    pub fn create(cell: &str, layout: FrameLayout) -> Result<Self> {
        check_shared_memory_for(&layout)?;
        let node = CellNode::create(cell, "handoff_pub")?;
        let publisher = node.frame_publisher(&QOS, layout.payload_len())?;
        let notifier = node.notifier(&node.names().camera_frame())?;
        Ok(Self {
            _node: node,
            publisher,
            notifier,
            layout,
        })
    }

    /// Publishes sequences `0..count`, one per pacer slot. Returns how long
    /// `send()` and `notify()` took on the publisher for each message.
    pub fn publish(&self, count: u64, pacer: &mut Pacer<'_>) -> Result<PublisherTimings> {
        let len = self.layout.payload_len();
        let mut timings = PublisherTimings::default();
        for sequence in 0..count {
            pacer.wait()?;
            let mut sample = self
                .publisher
                .loan_slice_uninit(len)
                .map_err(|e| anyhow!("loaning a {len}-byte frame: {e:?}"))?;
            {
                let payload: &mut [MaybeUninit<u8>] = sample.payload_mut();
                // SAFETY: MaybeUninit<u8> has u8's layout; iceoryx2 payload memory is
                // mapped shared memory whose pages are always initialised (zero or a
                // previous frame), and fill_payload overwrites every byte anyway.
                let payload: &mut [u8] =
                    unsafe { &mut *(payload as *mut [MaybeUninit<u8>] as *mut [u8]) };
                fill_payload(&self.layout, payload, sequence);
            }
            // SAFETY: every payload byte was written above.
            let mut sample = unsafe { sample.assume_init() };
            *sample.user_header_mut() = frame_header(self.layout, sequence);
            let stamp = monotonic_ns();
            sample.user_header_mut().header.stamp_monotonic_ns = stamp;
            let delivered = sample
                .send()
                .map_err(|e| anyhow!("sending frame {sequence}: {e:?}"))?;
            let sent = monotonic_ns();
            self.notifier
                .notify()
                .map_err(|e| anyhow!("notifying frame {sequence}: {e:?}"))?;
            let notified = monotonic_ns();
            if delivered == 0 {
                bail!("frame {sequence} reached no subscriber (did the child exit?)");
            }
            timings.sequences.push(sequence);
            timings.send_ns.push(sent - stamp);
            timings.notify_ns.push(notified - sent);
        }
        Ok(timings)
    }
}

/// The subscriber side (in the child), waiting like the cell's inference process: a
/// WaitSet (epoll) on the frame listener, then `try_wait` and `drain_frames`.
/// `ready` is called once the ports exist.
pub fn subscribe(
    cell: &str,
    layout: FrameLayout,
    count: u64,
    idle_timeout: Duration,
    ready: impl FnOnce(),
) -> Result<ChildReport> {
    let node = CellNode::create(cell, "handoff_sub")?;
    let subscriber = node.frame_subscriber(&QOS)?;
    let listener = node.listener(&node.names().camera_frame())?;
    let waitset = WaitSetBuilder::new()
        .create::<ipc::Service>()
        .map_err(|e| anyhow!("creating the waitset: {e:?}"))?;
    let frame_event = waitset
        .attach_notification(&listener)
        .map_err(|e| anyhow!("attaching the frame listener: {e:?}"))?;
    ready();

    let mut report = ChildReport::started("iceoryx2", count);
    let mut failure = None;
    while (report.sequences.len() as u64 + report.rejected) < count {
        let mut drained = 0;
        let started = Instant::now();
        let run = waitset.wait_and_process_once_with_timeout(
            |id| {
                if !id.has_event_from(&frame_event) {
                    return CallbackProgression::Continue;
                }
                let woken_at = monotonic_ns();
                // Consume the notifications first, as the inference process does.
                let _ = listener.try_wait(|_| {});
                let result = drain_into(&subscriber, &mut report, layout, woken_at);
                match result {
                    Ok(n) => drained += n,
                    Err(e) => failure = Some(e),
                }
                CallbackProgression::Continue
            },
            idle_timeout,
        );
        if let Some(e) = failure.take() {
            return Err(e.into());
        }
        match run {
            // Woken without a frame: the idle timeout passed (an event whose frame an
            // earlier wake-up already drained returns at once and is not a timeout).
            Ok(WaitSetRunResult::AllEventsHandled)
                if drained == 0 && started.elapsed() >= idle_timeout =>
            {
                report.stop_reason = format!("no frame for {idle_timeout:?}");
                break;
            }
            Ok(WaitSetRunResult::AllEventsHandled) => {}
            Ok(other) => {
                report.stop_reason = format!("waitset stopped: {other:?}");
                break;
            }
            Err(e) => {
                report.stop_reason = format!("waitset wait failed: {e:?}");
                break;
            }
        }
    }
    Ok(report)
}

/// Drains every pending frame into `report`; `woken_at` is when the subscriber
/// started looking (the wake-up, or the poll that found the frame).
fn drain_into(
    subscriber: &cell_ipc::FrameSubscriber,
    report: &mut ChildReport,
    layout: FrameLayout,
    woken_at: u64,
) -> Result<usize, cell_ipc::IpcError> {
    let mut rejected = 0;
    let mut first_rejection = None;
    let drained = drain_frames(
        subscriber,
        |view| {
            let now = monotonic_ns();
            report.latencies_ns.push(view.header.header.age_ns(now));
            report.woken_ns.push(view.header.header.age_ns(woken_at));
            report.sequences.push(view.header.header.sequence);
            if view.header.layout() != layout || !payload_matches(view) {
                report.content_mismatches += 1;
            }
        },
        |e| {
            rejected += 1;
            first_rejection.get_or_insert_with(|| e.to_string());
        },
    );
    report.rejected += rejected;
    if report.first_rejection.is_none() {
        report.first_rejection = first_rejection;
    }
    drained
}

/// The subscriber side busy-polling `receive()`: no event, no sleep. It spends a
/// core, as a real-time loop does, and measures the transport without the
/// scheduler's wake-up latency.
pub fn subscribe_polling(
    cell: &str,
    layout: FrameLayout,
    count: u64,
    idle_timeout: Duration,
    ready: impl FnOnce(),
) -> Result<ChildReport> {
    let node = CellNode::create(cell, "handoff_poll")?;
    let subscriber = node.frame_subscriber(&QOS)?;
    ready();
    let mut report = ChildReport::started("iceoryx2-poll", count);
    let mut last_frame = Instant::now();
    while (report.sequences.len() as u64 + report.rejected) < count {
        let polled_at = monotonic_ns();
        if drain_into(&subscriber, &mut report, layout, polled_at)? > 0 {
            last_frame = Instant::now();
        } else if last_frame.elapsed() >= idle_timeout {
            report.stop_reason = format!("no frame for {idle_timeout:?}");
            break;
        } else {
            std::hint::spin_loop();
        }
    }
    Ok(report)
}
