//! Plans on the shared benchmark scene, rechecked independently: collisions at
//! 1 mrad joint steps against the nominal world (no planning margin), and the
//! trajectory against the torque loop's own validator.

use arm_safety::TrajectoryCheck;
use cell_config::CellConfig;
use cell_contract::ArmId;
use collision_world::{ClothContact, CollisionWorld};
use fr3_model::Joints;
use motion_planner::benchmark_scene::{scene_world, standard_grasps, Q_BEHIND_SHEET};
use motion_planner::grasp_selection::{evaluate_candidate, plan_grasp};
use motion_planner::{plan_motion, MotionPlan, PlanError, PlannerConfig};

fn config() -> CellConfig {
    cell_config::load_embedded_default().unwrap().config
}

/// Every configuration of the planned motion at most 1 mrad (any joint) apart,
/// between consecutive trajectory samples (rest to rest on straight edges, so the
/// samples lie on the edges and the chords between them are the motion).
fn recheck_at_1_mrad(world: &CollisionWorld, plan: &MotionPlan) {
    for (k, w) in plan.points.windows(2).enumerate() {
        let cloth = plan.edge_contacts[plan.point_edges[k + 1]];
        let (a, b) = (w[0].q, w[1].q);
        let largest = (0..7).map(|j| (b[j] - a[j]).abs()).fold(0.0, f64::max);
        let n = (largest / 1e-3).ceil().max(1.0) as usize;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let q: Joints = std::array::from_fn(|j| a[j] + (b[j] - a[j]) * t);
            if let Err(c) = world.check(ArmId::Right, &q, cloth) {
                panic!("sample {k} at t = {t:.4}: {c}");
            }
        }
    }
    for (i, p) in plan.points.iter().enumerate() {
        assert!(fr3_model::within_position_limits(&p.q), "point {i} outside the joint limits");
    }
}

#[test]
fn standard_grasps_plan_collision_free_and_pass_the_torque_loop_check() {
    let cfg = config();
    let world = scene_world(&cfg);
    assert!(world.cloth().len() > 100, "the sheet is an obstacle: {}", world.cloth().len());
    let settings = cfg.planner.clone();
    let mut planned = 0;
    for (i, grasp) in standard_grasps().iter().enumerate() {
        let Ok(goal) = evaluate_candidate(&world, &settings, grasp, &Q_BEHIND_SHEET) else { continue };
        let plan = match plan_grasp(&world, &settings, &goal, &Q_BEHIND_SHEET, None) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("grasp {i}: {e}");
                continue;
            }
        };
        planned += 1;
        // The path around the sheet is not a straight line: RRT-Connect did work.
        assert!(plan.rrt_waypoints > 2, "grasp {i}");
        assert_eq!(plan.waypoints.first(), Some(&Q_BEHIND_SHEET));
        assert_eq!(plan.waypoints.last(), Some(&goal.q_grasp));
        // Only the last leg, into the grasp, may touch the cloth.
        assert_eq!(plan.edge_contacts.iter().filter(|c| **c == ClothContact::HandAllowed).count(), 1);
        assert_eq!(plan.edge_contacts.last(), Some(&ClothContact::HandAllowed));
        recheck_at_1_mrad(&world, &plan);
        TrajectoryCheck::default().check(&plan.points, &Q_BEHIND_SHEET, &[0.0; 7]).unwrap_or_else(|r| panic!("grasp {i}: {r}"));
        assert!(plan.usage.velocity <= settings.limit_fraction + 1e-6, "{:?}", plan.usage);
        // Not slower than quintic time laws on the same waypoints (their nominal
        // durations, before any slow-down near joint limits).
        let quintic = motion_planner::time_parameterization::quintic_duration_s(&plan.waypoints, settings.limit_fraction);
        assert!(plan.duration_s < quintic, "grasp {i}: {} s vs quintic {quintic} s", plan.duration_s);
        // The last point is the grasp, reached exactly.
        let last = plan.points.last().unwrap();
        assert!((0..7).all(|j| (last.q[j] - goal.q_grasp[j]).abs() < 1e-12), "{:?}", last.q);
        let tcp = world.base(ArmId::Right) * fr3_model::tcp_pose(&last.q);
        assert!((tcp.translation.vector - goal.world_from_tcp.translation.vector).norm() < 1e-6);
    }
    assert!(planned >= 15, "only {planned} of 20 standard grasps planned");
}

#[test]
fn the_same_seed_plans_the_same_path_and_a_blocked_goal_is_reported() {
    let cfg = config();
    let world = scene_world(&cfg);
    let settings = cfg.planner.clone();
    let goal = evaluate_candidate(&world, &settings, &standard_grasps()[3], &Q_BEHIND_SHEET).unwrap();
    let a = plan_grasp(&world, &settings, &goal, &Q_BEHIND_SHEET, None).unwrap();
    let b = plan_grasp(&world, &settings, &goal, &Q_BEHIND_SHEET, None).unwrap();
    assert_eq!(a.waypoints, b.waypoints);

    // A goal with the hand in the table.
    let into_table = [0.6, 1.7, 0.0, -0.3, 0.0, 1.5, 0.785];
    match plan_motion(&world, ArmId::Right, &Q_BEHIND_SHEET, &into_table, &settings) {
        Err(PlanError::GoalInCollision(c)) => assert!(c.to_string().contains("table"), "{c}"),
        other => panic!("{other:?}"),
    }
    // Too few samples to get around the sheet.
    let few = PlannerConfig { rrt_max_samples: 10, ..settings.clone() };
    match plan_grasp(&world, &few, &goal, &Q_BEHIND_SHEET, None) {
        Err(PlanError::NoPath(e)) => assert!(e.to_string().contains("10 samples"), "{e}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_move_next_to_a_joint_limit_is_slowed_to_its_velocity_limit() {
    let cfg = config();
    let world = CollisionWorld::from_config(&cfg);
    let settings = PlannerConfig { limit_fraction: 1.0, ..cfg.planner.clone() };
    let from = cfg.arms.right.q_start;
    // Joint 1 close to its upper limit 2.7437: the FR3 allows at most
    // -0.3 + sqrt(12 (2.7501 - q)) rad/s there, 0.21 rad/s at the goal.
    let mut to = from;
    to[0] = 2.74;
    let plan = plan_motion(&world, ArmId::Right, &from, &to, &settings).unwrap();
    TrajectoryCheck::default().check(&plan.points, &from, &[0.0; 7]).unwrap();
    assert!(plan.usage.velocity <= 1.0 + 1e-6, "{:?}", plan.usage);
    let nominal = motion_planner::time_parameterization::nominal_duration_s(&plan.waypoints, 1.0, 0.01, &TrajectoryCheck::default());
    assert!(plan.duration_s > nominal * 1.2, "{} vs nominal {nominal}", plan.duration_s);
}
