//! `cell-torque-loop --arm left|right`: the 1 kHz torque loop of one FR3. Wiring only:
//! settings from rt_config, the arm backend, iceoryx2 ports, real-time set-up, and
//! the three threads of [`torque_loop`].

use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Context;
use arm_control::ArmController;
use cell_config::ArmBackend as ArmBackendKind;
use cell_contract::{realtime_flags, ArmId};
use cell_process::{realtime, systemd, ProcessArgs};
use clap::Parser;
use fr3_hardware::sim::SimFr3;
use fr3_hardware::{ArmInterface, GripperInterface, Pacing, SimGripper, SimGripperConfig};
use fr3_model::Fr3Model;
use torque_loop::reporter::ReporterConfig;
use torque_loop::rt_loop::RtLoop;
use torque_loop::{gripper_worker, reporter, ArmBackend, IoBridge, LoopShared, TorqueLoopSettings};

#[derive(Parser)]
#[command(about = "The 1 kHz torque loop of one FR3 arm")]
struct Args {
    #[command(flatten)]
    process: ProcessArgs,
    /// Which arm: left (holds the cloth) or right (grasps).
    #[arg(long, value_parser = ["left", "right"])]
    arm: String,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let process = format!("torque_loop_{}", args.arm);
    cell_process::run_main(&process.clone(), || run(args, process).map_err(|e| format!("{e:#}")))
}

fn run(args: Args, process: String) -> anyhow::Result<()> {
    let (loaded, cell) = args.process.load().map_err(anyhow::Error::msg)?;
    let config = &loaded.config;
    let arm = ArmId::from_name(&args.arm).context("--arm")?;
    let settings = TorqueLoopSettings::from_config(config, arm, Pacing::RealTime);

    let model = Fr3Model::with_franka_hand();
    let (mut backend, gripper): (ArmBackend, Box<dyn GripperInterface>) = match settings.backend {
        ArmBackendKind::Sim => {
            let mut hand = SimGripper::new(SimGripperConfig::default());
            hand.set_object_width(Some(settings.cloth_thickness_m));
            (ArmBackend::Sim(Box::new(SimFr3::new(settings.sim.clone(), model))), Box::new(hand))
        }
        ArmBackendKind::Fci => connect_fci(&settings)?,
    };

    let shared = Arc::new(LoopShared::default());

    // Helper threads start before the real-time set-up: threads inherit SCHED_FIFO.
    let (warnings_tx, warnings_rx) = std::sync::mpsc::channel();
    let reporter = {
        let shared = shared.clone();
        let config = ReporterConfig {
            cell: cell.clone(),
            process: process.clone(),
            health_qos: cell_process::health_qos(config),
            heartbeat_period: config.supervisor.heartbeat_period(),
            realtime_warnings: warnings_rx,
        };
        std::thread::Builder::new().name("reporter".into()).spawn(move || reporter::run(config, shared))?
    };
    let io_thread = {
        let (opened_tx, opened_rx) = std::sync::mpsc::channel();
        let (shared, cell, process, with_partner) = (shared.clone(), cell.clone(), process.clone(), backend.is_simulated());
        let thread = std::thread::Builder::new().name("io".into()).spawn(move || {
            match IoBridge::open(&cell, &process, arm, with_partner, shared) {
                Ok(bridge) => {
                    let _ = opened_tx.send(Ok(()));
                    bridge.run();
                }
                Err(e) => {
                    let _ = opened_tx.send(Err(e));
                }
            }
        })?;
        opened_rx.recv().context("the io thread ended before opening its ports")??;
        thread
    };
    let gripper_thread = {
        let (shared, cell, process) = (shared.clone(), cell.clone(), process.clone());
        std::thread::Builder::new().name("gripper".into()).spawn(move || gripper_worker::run(&cell, &process, arm, gripper, shared))?
    };

    let realtime = realtime::apply_to_current_thread(&settings.realtime);
    let flag = |granted: bool, bit: u32| if granted { bit } else { 0 };
    let flags = flag(realtime.fifo, realtime_flags::FIFO) | flag(realtime.mlocked, realtime_flags::MLOCKED) | flag(realtime.pinned, realtime_flags::PINNED);
    tracing::info!(arm = arm.name(), fifo = realtime.fifo, mlocked = realtime.mlocked, pinned = realtime.pinned, "torque loop starting at 1 kHz");

    for warning in realtime.warnings {
        let _ = warnings_tx.send(warning);
    }
    let first = backend.read().context("reading the first robot state")?;
    let controller = ArmController::new(settings.controller, model, first.q);
    let cloth = backend.is_simulated().then_some(settings.cloth);
    let mut rt = RtLoop::new(backend, controller, shared, cloth, flags);
    systemd::ready();
    rt.run();
    systemd::stopping();
    io_thread.join().map_err(|_| anyhow::anyhow!("io thread panicked"))?;
    reporter.join().map_err(|_| anyhow::anyhow!("reporter thread panicked"))??;
    gripper_thread.join().map_err(|_| anyhow::anyhow!("gripper thread panicked"))??;
    Ok(())
}

#[cfg(feature = "fci")]
fn connect_fci(settings: &TorqueLoopSettings) -> anyhow::Result<(ArmBackend, Box<dyn GripperInterface>)> {
    let ip = settings.robot_ip.as_deref().context("robot_ip")?;
    let arm = fr3_hardware::fci::FciArm::connect(ip, settings.realtime.fifo_priority > 0)?;
    let hand = fr3_hardware::fci::FciGripper::connect(ip)?;
    Ok((ArmBackend::Fci(Box::new(arm)), Box::new(hand)))
}

#[cfg(not(feature = "fci"))]
fn connect_fci(settings: &TorqueLoopSettings) -> anyhow::Result<(ArmBackend, Box<dyn GripperInterface>)> {
    anyhow::bail!(
        "arms.{}.backend = \"fci\": this binary was built without the `fci` feature (cargo build --release --features fci)",
        settings.arm.name()
    )
}
