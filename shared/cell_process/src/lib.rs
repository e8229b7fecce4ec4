//! What every process of the cell does the same way at start-up and shutdown, so
//! each binary's `main` is only its own wiring.

pub mod realtime;

use std::path::PathBuf;

use cell_config::{GraspPolicy, LoadedConfig};
use cell_contract::qos::ServiceQos;
use cell_ipc::{HealthCounters, HealthReporter};

/// Arguments common to every cell process.
#[derive(Debug, Clone, clap::Args)]
pub struct ProcessArgs {
    /// Cell name: the prefix of every service; overrides `cell.name` of the config.
    #[arg(long, global = true)]
    pub name: Option<String>,
    /// Cell description (TOML); default: the embedded rt_config/cell.toml.
    #[arg(long, global = true)]
    pub config: Option<PathBuf>,
    /// Grasp policy of this run (cedirnet_6dof, cedirnet_3dof_baseline,
    /// point_cloud_heuristic); overrides `inference.policy` of the config.
    #[arg(long, global = true, value_parser = str::parse::<GraspPolicy>)]
    pub grasp_policy: Option<GraspPolicy>,
}

impl ProcessArgs {
    /// Loads and validates the config; the returned name is the effective cell name.
    pub fn load(&self) -> Result<(LoadedConfig, String), String> {
        let mut loaded = match &self.config {
            Some(path) => cell_config::load_file(path),
            None => cell_config::load_embedded_default(),
        }
        .map_err(|e| format!("invalid cell config:\n{e}"))?;
        if let Some(policy) = self.grasp_policy {
            loaded.config.inference.policy = policy;
        }
        let name = self.name.clone().unwrap_or_else(|| loaded.config.cell.name.clone());
        Ok((loaded, name))
    }

    /// Arguments that hand the same cell and config to a child process.
    pub fn to_child_args(&self, cell: &str) -> Vec<String> {
        let mut args = vec!["--name".to_owned(), cell.to_owned()];
        if let Some(config) = &self.config {
            args.push("--config".into());
            args.push(config.display().to_string());
        }
        if let Some(policy) = self.grasp_policy {
            args.push("--grasp-policy".into());
            args.push(policy.name().to_owned());
        }
        args
    }
}

/// QoS of the camera frame service as configured in `[qos.frame]`.
pub fn frame_qos(config: &cell_config::CellConfig) -> ServiceQos {
    ServiceQos::frame(config.qos.frame.max_subscribers as usize, config.qos.frame.subscriber_buffer as usize)
}

/// QoS of the health service as configured in `[qos.health]`.
pub fn health_qos(config: &cell_config::CellConfig) -> ServiceQos {
    let h = &config.qos.health;
    ServiceQos::health(h.max_publishers as usize, h.max_subscribers as usize, h.subscriber_buffer as usize)
}

/// Runs a process body with logging set up; an error is logged (with its cause
/// chain) and turned into a failing exit code for the supervisor or systemd.
pub fn run_main<E: std::fmt::Display>(process: &str, body: impl FnOnce() -> Result<(), E>) -> std::process::ExitCode {
    init_logging(process);
    match body() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("{e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// One heartbeat tick: report to the supervisor and feed the systemd watchdog.
/// A failed send is logged, not fatal: the supervisor's timeout is the judge.
pub fn heartbeat(health: &mut HealthReporter, counters: &HealthCounters) {
    if let Err(e) = health.heartbeat(counters) {
        tracing::warn!("{e}");
    }
    systemd::watchdog();
}

/// Logs to stderr (journald picks it up under systemd); `RUST_LOG` filters.
pub fn init_logging(process: &str) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
    tracing::debug!(process, "logging initialised");
}

/// systemd readiness and watchdog; no-ops when not run by systemd.
pub mod systemd {
    pub fn ready() {
        let _ = sd_notify::notify(false, &[sd_notify::NotifyState::Ready]);
    }

    pub fn watchdog() {
        let _ = sd_notify::notify(false, &[sd_notify::NotifyState::Watchdog]);
    }

    pub fn stopping() {
        let _ = sd_notify::notify(false, &[sd_notify::NotifyState::Stopping]);
    }
}
