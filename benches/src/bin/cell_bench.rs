//! `cell_bench` (`cell bench`): the cell's benchmark set in one run, each
//! measurement its own binary beside this one, run in turn:
//!
//! | bench | what |
//! |---|---|
//! | frame_handoff | a camera frame between two processes, iceoryx2 against a Unix socket |
//! | torque_loop_timing | the 1 kHz loop's compute and wake-up lateness, against cyclictest |
//! | detection_timing | the inference process's stages, frame to world candidates, shipped models |
//! | ik_timing | analytical IK and the q7 sweep, against forward kinematics |
//! | planner_timing | collision checks, Algorithm 1's filter, RRT-Connect |
//! | scene_timing | the simulated camera's render and steps i-ii's searches, against copying a replayed frame |
//!
//!     cell bench [--quick] [--json] [--out FILE]
//!
//! `--quick` runs each briefly (CI: it checks that every bench runs, never its
//! figures). It prints one line per bench with its headline figures; `--json` adds the
//! whole report (every bench's own JSON) as one object on the last line, `--out`
//! writes it to a file. The exit code is non-zero when a bench failed.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::Instant;

use cell_benches::machine::{utc_now, Machine};
use clap::Parser;
use serde_json::{json, Value};

#[derive(Parser)]
#[command(about = "The cell's benchmark set: frame hand-off, torque loop, detection, IK, planning")]
struct Args {
    /// Each bench briefly: checks they run (CI), figures not representative.
    #[arg(long)]
    quick: bool,
    #[arg(long)]
    json: bool,
    /// Also write the JSON report here.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// A bench: its binary, its arguments (quick, full) and its headline from its report.
struct Bench {
    name: &'static str,
    quick: Vec<String>,
    full: Vec<String>,
    headline: fn(&Value) -> String,
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn benches() -> Vec<Bench> {
    let models = repo_root().join("models");
    let (dense, locnet) = (models.join("cedirnet_atto_synthetic.onnx").display().to_string(), models.join("locnet.onnx").display().to_string());
    let args = |a: &[&str]| a.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
    vec![
        Bench {
            name: "frame_handoff",
            quick: args(&["--quick", "--json"]),
            full: args(&["--json"]),
            headline: |r| {
                let ratios = r["ratios"].as_array().cloned().unwrap_or_default();
                ratios
                    .iter()
                    .map(|c| format!("{}: Unix socket / iceoryx2 median {:.1}", c["size"].as_str().unwrap_or("?"), f(&c["uds_median_over_iceoryx2_median"])))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
        },
        Bench {
            name: "torque_loop_timing",
            quick: args(&["--seconds", "2", "--json"]),
            full: args(&["--seconds", "30", "--json"]),
            headline: |r| {
                format!(
                    "compute p99.9 {:.1} us, lateness p99 {:.1} us = {:.2} x cyclictest p99, missed periods {}, latched faults {}",
                    f(&r["loop_compute"]["p999_us"]),
                    f(&r["loop_lateness"]["p99_us"]),
                    f(&r["lateness_p99_over_cyclictest_p99"]),
                    r["missed_periods"],
                    r["latched_faults"]
                )
            },
        },
        Bench {
            name: "detection_timing",
            quick: vec![dense.clone(), locnet.clone(), "2".into(), "1".into(), "--json".into()],
            full: vec![dense, locnet, "20".into(), "1".into(), "--json".into()],
            headline: |r| {
                let s = &r["stages"];
                format!(
                    "frame -> candidates median {:.1} ms (dense {:.1}, LocNet {:.1}, outside the sessions {:.1} ms)",
                    f(&s["frame -> candidates"]["median_ms"]),
                    f(&s["dense model"]["median_ms"]),
                    f(&s["LocNet"]["median_ms"]),
                    f(&s["outside the sessions"]["median_ms"])
                )
            },
        },
        Bench {
            name: "ik_timing",
            quick: args(&["--quick"]),
            full: Vec::new(),
            headline: |r| format!("IK {:.0} ns = {:.2} x FK, q7 sweep {:.1} us", f(&r["ik_ns_per_call"]), f(&r["ik_over_fk"]), f(&r["sweep_q7_step_0_05_us"])),
        },
        Bench {
            name: "planner_timing",
            quick: args(&["--quick"]),
            full: Vec::new(),
            headline: |r| {
                format!(
                    "collision check {:.0} ns, 64 candidates filtered in {:.1} ms, RRT-Connect median {:.1} ms over {} goals",
                    f(&r["collision_check_ns"]),
                    f(&r["filter_64_candidates_q7_5deg_ms"]),
                    f(&r["rrt_median_ms"]),
                    r["rrt_goals_planned"]
                )
            },
        },
        Bench {
            name: "scene_timing",
            quick: args(&["--quick"]),
            full: Vec::new(),
            headline: |r| {
                let ms = |key: &str| f(&r[key]["median_us"]) / 1000.0;
                format!(
                    "simulated camera: render pile {:.1} ms = {:.1} x copying a replayed frame, hanging {:.1} ms; search highest {:.1} ms, lowest {:.1} ms",
                    ms("render_pile_us"),
                    f(&r["render_pile_over_copy"]),
                    ms("render_hanging_us"),
                    ms("table_pick_us"),
                    ms("hanging_lowest_us")
                )
            },
        },
    ]
}

/// Runs one bench binary; its report is the last stdout line that is a JSON object.
fn run(dir: &Path, bench: &Bench, quick: bool) -> Result<(Value, f64), String> {
    let exe = dir.join(bench.name);
    if !exe.is_file() {
        return Err(format!("{} not found (build the benches: cargo build --bins)", exe.display()));
    }
    let args = if quick { &bench.quick } else { &bench.full };
    let start = Instant::now();
    let out = Command::new(&exe).args(args).stdin(Stdio::null()).output().map_err(|e| format!("{}: {e}", exe.display()))?;
    let seconds = start.elapsed().as_secs_f64();
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        return Err(format!("{} {}: {}: {}", bench.name, args.join(" "), out.status, stderr.lines().last().unwrap_or("")));
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    let report = stdout.lines().rev().find_map(|l| serde_json::from_str::<Value>(l).ok().filter(Value::is_object));
    report.map(|r| (r, seconds)).ok_or_else(|| format!("{}: no JSON report on its standard output", bench.name))
}

fn main() -> ExitCode {
    let args = Args::parse();
    let dir = match std::env::current_exe() {
        Ok(exe) => exe.parent().map(Path::to_path_buf).unwrap_or_default(),
        Err(e) => {
            eprintln!("error: cannot find this executable's directory: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut reports = serde_json::Map::new();
    let mut failed = 0;
    println!("cell bench{}: {}", if args.quick { " --quick (a run check, not figures)" } else { "" }, Machine::detect().describe());
    for bench in benches() {
        match run(&dir, &bench, args.quick) {
            Ok((report, seconds)) => {
                println!(" {:<20} ok    {:>6.1} s  {}", bench.name, seconds, (bench.headline)(&report));
                reports.insert(bench.name.to_owned(), json!({ "seconds": seconds, "report": report }));
            }
            Err(e) => {
                failed += 1;
                println!(" {:<20} ERROR           {e}", bench.name);
                reports.insert(bench.name.to_owned(), json!({ "error": e }));
            }
        }
    }
    let report = json!({ "command": if args.quick { "cell bench --quick" } else { "cell bench" }, "date_utc": utc_now(), "machine": Machine::detect(), "benches": reports, "failed": failed });
    if let Some(path) = &args.out {
        if let Err(e) = std::fs::write(path, serde_json::to_string_pretty(&report).unwrap_or_default() + "\n") {
            eprintln!("error: writing {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    if args.json {
        println!("{report}");
    }
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
