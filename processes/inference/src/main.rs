//! The inference process. This stage is its frame intake: it sleeps on the frame
//! event, takes every frame zero-copy, validates it against the contract and
//! accounts for every missing sequence number, reporting all of it in its
//! heartbeats. The model stages (robot-aware crop, CeDiRNet-6DoF, LocNet,
//! candidates) plug in behind the intake.

use std::process::ExitCode;

use anyhow::Context;
use cell_contract::{HealthEvent, SequenceTracker};
use cell_ipc::iceoryx2::prelude::*;
use cell_ipc::{drain_frames, CellNode, HealthCounters, HealthReporter};
use cell_process::{systemd, ProcessArgs};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Consumes camera frames for the cell")]
struct Args {
    #[command(flatten)]
    process: ProcessArgs,
}

fn main() -> ExitCode {
    cell_process::run_main("inference", || run(Args::parse()).map_err(|e| format!("{e:#}")))
}

fn run(args: Args) -> anyhow::Result<()> {
    let (loaded, cell) = args.process.load().map_err(anyhow::Error::msg)?;
    let config = &loaded.config;
    let frame_qos = cell_process::frame_qos(config);
    let health_qos = cell_process::health_qos(config);
    let node = CellNode::create(&cell, "inference")?;
    let mut health = HealthReporter::new(node.health_publisher(&health_qos)?, "inference");
    let mut counters = HealthCounters::default();
    health.event(HealthEvent::Started, &counters, "")?;
    let subscriber = node.frame_subscriber(&frame_qos)?;
    let listener = node.listener(&node.names().camera_frame())?;

    let waitset = WaitSetBuilder::new().create::<ipc::Service>().context("creating the waitset")?;
    let frame_event = waitset.attach_notification(&listener)?;
    let heartbeat_tick = waitset.attach_interval(config.supervisor.heartbeat_period())?;
    systemd::ready();
    tracing::info!(cell, "inference waiting for frames");

    let mut tracker = SequenceTracker::default();
    let on_event = |id: WaitSetAttachmentId<ipc::Service>| {
        if id.has_event_from(&frame_event) {
            // Consume the notifications first: the WaitSet fires again while any are pending.
            let _ = listener.try_wait(|_| {});
            let drained = drain_frames(
                &subscriber,
                |frame| {
                    let missed = tracker.observe(frame.header.header.sequence);
                    if missed > 0 {
                        tracing::warn!(missed, sequence = frame.header.header.sequence, "frames missed");
                    }
                },
                |reason| {
                    counters.rejected += 1;
                    tracing::warn!(%reason, "frame rejected");
                },
            );
            if let Err(e) = drained {
                tracing::warn!("{e}");
            }
            counters.received = tracker.received;
            counters.sequence_gaps = tracker.gaps;
            counters.last_sequence = tracker.last().unwrap_or(0);
        }
        if id.has_event_from(&heartbeat_tick) {
            cell_process::heartbeat(&mut health, &counters);
        }
        CallbackProgression::Continue
    };
    let result = waitset.wait_and_process(on_event);
    systemd::stopping();
    tracing::info!(received = tracker.received, gaps = tracker.gaps, "inference stopping: {result:?}");
    Ok(())
}
