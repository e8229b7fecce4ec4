//! `planner_timing`: the planner's costs on the shared benchmark scene
//! (`motion_planner::benchmark_scene`: the left arm holding a 40 x 55 cm sheet, the
//! right arm behind it): one collision check of a configuration, Algorithm 1's
//! filtering of 64 candidates with a 5-degree q7 sweep, and RRT-Connect (with
//! shortcutting and timing) to the approach pose of the 20 standard grasps. Forward
//! kinematics is measured in the same run as the baseline.
//!
//!     cargo run --release -p cell_benches --bin planner_timing

use std::hint::black_box;
use std::time::Instant;

use cell_benches::machine::{utc_now, Machine};
use cell_contract::ArmId;
use collision_world::ClothContact;
use fr3_model::limits::{Q_LOWER, Q_UPPER};
use motion_planner::benchmark_scene::{scene_world, standard_grasps, Q_BEHIND_SHEET};
use motion_planner::grasp_selection::{evaluate_candidate, planning_world};
use motion_planner::plan_motion;
use seeded_rng::SplitMix64;
use serde_json::json;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    // --quick (cell bench --quick): fewer configurations, rounds and goals.
    let quick = std::env::args().any(|a| a == "--quick");
    let cfg = cell_config::load_embedded_default().expect("embedded config").config;
    let world = scene_world(&cfg);
    let mut settings = cfg.planner.clone();
    let mut rng = SplitMix64::new(5);
    let configs: Vec<[f64; 7]> = (0..if quick { 500 } else { 20_000 }).map(|_| rng.joints(&Q_LOWER, &Q_UPPER)).collect();

    let start = Instant::now();
    for q in &configs {
        black_box(fr3_model::forward_kinematics(black_box(q)));
    }
    let fk_ns = start.elapsed().as_nanos() as f64 / configs.len() as f64;

    let start = Instant::now();
    let mut free = 0usize;
    for q in &configs {
        free += usize::from(black_box(world.check(ArmId::Right, black_box(q), ClothContact::Forbidden)).is_ok());
    }
    let check_ns = start.elapsed().as_nanos() as f64 / configs.len() as f64;

    // 64 candidates: the 20 standard grasps and jittered copies of them.
    settings.q7_step_rad = 5f64.to_radians();
    let grasps = standard_grasps();
    let candidates: Vec<_> = (0..64)
        .map(|i| {
            let g = grasps[i % grasps.len()];
            let jitter = nalgebra::Translation3::new(0.0, rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02));
            jitter * g
        })
        .collect();
    let checked = planning_world(&world, &settings);
    let rounds = if quick { 1 } else { 5 };
    let mut feasible = 0;
    let start = Instant::now();
    for _ in 0..rounds {
        feasible = candidates.iter().filter(|c| evaluate_candidate(&checked, &settings, c, &Q_BEHIND_SHEET).is_ok()).count();
    }
    let filter_ms = start.elapsed().as_secs_f64() * 1e3 / rounds as f64;

    // RRT-Connect to the farthest approach pose of each standard grasp.
    let settings = cfg.planner.clone();
    let mut times = Vec::new();
    let mut checks = Vec::new();
    let (mut motion_s, mut quintic_s) = (0.0, 0.0);
    let mut failures = Vec::new();
    for (i, g) in grasps.iter().enumerate().take(if quick { 3 } else { grasps.len() }) {
        let Ok(goal) = evaluate_candidate(&checked, &settings, g, &Q_BEHIND_SHEET) else {
            failures.push(format!("grasp {i}: infeasible"));
            continue;
        };
        let target = goal.approach.first().map_or(goal.q_grasp, |a| a.1);
        let start = Instant::now();
        match plan_motion(&world, ArmId::Right, &Q_BEHIND_SHEET, &target, &settings) {
            Ok(plan) => {
                times.push(start.elapsed().as_secs_f64() * 1e3);
                checks.push(plan.collision_checks as f64);
                motion_s += plan.duration_s;
                quintic_s += motion_planner::time_parameterization::quintic_duration_s(&plan.waypoints, settings.limit_fraction);
            }
            Err(e) => failures.push(format!("grasp {i}: {e}")),
        }
    }
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let (median, p95) = if sorted.is_empty() { (f64::NAN, f64::NAN) } else { (percentile(&sorted, 0.5), percentile(&sorted, 0.95)) };
    let report = json!({
        "command": if quick { "planner_timing --quick" } else { "planner_timing" },
        "date_utc": utc_now(),
        "machine": Machine::detect(),
        "cloth_spheres": world.cloth().len(),
        "fk_ns_per_call": fk_ns,
        "collision_check_ns": check_ns,
        "collision_check_over_fk": check_ns / fk_ns,
        "random_configurations_free": free as f64 / configs.len() as f64,
        "filter_64_candidates_q7_5deg_ms": filter_ms,
        "feasible_of_64": feasible,
        "rrt_goals_planned": times.len(),
        "rrt_median_ms": median,
        "rrt_p95_ms": p95,
        "rrt_max_ms": sorted.last(),
        "rrt_mean_collision_checks": checks.iter().sum::<f64>() / checks.len().max(1) as f64,
        "mean_motion_duration_s": motion_s / times.len().max(1) as f64,
        "mean_quintic_duration_s_same_waypoints": quintic_s / times.len().max(1) as f64,
        "failures": failures,
    });
    println!(
        "collision check {check_ns:.0} ns/configuration = {:.1} x FK ({fk_ns:.0} ns); 64 candidates (q7 step 5 deg) filtered in {filter_ms:.1} ms, {feasible} feasible; RRT-Connect over {} goals: median {median:.1} ms, p95 {p95:.1} ms; motions {:.2} s on average (quintic stops at the same waypoints: {:.2} s)",
        check_ns / fk_ns,
        times.len(),
        motion_s / times.len().max(1) as f64,
        quintic_s / times.len().max(1) as f64,
    );
    println!("{report}");
}
