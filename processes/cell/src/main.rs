//! `cell`: runs and inspects a cloth-unfolding cell.

mod dataset;
mod down;
mod live_view;
mod status;
mod up;

use std::path::PathBuf;
use std::process::ExitCode;

use cell_process::ProcessArgs;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "cell", about = "Run and inspect a dual-arm cloth-unfolding cell")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Start the cell's processes and supervise them until Ctrl-C or `cell down`.
    Up {
        #[command(flatten)]
        process: ProcessArgs,
        /// Simulated arms (the only backend of this build).
        #[arg(long)]
        sim: bool,
        /// No live view on stdout (for services and tests; logs still go to stderr).
        #[arg(long)]
        quiet: bool,
    },
    /// Ask a running cell's supervisor to shut the cell down.
    Down {
        #[arg(long, default_value = cell_contract::DEFAULT_CELL_NAME)]
        name: String,
    },
    /// Show processes, services and arms of a running cell.
    Status {
        #[arg(long, default_value = cell_contract::DEFAULT_CELL_NAME)]
        name: String,
        #[arg(long)]
        json: bool,
    },
    /// ICRA 2024 dataset tools.
    Dataset {
        #[command(subcommand)]
        command: DatasetCommand,
    },
}

#[derive(Subcommand)]
enum DatasetCommand {
    /// Geometry of one sample: grasp pixel, grasp pose in the camera frame, missing files.
    Inspect {
        sample_dir: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Validate every sample under a root and list each bad file with the reason.
    Check {
        root: PathBuf,
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    cell_process::init_logging("cell");
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Up { process, sim, quiet } => up::run(&process, sim, quiet),
        Command::Down { name } => down::run(&name),
        Command::Status { name, json } => status::run(&name, json),
        Command::Dataset { command: DatasetCommand::Inspect { sample_dir, json } } => dataset::inspect(&sample_dir, json),
        Command::Dataset { command: DatasetCommand::Check { root, json } } => dataset::check(&root, json),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
