//! Frame hand-off latency between two processes: iceoryx2 zero-copy vs a Unix domain
//! socket, for 1, 5 and 20 MB payloads and the ZED2i 2K RGB-D frame.
//!
//! `cargo run --release -p cell_benches --bin frame_handoff -- [--quick] [--json]`
//!
//! The binary re-executes itself (hidden subcommand `handoff-child`) as the
//! subscriber, so publisher and subscriber are separate OS processes as in the cell.

use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use cell_benches::cases::{SizeCase, SizeName};
use cell_benches::child_main::run_child;
use cell_benches::machine::{utc_now, Machine};
use cell_benches::output::RunOutput;
use cell_benches::{run_case, ChildArgs, HandoffConfig, RunContext, Transport};
use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "frame_handoff",
    about = "Two-process frame hand-off latency: iceoryx2 vs Unix domain socket"
)]
struct Cli {
    #[command(subcommand)]
    child: Option<Child>,
    /// 20 messages per case instead of 200.
    #[arg(long)]
    quick: bool,
    /// Also print the results as one JSON object on the last stdout line.
    #[arg(long)]
    json: bool,
    /// Measured messages per case (overrides --quick).
    #[arg(long)]
    messages: Option<u64>,
    /// Messages sent first and discarded.
    #[arg(long, default_value_t = 5)]
    warmup: u64,
    /// Milliseconds between two messages.
    #[arg(long, default_value_t = 20)]
    period_ms: u64,
    /// Payload sizes (default: all).
    #[arg(long, value_enum, value_delimiter = ',')]
    sizes: Vec<SizeName>,
    /// Transports (default: both).
    #[arg(long, value_enum, value_delimiter = ',')]
    transports: Vec<Transport>,
}

#[derive(Debug, Subcommand)]
enum Child {
    /// The subscriber side, started by the benchmark itself.
    #[command(name = "handoff-child", hide = true)]
    HandoffChild(ChildArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // iceoryx2 warns on every node that no config file exists (defaults are what we
    // want); keep its errors.
    cell_ipc::iceoryx2::prelude::set_log_level(cell_ipc::iceoryx2::prelude::LogLevel::Error);
    let result = match &cli.child {
        Some(Child::HandoffChild(args)) => {
            run_child(args).context("frame_handoff subscriber child")
        }
        None => run_bench(&cli),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("frame_handoff: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run_bench(cli: &Cli) -> Result<()> {
    let config = HandoffConfig {
        child_exe: std::env::current_exe()
            .context("locating this executable to re-run it as the subscriber")?,
        messages: cli.messages.unwrap_or(if cli.quick { 20 } else { 200 }),
        warmup: cli.warmup,
        period: Duration::from_millis(cli.period_ms.max(1)),
    };
    let sizes = if cli.sizes.is_empty() {
        SizeName::ALL.to_vec()
    } else {
        cli.sizes.clone()
    };
    let transports = if cli.transports.is_empty() {
        Transport::ALL.to_vec()
    } else {
        cli.transports.clone()
    };
    let cases = sizes
        .into_iter()
        .map(SizeCase::new)
        .collect::<Result<Vec<_>>>()?;

    let machine = Machine::detect();
    let date = utc_now();
    let command = command_line();
    let estimate =
        config.period * (config.total_messages() * (cases.len() * transports.len()) as u64) as u32;
    eprintln!(
        "frame_handoff: {} cases x {} messages, about {:.0} s",
        cases.len() * transports.len(),
        config.total_messages(),
        estimate.as_secs_f64()
    );

    let ctx = RunContext::new()?;
    let mut results = Vec::new();
    for case in &cases {
        for &transport in &transports {
            eprintln!(
                "  {} ({} bytes, {}) over {transport} ...",
                case.label,
                case.payload_bytes(),
                case.dimensions()
            );
            results.push(run_case(&ctx, &config, case, transport)?);
        }
    }

    let out = RunOutput {
        machine: &machine,
        command: &command,
        date_utc: &date,
        config: &config,
        results: &results,
    };
    print!("{}", out.table());
    if cli.json {
        println!("{}", out.json());
    }
    Ok(())
}

/// The command line as run, with the executable shortened to its name.
fn command_line() -> String {
    let mut args = std::env::args();
    let exe = args.next().unwrap_or_default();
    let exe = std::path::Path::new(&exe)
        .file_name()
        .map_or(exe.clone(), |n| n.to_string_lossy().into_owned());
    std::iter::once(exe)
        .chain(args)
        .collect::<Vec<_>>()
        .join(" ")
}
