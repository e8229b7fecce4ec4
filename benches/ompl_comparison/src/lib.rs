//! The benchmark scene of `motion_planner::benchmark_scene` behind a C ABI, for the
//! OMPL comparison (`compare.py`): OMPL's RRT-Connect gets our configuration check
//! as its state validity checker and our edge check as its motion validator, so
//! both planners run on identical geometry and identical checks; only the search
//! differs. Our own RRT-Connect + shortcutting is timed here, in Rust.
//!
//! Every function takes the pointer `scene_new` returned; joint arrays are 7
//! doubles. Not thread-safe (one scene per thread).

use std::time::Instant;

use cell_contract::ArmId;
use collision_world::ClothContact;
use fr3_model::limits::{Q_LOWER, Q_UPPER};
use motion_planner::benchmark_scene::{scene_world, standard_grasps, Q_BEHIND_SHEET};
use motion_planner::grasp_selection::{evaluate_candidate, planning_world};
use motion_planner::rrt_connect::{rrt_connect, RrtParams, SAMPLE_LIMIT_MARGIN_RAD};
use motion_planner::shortcut::shortcut;
use motion_planner::{MotionChecker, PlannerConfig};
use seeded_rng::SplitMix64;

pub struct Scene {
    checker: MotionChecker,
    settings: PlannerConfig,
    /// (start, goal) per standard grasp; goal = its farthest approach pose.
    problems: Vec<Option<([f64; 7], [f64; 7])>>,
}

/// The shipped cell description's benchmark scene with the planner's margin.
#[no_mangle]
pub extern "C" fn scene_new() -> *mut Scene {
    let cfg = match cell_config::load_embedded_default() {
        Ok(l) => l.config,
        Err(_) => return std::ptr::null_mut(),
    };
    let world = scene_world(&cfg);
    let settings = cfg.planner.clone();
    let checked = planning_world(&world, &settings);
    let problems = standard_grasps()
        .iter()
        .map(|g| {
            evaluate_candidate(&checked, &settings, g, &Q_BEHIND_SHEET)
                .ok()
                .map(|goal| (Q_BEHIND_SHEET, goal.approach.first().map_or(goal.q_grasp, |a| a.1)))
        })
        .collect();
    let checker = MotionChecker::new(&world, ArmId::Right, settings.clearance_margin_m);
    Box::into_raw(Box::new(Scene { checker, settings, problems }))
}

/// # Safety
/// `scene` from `scene_new`, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn scene_free(scene: *mut Scene) {
    if !scene.is_null() {
        drop(Box::from_raw(scene));
    }
}

unsafe fn joints(p: *const f64) -> [f64; 7] {
    std::array::from_fn(|j| *p.add(j))
}

/// 1 if the configuration is collision-free.
///
/// # Safety
/// Valid `scene`, `q` points to 7 doubles.
#[no_mangle]
pub unsafe extern "C" fn scene_check(scene: *const Scene, q: *const f64) -> i32 {
    i32::from((*scene).checker.check(&joints(q), ClothContact::Forbidden).is_ok())
}

/// 1 if the straight edge a → b is collision-free (checked like our planner does).
///
/// # Safety
/// Valid `scene`, `a` and `b` point to 7 doubles each.
#[no_mangle]
pub unsafe extern "C" fn scene_check_edge(scene: *const Scene, a: *const f64, b: *const f64) -> i32 {
    i32::from((*scene).checker.check_edge(&joints(a), &joints(b), ClothContact::Forbidden).is_ok())
}

/// Configurations checked so far.
///
/// # Safety
/// Valid `scene`.
#[no_mangle]
pub unsafe extern "C" fn scene_checks(scene: *const Scene) -> u64 {
    (*scene).checker.checks()
}

/// Number of standard problems (feasible or not).
///
/// # Safety
/// Valid `scene`.
#[no_mangle]
pub unsafe extern "C" fn scene_problem_count(scene: *const Scene) -> u32 {
    (*scene).problems.len() as u32
}

/// Writes start and goal of problem `index`; 0 if it has none (infeasible grasp).
///
/// # Safety
/// Valid `scene`, `start` and `goal` point to 7 writable doubles each.
#[no_mangle]
pub unsafe extern "C" fn scene_problem(scene: *const Scene, index: u32, start: *mut f64, goal: *mut f64) -> i32 {
    let scene = &*scene;
    let Some(Some((s, g))) = scene.problems.get(index as usize) else { return 0 };
    for j in 0..7 {
        *start.add(j) = s[j];
        *goal.add(j) = g[j];
    }
    1
}

/// Joint bounds our sampler uses (the FR3 limits less the sampling margin).
///
/// # Safety
/// `lower`, `upper` point to 7 writable doubles each.
#[no_mangle]
pub unsafe extern "C" fn sample_bounds(lower: *mut f64, upper: *mut f64) {
    for j in 0..7 {
        *lower.add(j) = Q_LOWER[j] + SAMPLE_LIMIT_MARGIN_RAD;
        *upper.add(j) = Q_UPPER[j] - SAMPLE_LIMIT_MARGIN_RAD;
    }
}

/// Our RRT-Connect + shortcutting on problem `index` with `seed`: writes the time
/// of the search alone and of search plus shortcutting (ms) and the waypoint
/// count; 1 on success.
///
/// # Safety
/// Valid `scene`; `search_ms`, `ms` and `waypoints` writable.
#[no_mangle]
pub unsafe extern "C" fn scene_plan(scene: *const Scene, index: u32, seed: u64, search_ms: *mut f64, ms: *mut f64, waypoints: *mut u32) -> i32 {
    let scene = &*scene;
    let Some(Some((s, g))) = scene.problems.get(index as usize) else { return 0 };
    let params = RrtParams { step_rad: scene.settings.rrt_step_rad, max_samples: scene.settings.rrt_max_samples, deadline: None };
    let mut rng = SplitMix64::new(seed);
    let started = Instant::now();
    let result = rrt_connect(s, g, &scene.checker, &params, &mut rng).map(|raw| {
        *search_ms = started.elapsed().as_secs_f64() * 1e3;
        shortcut(&raw, &scene.checker, scene.settings.shortcut_attempts, &mut rng)
    });
    *ms = started.elapsed().as_secs_f64() * 1e3;
    match result {
        Ok(path) => {
            *waypoints = path.len() as u32;
            1
        }
        Err(_) => 0,
    }
}
