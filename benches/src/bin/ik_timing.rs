//! `ik_timing`: cost of one analytical IK call (4 solutions) and of the q7 sweep, on
//! poses from random reachable configurations, with forward kinematics measured in
//! the same run as the baseline.
//!
//!     cargo run --release -p cell_benches --bin ik_timing [-- --poses-out FILE]
//!
//! `--poses-out` also writes the poses (16 numbers of O_T_EE column-major, q7, 7 of
//! q_actual per line) for the reference C++ timing of `benches/ik_reference`.

use std::hint::black_box;
use std::time::Instant;

use cell_benches::machine::{utc_now, Machine};
use fr3_model::limits::{Q_LOWER, Q_UPPER};
use fr3_model::{ik_solutions, ik_sweep_closest, tcp_pose};
use seeded_rng::SplitMix64;
use serde_json::json;

fn poses_out() -> Option<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == "--poses-out").and_then(|i| args.get(i + 1).cloned())
}

fn main() {
    // --quick (cell bench --quick): fewer poses and rounds.
    let quick = std::env::args().any(|a| a == "--quick");
    let mut rng = SplitMix64::new(1);
    let mut hi = Q_UPPER.map(|v| v - 0.1);
    hi[3] = -0.55;
    let configs: Vec<[f64; 7]> = (0..if quick { 500 } else { 10_000 }).map(|_| rng.joints(&Q_LOWER.map(|v| v + 0.1), &hi)).collect();
    let poses: Vec<_> = configs.iter().map(|q| tcp_pose(q).to_homogeneous()).collect();
    if let Some(path) = poses_out() {
        let lines: Vec<String> = poses
            .iter()
            .zip(&configs)
            .map(|(pose, q)| pose.iter().chain(std::iter::once(&q[6])).chain(q.iter()).map(|v| format!("{v:e}")).collect::<Vec<_>>().join(" "))
            .collect();
        if let Err(e) = std::fs::write(&path, lines.join("\n") + "\n") {
            eprintln!("ik_timing: cannot write the poses to {path}: {e}");
            std::process::exit(1);
        }
    }

    let rounds = if quick { 1 } else { 20 };
    let start = Instant::now();
    for _ in 0..rounds {
        for q in &configs {
            black_box(tcp_pose(black_box(q)));
        }
    }
    let fk_ns = start.elapsed().as_nanos() as f64 / (rounds * configs.len()) as f64;

    let start = Instant::now();
    let mut solved = 0usize;
    for _ in 0..rounds {
        for (pose, q) in poses.iter().zip(&configs) {
            solved += black_box(ik_solutions(black_box(pose), q[6], q)).iter().flatten().count();
        }
    }
    let ik_ns = start.elapsed().as_nanos() as f64 / (rounds * configs.len()) as f64;

    let sweeps = if quick { 10 } else { 200 };
    let start = Instant::now();
    for (pose, q) in poses.iter().zip(&configs).take(sweeps) {
        black_box(ik_sweep_closest(pose, 0.05, q, q));
    }
    let sweep_us = start.elapsed().as_nanos() as f64 / sweeps as f64 / 1000.0;

    let report = json!({
        "command": if quick { "ik_timing --quick" } else { "ik_timing" },
        "date_utc": utc_now(),
        "machine": Machine::detect(),
        "poses": configs.len() * rounds,
        "fk_ns_per_call": fk_ns,
        "ik_ns_per_call": ik_ns,
        "ik_over_fk": ik_ns / fk_ns,
        "solutions_per_call": solved as f64 / (rounds * configs.len()) as f64,
        "sweep_q7_step_0_05_us": sweep_us,
    });
    println!("FK {fk_ns:.0} ns/call, IK (4 solutions) {ik_ns:.0} ns/call = {:.2} x FK, q7 sweep (step 0.05 rad, {} q7 values) {sweep_us:.1} us", ik_ns / fk_ns, ((Q_UPPER[6] - Q_LOWER[6]) / 0.05) as u32);
    println!("{report}");
}
