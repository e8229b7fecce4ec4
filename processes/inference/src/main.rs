//! The inference process: the grasp policy on the newest camera frame. It loads the
//! grasp source of `[inference]` (the models, checked against their cards, or the
//! model-free point-cloud heuristic), sleeps on the frame
//! event, takes the newest frame zero-copy, and publishes the dense fields on
//! `inference/fields` and the ranked world-frame candidates on
//! `inference/candidates` (`grasp_detection` does the work). Heartbeats come from
//! their own thread, so a slow model is not a hang, and a hung one is.

use std::process::ExitCode;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use cell_ipc::iceoryx2::prelude::*;
use cell_ipc::CellNode;
use cell_process::{systemd, ProcessArgs};
use clap::Parser;
use inference::{FrameStep, GraspSource, Heartbeat, Progress};

#[derive(Parser)]
#[command(about = "Runs the grasp model on the cell's camera frames")]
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
    let progress = Arc::new(Progress::default());
    let frame_timeout = Duration::from_millis(config.inference.frame_timeout_ms);
    let _heartbeat = Heartbeat::start(&cell, &cell_process::health_qos(config), config.supervisor.heartbeat_period(), frame_timeout, progress.clone())?;

    progress.begin();
    // The status line is short: the root cause (the file, the key) goes first.
    let source = GraspSource::load(&loaded).inspect_err(|e| progress.fail(e.root_cause().to_string()))?;
    progress.end();
    tracing::info!(policy = config.inference.policy.name(), "grasp source loaded");
    let node = CellNode::create(&cell, "inference")?;
    let subscriber = node.frame_subscriber(&cell_process::frame_qos(config))?;
    let listener = node.listener(&node.names().camera_frame())?;
    let fields = FrameStep::fields_len(&source).map(|len| node.fields_publisher(len)).transpose()?;
    let mut step = FrameStep::new(source, node.candidates_publisher()?, fields, (config.camera.width, config.camera.height))?;

    let waitset = WaitSetBuilder::new().create::<ipc::Service>().context("creating the waitset")?;
    let frame_event = waitset.attach_notification(&listener)?;
    systemd::ready();
    tracing::info!(cell, "inference waiting for frames");
    let on_event = |id: WaitSetAttachmentId<ipc::Service>| {
        if id.has_event_from(&frame_event) {
            // Consume the notifications first: the WaitSet fires again while any are pending.
            let _ = listener.try_wait(|_| {});
            step.run(&subscriber, &progress);
        }
        CallbackProgression::Continue
    };
    let result = waitset.wait_and_process(on_event);
    systemd::stopping();
    let c = progress.counters();
    tracing::info!(frames = c.published, skipped = c.skipped, rejected = c.rejected, "inference stopping: {result:?}");
    Ok(())
}
