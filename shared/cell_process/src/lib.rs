//! What every process of the cell does the same way at start-up and shutdown, so
//! each binary's `main` is only its own wiring.

use std::path::PathBuf;

use cell_config::LoadedConfig;

/// Arguments common to every cell process.
#[derive(Debug, Clone, clap::Args)]
pub struct ProcessArgs {
    /// Cell name: the prefix of every service; overrides `cell.name` of the config.
    #[arg(long)]
    pub name: Option<String>,
    /// Cell description (TOML); default: the embedded rt_config/cell.toml.
    #[arg(long)]
    pub config: Option<PathBuf>,
}

impl ProcessArgs {
    /// Loads and validates the config; the returned name is the effective cell name.
    pub fn load(&self) -> Result<(LoadedConfig, String), String> {
        let loaded = match &self.config {
            Some(path) => cell_config::load_file(path),
            None => cell_config::load_embedded_default(),
        }
        .map_err(|e| format!("invalid cell config:\n{e}"))?;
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
        args
    }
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
