//! `torque_loop_timing`: per-tick compute time and wake-up lateness of the real
//! torque loop, next to cyclictest's wake-up latency measured in the same run.
//!
//!     cargo run --release -p cell_benches --bin torque_loop_timing -- --seconds 30

use cell_benches::machine::{utc_now, Machine};
use cell_benches::torque_loop_timing::{histogram_quantile_us, run_cyclictest, run_torque_loop};
use cell_benches::Summary;
use clap::Parser;
use serde_json::json;

#[derive(Parser)]
#[command(about = "Torque-loop tick timing against cyclictest on this machine")]
struct Args {
    /// Length of each of the two runs (cyclictest, then the loop), seconds.
    #[arg(long, default_value_t = 30)]
    seconds: u64,
    /// Print one JSON line instead of the table.
    #[arg(long)]
    json: bool,
}

fn main() -> anyhow::Result<()> {
    cell_ipc::iceoryx2::prelude::set_log_level(cell_ipc::iceoryx2::prelude::LogLevel::Error);
    let args = Args::parse();
    anyhow::ensure!((1..=3600).contains(&args.seconds), "--seconds {}: expected 1..=3600", args.seconds);
    let ticks = (args.seconds * 1000) as usize;
    let machine = Machine::detect();
    let date = utc_now();
    eprintln!("cyclictest for {} s ...", args.seconds);
    let cyclic = run_cyclictest(ticks)?;
    eprintln!("torque loop for {} s ...", args.seconds);
    let run = run_torque_loop(ticks, &format!("bench{}", std::process::id()))?;
    let lateness = Summary::from_ns(&run.lateness_ns).expect("samples");
    let compute = Summary::from_ns(&run.compute_ns).expect("samples");
    let cq = |q| histogram_quantile_us(&cyclic.histogram_us, q) as f64;
    let cyclic_summary = json!({"median_us": cq(0.5), "p99_us": cq(0.99), "p999_us": cq(0.999), "max_us": cyclic.max_us});
    let ratio = lateness.p99_us / cq(0.99).max(1.0);
    let report = json!({
        "command": format!("torque_loop_timing --seconds {}", args.seconds),
        "date_utc": date,
        "machine": machine,
        "ticks": ticks,
        "realtime": {"fifo": run.realtime.fifo, "mlocked": run.realtime.mlocked, "warnings": run.realtime.warnings},
        "loop_compute": compute,
        "loop_lateness": lateness,
        "cyclictest": cyclic_summary,
        "cyclictest_command": cyclic.command,
        "lateness_p99_over_cyclictest_p99": ratio,
        "missed_periods": run.missed_periods,
        "trajectories_completed": run.trajectories_completed,
        "latched_faults": run.latched_faults,
    });
    if args.json {
        println!("{report}");
    } else {
        println!("{date}, {}", machine.describe());
        println!("{:<28} {:>10} {:>10} {:>10} {:>10}", "", "median us", "p99 us", "p99.9 us", "max us");
        println!("{:<28} {:>10.1} {:>10.1} {:>10.1} {:>10.1}", "loop compute (read->write)", compute.median_us, compute.p99_us, compute.p999_us, compute.max_us);
        println!("{:<28} {:>10.1} {:>10.1} {:>10.1} {:>10.1}", "loop wake-up lateness", lateness.median_us, lateness.p99_us, lateness.p999_us, lateness.max_us);
        println!("{:<28} {:>10.1} {:>10.1} {:>10.1} {:>10.1}", "cyclictest latency", cq(0.5), cq(0.99), cq(0.999), cyclic.max_us as f64);
        println!("lateness p99 / cyclictest p99 = {ratio:.2}; missed periods {}; trajectories tracked {}; latched faults {:?}", run.missed_periods, run.trajectories_completed, run.latched_faults);
        println!("{report}");
    }
    Ok(())
}
