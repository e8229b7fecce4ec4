//! `cell plan`: one right-arm (or left-arm) motion in the configured world, printed
//! as JSON: the waypoints, the duration, how much of the FR3 limits it uses; or
//! why there is none.
//!
//! `--to-pose` is the Franka Hand TCP pose, either in the world
//! (`{"position":[x,y,z],"euler_xyz":[roll,pitch,yaw]}`, the convention of
//! rt_config) or in the arm's base frame (`{"O_T_EE":[16 numbers, column-major]}`).

use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use cell_config::CellConfig;
use cell_contract::ArmId;
use collision_world::{ClothContact, CollisionWorld};
use fr3_model::Joints;
use motion_planner::grasp_selection::{closest_free_ik, planning_world};
use cell_contract::transform_conversion::transform_to_isometry;
use motion_planner::plan_motion;
use nalgebra::Isometry3;
use serde_json::{json, Value};

pub struct PlanRequest {
    pub arm: ArmId,
    pub from: Option<Joints>,
    pub to_pose: String,
    /// Add the benchmark scene's hanging sheet as the cloth.
    pub sheet: bool,
}

fn numbers<const N: usize>(v: &Value, field: &str) -> anyhow::Result<[f64; N]> {
    let items = v.get(field).and_then(Value::as_array).with_context(|| format!("--to-pose: `{field}` missing or not an array of {N} numbers"))?;
    anyhow::ensure!(items.len() == N, "--to-pose: `{field}` has {} numbers, expected {N}", items.len());
    let mut out = [0.0; N];
    for (i, item) in items.iter().enumerate() {
        out[i] = item.as_f64().filter(|x| x.is_finite()).with_context(|| format!("--to-pose: `{field}[{i}]` = {item}: expected a finite number"))?;
    }
    Ok(out)
}

/// The goal as base_from_tcp.
fn goal_in_base(text: &str, world_from_base: &Isometry3<f64>) -> anyhow::Result<Isometry3<f64>> {
    let v: Value = serde_json::from_str(text).with_context(|| format!("--to-pose: not JSON: {text}"))?;
    if v.get("O_T_EE").is_some() {
        return Ok(transform_to_isometry(&numbers::<16>(&v, "O_T_EE")?));
    }
    let pose = cell_config::Pose { position: numbers(&v, "position")?, euler_xyz: numbers(&v, "euler_xyz")? };
    Ok(world_from_base.inverse() * pose.to_isometry())
}

pub fn run(cfg: &CellConfig, request: &PlanRequest) -> anyhow::Result<ExitCode> {
    let arm = request.arm;
    let mut world = if request.sheet { motion_planner::benchmark_scene::scene_world(cfg) } else { CollisionWorld::from_config(cfg) };
    let from = request.from.unwrap_or(*world.arm_configuration(arm));
    anyhow::ensure!(fr3_model::within_position_limits(&from), "--from {from:?}: outside the FR3 joint limits");
    world.set_arm_configuration(arm, &from);
    let settings = cfg.planner.clone();
    let base_from_tcp = goal_in_base(&request.to_pose, world.base(arm))?;
    let started = Instant::now();
    let checked = planning_world(&world, &settings);
    let goal = match closest_free_ik(&checked, arm, &base_from_tcp, &settings, &from, &settings.q_desired, ClothContact::Forbidden) {
        Ok(q) => q,
        Err(None) => {
            println!("{}", json!({ "error": "no IK solution inside the FR3 joint limits for --to-pose (q7 swept)" }));
            return Ok(ExitCode::FAILURE);
        }
        Err(Some(c)) => {
            println!("{}", json!({ "error": format!("every IK solution for --to-pose is in collision (the closest: {c})") }));
            return Ok(ExitCode::FAILURE);
        }
    };
    match plan_motion(&world, arm, &from, &goal, &settings) {
        Ok(plan) => {
            let out = json!({
                "arm": arm.name(),
                "goal": goal,
                "waypoints": plan.waypoints,
                "rrt_waypoints": plan.rrt_waypoints,
                "duration_s": plan.duration_s,
                "points": plan.points.len(),
                "sample_period_s": settings.sample_period_s(),
                "limit_usage": {
                    "velocity": plan.usage.velocity,
                    "acceleration": plan.usage.acceleration,
                    "jerk": plan.usage.jerk,
                },
                "limit_fraction": settings.limit_fraction,
                "collision_checks": plan.collision_checks,
                "planning_ms": started.elapsed().as_secs_f64() * 1e3,
            });
            println!("{out}");
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            println!("{}", json!({ "error": e.to_string(), "goal": goal }));
            Ok(ExitCode::FAILURE)
        }
    }
}

