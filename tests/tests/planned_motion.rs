//! A planned grasp motion executed on the simulated right arm: planned from the
//! arm's measured state around the benchmark sheet to a standard grasp, published
//! like the planner does (trajectory plus planner keepalives), tracked by the 1 kHz
//! torque loop. The measured motion stays collision-free and ends at the grasp.

use std::time::{Duration, Instant};

use cell_contract::{commander_flags, ArmCommandKind, ArmId, ArmMode, CommandSource};
use cell_system_tests::{arms_only_config, unique_cell, ArmWatch, RunningCell, TestPlanner};
use motion_planner::benchmark_scene::{scene_world, standard_grasps};
use motion_planner::grasp_selection::{evaluate_candidate, plan_grasp, planning_world};

#[test]
fn a_planned_grasp_runs_on_the_simulated_arm_and_stays_clear() {
    let dir = tempfile::tempdir().unwrap();
    let config = arms_only_config(dir.path());
    let cfg = cell_config::load_file(&config).unwrap().config;
    let name = unique_cell("planned");
    let mut cell = RunningCell::start(&name, &["--config", &config.display().to_string()]);
    cell.wait_all_running(Duration::from_secs(20));
    let right = ArmWatch::start(&name, ArmId::Right);
    let left = ArmWatch::start(&name, ArmId::Left);
    let start = right.wait_until(Duration::from_secs(5), "supervisor keepalives", |s| s.commanders & commander_flags::SUPERVISOR != 0);
    let left_q = left.wait_until(Duration::from_secs(5), "left arm state", |_| true).q;

    // The world as the planner sees it: the left arm where it is, the sheet hanging.
    let mut world = scene_world(&cfg);
    world.set_arm_configuration(ArmId::Left, &left_q);
    let settings = cfg.planner.clone();
    let goal = evaluate_candidate(&planning_world(&world, &settings), &settings, &standard_grasps()[7], &start.q).expect("grasp 7 is feasible");
    let plan = plan_grasp(&world, &settings, &goal, &start.q, None).expect("plan");
    assert!(plan.waypoints.len() >= 3);

    let mut planner = TestPlanner::new(&name, ArmId::Right);
    planner.send(42, &plan.points, Duration::ZERO);
    let began = Instant::now();
    let limit = Duration::from_secs_f64(plan.duration_s + 5.0);
    loop {
        planner.command(ArmCommandKind::Keepalive, CommandSource::Planner);
        let s = right.latest().unwrap();
        assert_eq!(s.fault_flags, 0, "faults {:?}", cell_contract::arm_faults::names(s.fault_flags).collect::<Vec<_>>());
        if s.completed_trajectory_id == 42 && s.mode == ArmMode::Holding as u32 {
            break;
        }
        assert!(began.elapsed() < limit, "the planned motion did not complete in {limit:?}");
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(300));
    let end = right.latest().unwrap();
    for j in 0..7 {
        assert!((end.q[j] - goal.q_grasp[j]).abs() < 5e-3, "joint {} ends {} rad from the grasp", j + 1, end.q[j] - goal.q_grasp[j]);
    }
    // Every measured configuration on the way is free at the nominal padding (the
    // planner's margin covers the tracking error); the hand may be in the cloth only
    // on the last approach legs.
    let states = right.snapshot();
    let moving: Vec<_> = states.iter().filter(|s| s.trajectory_id == 42 && s.mode == ArmMode::Tracking as u32).collect();
    assert!(moving.len() as f64 > plan.duration_s * 900.0, "{} states while tracking", moving.len());
    // The hand may touch the cloth only on the legs the plan allows it on.
    let distance = |a: &[f64; 7], b: &[f64; 7]| (0..7).map(|j| (a[j] - b[j]).abs()).fold(0.0, f64::max);
    let mut worst_tracking: f64 = 0.0;
    for s in &moving {
        worst_tracking = worst_tracking.max(distance(&s.q, &s.q_desired));
        let nearest = (0..plan.points.len()).min_by(|a, b| distance(&plan.points[*a].q, &s.q_desired).total_cmp(&distance(&plan.points[*b].q, &s.q_desired))).unwrap();
        let cloth = plan.edge_contacts[plan.point_edges[nearest]];
        if let Err(c) = world.check(ArmId::Right, &s.q, cloth) {
            panic!("measured configuration at tick {} collides: {c}", s.tick);
        }
    }
    println!("planned grasp: {:.2} s, {} waypoints, worst tracking error {worst_tracking:.4} rad", plan.duration_s, plan.waypoints.len());
    assert!(worst_tracking < 0.05, "{worst_tracking}");
}
