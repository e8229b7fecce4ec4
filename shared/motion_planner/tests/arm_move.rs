//! Steps i-ii's motions in the shipped cell: a top-down grasp of the cloth on the
//! table by the right arm, the lift, and a side grasp of the hanging cloth's lowest
//! point by the left arm; each plan ends where it was asked to.

use cell_config::CellConfig;
use cell_contract::ArmId;
use collision_world::CollisionWorld;
use motion_planner::{plan_arm_move, ArmMoveGoal};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

fn config() -> CellConfig {
    cell_config::load_embedded_default().unwrap().config
}

/// A grasp frame from its approach (z) and closing (x) directions.
fn grasp(at: [f64; 3], approach: Vector3<f64>, closing: Vector3<f64>) -> Isometry3<f64> {
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[closing, approach.cross(&closing), approach]));
    Isometry3::from_parts(Translation3::new(at[0], at[1], at[2]), UnitQuaternion::from_rotation_matrix(&r))
}

fn tcp_world(cfg: &CellConfig, arm: ArmId, q: &[f64; 7]) -> Isometry3<f64> {
    let base = CollisionWorld::from_config(cfg).base(arm).to_owned();
    base * fr3_model::tcp_pose(q)
}

#[test]
fn the_right_arm_reaches_down_to_the_pile_and_up_to_the_lift() {
    let cfg = config();
    let (left, right) = (cfg.holding.q_default, cfg.arms.right.q_start);
    let world = CollisionWorld::from_config(&cfg).with_arms_at(&left, &right);
    let top = grasp([0.0, 0.0, 0.11], -Vector3::z(), Vector3::x());
    let plan = plan_arm_move(&world, &cfg.planner, ArmId::Right, &right, &ArmMoveGoal::Grasp(top), &right).unwrap_or_else(|e| panic!("{e}"));
    let end = plan.waypoints.last().unwrap();
    let tcp = tcp_world(&cfg, ArmId::Right, end);
    // The TCP goes grasp_depth_m into the pile, pointing down.
    assert!((tcp.translation.vector - Vector3::new(0.0, 0.0, 0.11 - cfg.planner.grasp_depth_m)).norm() < 1e-3, "{tcp}");
    assert!((tcp.rotation * Vector3::z() + Vector3::z()).norm() < 1e-3);
    let world = CollisionWorld::from_config(&cfg).with_arms_at(&left, end);
    let lift = plan_arm_move(&world, &cfg.planner, ArmId::Right, &right, &ArmMoveGoal::Joints(cfg.trial.pick.q_lift_right), end).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(plan.points.first().unwrap().q, right, "starts where the arm is");
    assert_eq!(*lift.waypoints.last().unwrap(), cfg.trial.pick.q_lift_right);
    let lifted = tcp_world(&cfg, ArmId::Right, &cfg.trial.pick.q_lift_right);
    assert!((lifted.translation.vector - Vector3::new(0.0, -0.20, 0.80)).norm() < 0.01, "q_lift_right holds the TCP at {}", lifted.translation.vector);
}

#[test]
fn the_left_arm_grasps_the_hanging_lowest_point_from_above_its_side() {
    let cfg = config();
    let (left, right) = (cfg.holding.q_default, cfg.trial.pick.q_lift_right);
    let world = CollisionWorld::from_config(&cfg).with_arms_at(&left, &right);
    // Horizontal from the side, the wrist comes too near the table or the base; 45
    // degrees down from the left arm's side it reaches low corners too.
    let approach = Vector3::new(0.0, -1.0, -1.0).normalize();
    for z in [0.15, 0.25, 0.35, 0.45] {
        let lowest = grasp([0.0, -0.20, z], approach, Vector3::x());
        let plan = plan_arm_move(&world, &cfg.planner, ArmId::Left, &cfg.holding.q_default, &ArmMoveGoal::Grasp(lowest), &left).unwrap_or_else(|e| panic!("z {z}: {e}"));
        let tcp = tcp_world(&cfg, ArmId::Left, plan.waypoints.last().unwrap());
        assert!((tcp.translation.vector - (Vector3::new(0.0, -0.20, z) + approach * cfg.planner.grasp_depth_m)).norm() < 1e-3, "{tcp}");
    }
}

#[test]
fn an_unreachable_grasp_says_why() {
    let cfg = config();
    let (left, right) = (cfg.holding.q_default, cfg.arms.right.q_start);
    let world = CollisionWorld::from_config(&cfg).with_arms_at(&left, &right);
    let far = grasp([0.0, 0.6, 0.1], -Vector3::z(), Vector3::x());
    let e = plan_arm_move(&world, &cfg.planner, ArmId::Right, &cfg.planner.q_desired, &ArmMoveGoal::Grasp(far), &right).unwrap_err();
    assert!(e.starts_with("out of reach: 1.0"), "{e}");
}


