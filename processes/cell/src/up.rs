//! `cell up`: the supervisor. It starts the processes of the configured graph,
//! restarts what dies or hangs, cleans up after dead iceoryx2 nodes, publishes the
//! process table for `cell status`, and owns the holding arm's moves between
//! grasp attempts ([`crate::holding_arm`], on the planner's request). `cell up`
//! asks the planner for one grasp attempt at start; `cell demo` runs the same
//! supervisor with the trial runner asking for one per trial instead. With
//! `--record FILE.rrd` both also record the run for the Rerun viewer ([`crate::recorder`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context;
use cell_config::LoadedConfig;
use cell_contract::{ArmCommand, ArmCommandKind, ArmId, CommandSource, MessageHeader, SupervisorControl, TrialCommand, TrialCommandKind};
use cell_ipc::iceoryx2::port::update_connections::UpdateConnections;
use cell_ipc::iceoryx2::prelude::*;
use cell_ipc::{cleanup_dead_nodes, list_cell_nodes, CellNode, NodeLiveness};
use cell_process::{systemd, ProcessArgs};
use cell_supervisor::{ProcessSpec, ProcessTable, SupervisionEvent, SupervisionTimings};

use crate::holding_arm::HoldingArmService;
use crate::live_view::LiveView;
use crate::recorder::Recorder;

/// How the supervisor runs.
pub struct Supervision {
    /// No live view on stdout.
    pub quiet: bool,
    /// Ask the planner for one grasp attempt (trial 1) at start, as `cell up` does;
    /// `cell demo`'s trial runner asks itself.
    pub one_attempt: bool,
    /// Stop the cell when this turns true (the demo's trials are done).
    pub stop: Option<Arc<AtomicBool>>,
}

pub fn run(args: &ProcessArgs, sim: bool, quiet: bool, record: Option<&Path>) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        sim,
        "`cell up` supervises the simulated cell: run `cell up --sim` (the real arms run under systemd, deploy/systemd/ and docs/robot_pc.md)"
    );
    let (loaded, cell) = args.load().map_err(anyhow::Error::msg)?;
    // With steps i-ii the cloth starts on the table: only a trial (`cell demo`) brings it up.
    let one_attempt = !loaded.config.trial.pick.enabled;
    if !one_attempt {
        tracing::info!("trial.pick.enabled: the cloth starts on the table, so no grasp attempt at start (`cell demo` runs whole trials)");
    }
    let recorder = record.map(|path| Recorder::start(path, &loaded.config, &cell, "cell up")).transpose()?;
    let result = supervise(&loaded, &cell, args, &Supervision { quiet, one_attempt, stop: None });
    // The recording is closed once the cell is down, so it has the shutdown too.
    drop(recorder);
    result
}

