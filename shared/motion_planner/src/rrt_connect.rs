//! RRT-Connect (Kuffner & LaValle 2000) in the FR3's joint space: two trees, one
//! from the start and one from the goal, each extended toward random samples and
//! greedily toward the other tree's newest node until they meet.

use std::time::Instant;

use collision_world::ClothContact;
use fr3_model::limits::{Q_LOWER, Q_UPPER};
use fr3_model::Joints;
use seeded_rng::SplitMix64;

use crate::MotionChecker;

/// Samples stay this far inside the joint limits: near a limit the FR3's
/// position-dependent velocity limit falls to zero.
pub const SAMPLE_LIMIT_MARGIN_RAD: f64 = 0.05;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtParams {
    /// Largest joint step (any joint) of one extension, radians.
    pub step_rad: f64,
    pub max_samples: u32,
    /// Gives up when this instant has passed (checked every sample).
    pub deadline: Option<Instant>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum RrtFailure {
    /// Not found within `max_samples`; tree sizes given.
    Exhausted { samples: u32, start_tree: usize, goal_tree: usize },
    /// The deadline passed after `samples` samples.
    OutOfTime { samples: u32 },
}

impl std::fmt::Display for RrtFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RrtFailure::Exhausted { samples, start_tree, goal_tree } => write!(
                f,
                "RRT-Connect found no path in {samples} samples (trees of {start_tree} and {goal_tree} configurations)"
            ),
            RrtFailure::OutOfTime { samples } => write!(f, "RRT-Connect ran out of time after {samples} samples"),
        }
    }
}

struct Tree {
    nodes: Vec<Joints>,
    parents: Vec<usize>,
}

enum Extension {
    Reached(usize),
    Advanced(usize),
    Trapped,
}

impl Tree {
    fn new(root: Joints) -> Self {
        Self { nodes: vec![root], parents: vec![usize::MAX] }
    }

    fn nearest(&self, q: &Joints) -> usize {
        let mut best = (0, f64::INFINITY);
        for (i, n) in self.nodes.iter().enumerate() {
            let d: f64 = (0..7).map(|j| (n[j] - q[j]) * (n[j] - q[j])).sum();
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    }

    /// Path from the root to node `i`.
    fn path_to(&self, mut i: usize) -> Vec<Joints> {
        let mut path = Vec::new();
        while i != usize::MAX {
            path.push(self.nodes[i]);
            i = self.parents[i];
        }
        path.reverse();
        path
    }

    fn extend(&mut self, target: &Joints, params: &RrtParams, checker: &MotionChecker) -> Extension {
        let near = self.nearest(target);
        let from = self.nodes[near];
        let largest = (0..7).map(|j| (target[j] - from[j]).abs()).fold(0.0, f64::max);
        let reached = largest <= params.step_rad;
        let scale = if reached { 1.0 } else { params.step_rad / largest };
        let q: Joints = std::array::from_fn(|j| from[j] + (target[j] - from[j]) * scale);
        if checker.check_edge(&from, &q, ClothContact::Forbidden).is_err() {
            return Extension::Trapped;
        }
        self.nodes.push(q);
        self.parents.push(near);
        let i = self.nodes.len() - 1;
        if reached {
            Extension::Reached(i)
        } else {
            Extension::Advanced(i)
        }
    }

    fn connect(&mut self, target: &Joints, params: &RrtParams, checker: &MotionChecker) -> Extension {
        loop {
            match self.extend(target, params, checker) {
                Extension::Advanced(_) => continue,
                other => return other,
            }
        }
    }
}

/// A collision-free path start → goal (both ends included; both must be free).
pub fn rrt_connect(
    start: &Joints,
    goal: &Joints,
    checker: &MotionChecker,
    params: &RrtParams,
    rng: &mut SplitMix64,
) -> Result<Vec<Joints>, RrtFailure> {
    if checker.check_edge(start, goal, ClothContact::Forbidden).is_ok() {
        return Ok(vec![*start, *goal]);
    }
    let lo: Joints = std::array::from_fn(|j| Q_LOWER[j] + SAMPLE_LIMIT_MARGIN_RAD);
    let hi: Joints = std::array::from_fn(|j| Q_UPPER[j] - SAMPLE_LIMIT_MARGIN_RAD);
    let mut a = Tree::new(*start);
    let mut b = Tree::new(*goal);
    let mut a_is_start = true;
    for k in 0..params.max_samples {
        if params.deadline.is_some_and(|d| Instant::now() >= d) {
            return Err(RrtFailure::OutOfTime { samples: k });
        }
        let sample = rng.joints(&lo, &hi);
        if let Extension::Advanced(i) | Extension::Reached(i) = a.extend(&sample, params, checker) {
            let newest = a.nodes[i];
            if let Extension::Reached(k) = b.connect(&newest, params, checker) {
                let (start_tree, goal_tree, ia, ib) = if a_is_start { (&a, &b, i, k) } else { (&b, &a, k, i) };
                let mut path = start_tree.path_to(ia);
                let mut back = goal_tree.path_to(ib);
                back.reverse();
                // Both halves end in the same configuration.
                path.extend(back.into_iter().skip(1));
                return Ok(path);
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    let (s, g) = if a_is_start { (a.nodes.len(), b.nodes.len()) } else { (b.nodes.len(), a.nodes.len()) };
    Err(RrtFailure::Exhausted { samples: params.max_samples, start_tree: s, goal_tree: g })
}
