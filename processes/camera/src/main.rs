//! The camera process: a frame source (the replay of ICRA-format samples, or the
//! simulated cell's camera: [`sim_source`]) published zero-copy on
//! `<cell>/camera/frame` at the configured rate, with an event per frame so
//! consumers sleep until a frame arrives.

mod sim_source;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use camera_replay::{ReplayOptions, ReplaySource};
use cell_config::CameraSource;
use cell_contract::{FrameLayout, HealthEvent};
use cell_ipc::iceoryx2::prelude::*;
use cell_ipc::{check_shared_memory, publish_frame, CellNode, HealthCounters, HealthReporter, SHM_DIR};
use cell_process::{systemd, ProcessArgs};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Publishes camera frames for the cell")]
struct Args {
    #[command(flatten)]
    process: ProcessArgs,
    /// Replay this ICRA-format directory instead of camera.replay.dir.
    #[arg(long)]
    replay_dir: Option<PathBuf>,
    /// Override camera.rate_hz.
    #[arg(long)]
    rate_hz: Option<f64>,
}

fn main() -> ExitCode {
    cell_process::run_main("camera", || run(Args::parse()).map_err(|e| format!("{e:#}")))
}

fn run(args: Args) -> anyhow::Result<()> {
    let (loaded, cell) = args.process.load().map_err(anyhow::Error::msg)?;
    let config = &loaded.config;
    let layout = FrameLayout::new(config.camera.width, config.camera.height);
    let frame_qos = cell_process::frame_qos(config);
    let health_qos = cell_process::health_qos(config);
    let node = CellNode::create(&cell, "camera")?;
    let mut health = HealthReporter::new(node.health_publisher(&health_qos)?, "camera");
    let mut counters = HealthCounters::default();
    // A /dev/shm too full for the frames is said to the supervisor too, so `cell
    // status` shows why the camera keeps restarting.
    if let Err(e) = check_shared_memory(
        SHM_DIR.as_ref(),
        frame_qos.shared_memory_bytes(layout.payload_len()) as u64,
        &format!("camera frames: {} samples of {} bytes", frame_qos.samples_per_publisher(), layout.payload_len()),
    ) {
        health.last_words(&counters, &e.to_string());
        return Err(e.into());
    }
    health.event(HealthEvent::Started, &counters, "")?;
    let publisher = node.frame_publisher(&frame_qos, layout.payload_len())?;
    let notifier = node.notifier(&node.names().camera_frame())?;

    let mut sim = match config.camera.source {
        CameraSource::Sim => Some(sim_source::SimSource::open(&node, config)?),
        CameraSource::Replay => None,
    };
    let dir = args.replay_dir.unwrap_or_else(|| loaded.resolve_path(&config.camera.replay.dir));
    let mut source = ReplaySource::open(ReplayOptions {
        dir,
        looping: config.camera.replay.looping,
        cache_bytes: config.camera.replay.cache_mb as usize * 1_000_000,
        fallback_depth_m: config.camera.replay.fallback_depth_m,
        layout,
    })?;

    let rate_hz = args.rate_hz.unwrap_or(config.camera.rate_hz);
    anyhow::ensure!(rate_hz > 0.0 && rate_hz <= 120.0, "--rate-hz {rate_hz}: expected 0 < rate <= 120");
    let waitset = WaitSetBuilder::new().create::<ipc::Service>().context("creating the waitset")?;
    let frame_tick = waitset.attach_interval(Duration::from_secs_f64(1.0 / rate_hz))?;
    let heartbeat_tick = waitset.attach_interval(config.supervisor.heartbeat_period())?;
    tracing::info!(cell, rate_hz, width = layout.width, height = layout.height, "camera publishing");

    let mut failure: Option<anyhow::Error> = None;
    let mut repeated = 0u64;
    let sent = |result: Result<(), cell_ipc::IpcError>, counters: &mut HealthCounters| match result {
        Ok(()) => {
            if let Err(e) = notifier.notify() {
                tracing::warn!(error = ?e, "frame notification failed");
            }
            if counters.published == 0 {
                systemd::ready();
            }
            counters.last_sequence = counters.published;
            counters.published += 1;
            true
        }
        Err(e) => {
            tracing::warn!("{e}");
            false
        }
    };
    let on_event = |id: WaitSetAttachmentId<ipc::Service>| {
        if id.has_event_from(&frame_tick) {
            // The simulated scene while the cloth is not in the left gripper alone, else the replay.
            let mut rendered = false;
            if let Some(sim) = sim.as_mut() {
                if sim.update() {
                    let result = publish_frame(&publisher, layout, counters.published, |header, payload| {
                        sim.write_into(header, payload);
                        header.capture_unix_ns = cell_contract::clock::unix_ns();
                    });
                    sent(result, &mut counters);
                    rendered = true;
                }
            }
            if !rendered {
                match source.next_frame() {
                    Ok(Some((frame, fresh))) => {
                        let result = publish_frame(&publisher, layout, counters.published, |header, payload| {
                            frame.write_into(header, payload);
                            header.capture_unix_ns = cell_contract::clock::unix_ns();
                        });
                        if sent(result, &mut counters) {
                            repeated += u64::from(!fresh);
                        }
                    }
                    Ok(None) if source.is_finished() => {
                        tracing::info!("replay finished (camera.replay.loop = false)");
                        return CallbackProgression::Stop;
                    }
                    Ok(None) => {}
                    Err(e) => {
                        failure = Some(e.into());
                        return CallbackProgression::Stop;
                    }
                }
            }
        }
        if id.has_event_from(&heartbeat_tick) {
            cell_process::heartbeat(&mut health, &counters);
        }
        CallbackProgression::Continue
    };
    let result = waitset.wait_and_process(on_event);
    systemd::stopping();
    if let Some(e) = failure {
        return Err(e);
    }
    tracing::info!(published = counters.published, repeated, "camera stopping: {result:?}");
    Ok(())
}