/// The supervisor of the simulated cell described by `loaded`, until Ctrl-C,
/// `cell down` or `options.stop`.
pub fn supervise(loaded: &LoadedConfig, cell: &str, args: &ProcessArgs, options: &Supervision) -> anyhow::Result<ExitCode> {
    let (quiet, cell) = (options.quiet, cell.to_owned());
    for (side, arm) in [("left", &loaded.config.arms.left), ("right", &loaded.config.arms.right)] {
        anyhow::ensure!(
            arm.backend == cell_config::ArmBackend::Sim,
            "{}: arms.{side}.backend = \"{}\", but `cell up --sim` runs simulated arms only",
            loaded.source,
            arm.backend.as_str()
        );
    }
    let node = CellNode::create(&cell, "supervisor")?;
    let names = node.names().clone();
    let supervisor_node = names.node("supervisor");
    let others = list_cell_nodes(&names)
        .into_iter()
        .filter(|n| n.name == supervisor_node && n.liveness == NodeLiveness::Alive && n.pid != Some(std::process::id() as i32))
        .count();
    anyhow::ensure!(others == 0, "a supervisor of cell `{cell}` is already running (`cell down --name {cell}` stops it)");
    let cleaned = cleanup_dead_nodes(&names);
    if cleaned > 0 {
        tracing::info!(cleaned, "removed dead nodes left by an earlier run");
    }

    let config = &loaded.config;
    let health_qos = cell_process::health_qos(config);
    let health = node.health_subscriber(&health_qos)?;
    let status_publisher = node.status_publisher()?;
    let control = node.listener(&names.supervisor_control())?;
    // The torque loops stop a moving arm when these keepalives stop (a hung or
    // killed supervisor).
    let arm_keepalives = [node.arm_command_publisher(ArmId::Left)?, node.arm_command_publisher(ArmId::Right)?];
    let mut keepalive_sequence = 0u64;
    let holding_arm = HoldingArmService::start(config, &cell)?;
    // Latest-value: the planner reads it whenever it (re)connects.
    let first_attempt = if options.one_attempt {
        let publisher = node.trial_command_publisher()?;
        publisher
            .send_copy(TrialCommand::new(MessageHeader::now(0), 1, TrialCommandKind::Grasp))
            .map_err(|e| anyhow::anyhow!("asking the planner for a grasp attempt: {e:?}"))?;
        Some(publisher)
    } else {
        None
    };

    let mut table = ProcessTable::new(process_specs(loaded, args, &cell)?, timings(loaded)).map_err(anyhow::Error::msg)?;
    let waitset = WaitSetBuilder::new().create::<ipc::Service>().context("creating the waitset")?;
    let tick = waitset.attach_interval(config.supervisor.tick())?;
    let control_event = waitset.attach_notification(&control)?;
    let started = Instant::now();
    let mut view = (!quiet).then(LiveView::new);
    tracing::info!(cell, processes = table.processes().len(), "cell up");
    systemd::ready();

    let mut shutdown_requested = false;
    let mut reload_requested = false;
    let on_event = |id: WaitSetAttachmentId<ipc::Service>| {
        if id.has_event_from(&control_event) {
            let _ = control.try_wait(|event| {
                if event.id == EventId::new(SupervisorControl::Shutdown as usize) {
                    shutdown_requested = true;
                } else if event.id == EventId::new(SupervisorControl::Reload as usize) {
                    reload_requested = true;
                }
            });
            if std::mem::take(&mut reload_requested) {
                reload(args, &cell, &mut table);
            }
            if shutdown_requested {
                tracing::info!("shutdown requested (cell down)");
                return CallbackProgression::Stop;
            }
        }
        if id.has_event_from(&tick) {
            if options.stop.as_ref().is_some_and(|s| s.load(Ordering::Acquire)) {
                return CallbackProgression::Stop;
            }
            let now = Instant::now();
            loop {
                match health.receive() {
                    Ok(Some(sample)) => {
                        let message = *sample.payload();
                        if message.header.validate().is_ok() {
                            table.on_health(&message, now);
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        tracing::warn!(error = ?e, "health receive failed");
                        break;
                    }
                }
            }
            for event in table.poll(now) {
                log_event(&event);
                if matches!(event, SupervisionEvent::Exited { .. }) {
                    // Before the restart, so the new instance never meets stale ports.
                    cleanup_dead_nodes(&names);
                }
            }
            // A planner that (re)connects gets the request from the history; iceoryx2
            // delivers it when the publisher updates its connections.
            if let Some(publisher) = &first_attempt {
                if let Err(e) = publisher.update_connections() {
                    tracing::warn!(error = ?e, "trial command connections");
                }
            }
            for publisher in &arm_keepalives {
                let keepalive = ArmCommand::new(MessageHeader::now(keepalive_sequence), ArmCommandKind::Keepalive, CommandSource::Supervisor);
                if let Err(e) = publisher.send_copy(keepalive) {
                    tracing::warn!(error = ?e, "arm keepalive failed");
                }
            }
            keepalive_sequence += 1;
            let status = table.status(std::process::id(), started.elapsed(), now);
            if let Err(e) = status_publisher.send_copy(status) {
                tracing::warn!(error = ?e, "status publish failed");
            }
            if let Some(view) = view.as_mut() {
                view.update(&status, now);
            }
            systemd::watchdog();
        }
        CallbackProgression::Continue
    };
    let result = waitset.wait_and_process(on_event);
    tracing::info!("stopping the cell ({result:?})");
    systemd::stopping();
    drop(holding_arm);
    drop(first_attempt);
    table.shutdown();
    cleanup_dead_nodes(&names);
    tracing::info!("cell down");
    Ok(ExitCode::SUCCESS)
}

fn timings(loaded: &LoadedConfig) -> SupervisionTimings {
    let s = &loaded.config.supervisor;
    SupervisionTimings {
        heartbeat_timeout: s.heartbeat_timeout(),
        // Start-up loads configs, maps shared memory and opens data: allow more
        // than one heartbeat period, but not so much that a stuck start goes unseen.
        startup_timeout: s.heartbeat_timeout() * 5,
        backoff_initial: s.restart_backoff_initial(),
        backoff_max: s.restart_backoff_max(),
        stable_after: s.stable_after(),
        shutdown_grace: Duration::from_millis(s.shutdown_grace_ms),
    }
}

/// `cell reload`: the cell description read again; when it is valid and describes
/// the same processes, every process but the torque loops is restarted with it (a
/// torque loop holding an arm is restarted only deliberately). An invalid file or a
/// changed process graph leaves the cell as it runs, with the reason logged.
fn reload(args: &ProcessArgs, cell: &str, table: &mut ProcessTable) {
    let loaded = match args.load() {
        Ok((loaded, _)) => loaded,
        Err(e) => {
            tracing::error!("config reload rejected, the cell runs on unchanged: {e}");
            return;
        }
    };
    let specs = match process_specs(&loaded, args, cell) {
        Ok(specs) => specs,
        Err(e) => {
            tracing::error!("config reload rejected, the cell runs on unchanged: {e:#}");
            return;
        }
    };
    let running: Vec<&ProcessSpec> = table.processes().iter().map(|p| p.spec()).collect();
    if specs.len() != running.len() || specs.iter().zip(&running).any(|(a, b)| a != *b) {
        tracing::error!("config reload rejected: the process graph changed; restart the cell (cell down, cell up) to apply it");
        return;
    }
    let restarted: Vec<String> = specs.iter().filter(|s| !s.program.ends_with("cell-torque-loop")).filter(|s| table.restart(&s.name)).map(|s| s.name.clone()).collect();
    tracing::info!(source = %loaded.source, restarted = ?restarted, "config reloaded");
}

fn process_specs(loaded: &LoadedConfig, args: &ProcessArgs, cell: &str) -> anyhow::Result<Vec<ProcessSpec>> {
    let child_args = args.to_child_args(cell);
    loaded
        .config
        .enabled_processes()
        .map(|p| {
            let mut process_args = child_args.clone();
            process_args.extend(p.args.iter().cloned());
            Ok(ProcessSpec {
                name: p.name.clone(),
                program: find_binary(&p.binary)?,
                args: process_args,
                cpu_affinity: p.cpu_affinity.iter().map(|&c| c as usize).collect(),
                nice: p.nice,
            })
        })
        .collect()
}

/// Process binaries are installed next to `cell` (cargo's target dir, or
/// /usr/local/bin); PATH is the fallback.
fn find_binary(name: &str) -> anyhow::Result<PathBuf> {
    let beside = std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent().map(|dir| dir.join(name)))
        .filter(|p| p.is_file());
    let on_path = || {
        std::env::var_os("PATH")
            .and_then(|paths| std::env::split_paths(&paths).map(|d| d.join(name)).find(|p| p.is_file()))
    };
    beside.or_else(on_path).with_context(|| {
        format!("process binary `{name}` not found next to the `cell` executable nor on PATH (build the workspace: cargo build --release)")
    })
}

fn log_event(event: &SupervisionEvent) {
    match event {
        SupervisionEvent::Started { name, pid } => tracing::info!(process = %name, pid, "started"),
        SupervisionEvent::Exited { name, pid, reason, restart_in } => {
            tracing::warn!(process = %name, pid, %reason, restart_in_ms = restart_in.as_millis() as u64, "process exited; restarting")
        }
        SupervisionEvent::Hung { name, pid, silent_for } => {
            tracing::warn!(process = %name, pid, silent_ms = silent_for.as_millis() as u64, "no heartbeat: killing the hung process")
        }
        SupervisionEvent::SpawnFailed { name, error, restart_in } => {
            tracing::error!(process = %name, %error, retry_in_ms = restart_in.as_millis() as u64, "could not start")
        }
    }
}
