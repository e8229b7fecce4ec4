//! Collision checks of configurations and of straight joint-space edges.
//!
//! An edge is checked at configurations close enough that nothing between two of
//! them can reach an obstacle: the planner's world has every capsule grown by a
//! clearance margin, and a joint step `dq` moves no point of the arm by more than
//! `sum_j |dq_j| * L_j` ([`collision_world::arm_geometry::lever_arm_bounds`]). With
//! checks at most `2 * margin / sum_j |dq_j| L_j` apart, every configuration of the
//! edge lies within `margin` of a checked one, so the edge is free at the nominal
//! padding everywhere, not only at the samples.

use std::cell::Cell;

use cell_contract::ArmId;
use collision_world::arm_geometry::lever_arm_bounds;
use collision_world::{ClothContact, Collision, CollisionWorld};
use fr3_model::Joints;

pub struct MotionChecker {
    world: CollisionWorld,
    arm: ArmId,
    lever_arms: [f64; 7],
    margin_m: f64,
    checks: Cell<u64>,
}

impl MotionChecker {
    /// Checks `arm` in `nominal` grown by `margin_m` (> 0).
    pub fn new(nominal: &CollisionWorld, arm: ArmId, margin_m: f64) -> Self {
        let padding = nominal.padding_m() + margin_m;
        Self {
            world: nominal.with_padding(padding),
            arm,
            lever_arms: lever_arm_bounds(padding),
            margin_m,
            checks: Cell::new(0),
        }
    }

    /// Configurations checked so far.
    pub fn checks(&self) -> u64 {
        self.checks.get()
    }

    pub fn check(&self, q: &Joints, cloth: ClothContact) -> Result<(), Collision> {
        self.checks.set(self.checks.get() + 1);
        self.world.check(self.arm, q, cloth)
    }

    /// Intervals an edge a → b is split into (see the module docs).
    pub fn edge_intervals(&self, a: &Joints, b: &Joints) -> usize {
        let sweep: f64 = (0..7).map(|j| (b[j] - a[j]).abs() * self.lever_arms[j]).sum();
        ((sweep / (2.0 * self.margin_m)).ceil() as usize).max(1)
    }

    /// The straight edge a → b, both ends included; the first contact on it.
    pub fn check_edge(&self, a: &Joints, b: &Joints, cloth: ClothContact) -> Result<(), Collision> {
        let n = self.edge_intervals(a, b);
        // Ends first, then bisection order: a blocked edge is usually found early.
        self.check(b, cloth)?;
        self.check(a, cloth)?;
        let mut stride = n.next_power_of_two();
        while stride > 1 {
            let half = stride / 2;
            let mut k = half;
            while k < n {
                let t = k as f64 / n as f64;
                let q: Joints = std::array::from_fn(|j| a[j] + (b[j] - a[j]) * t);
                self.check(&q, cloth)?;
                k += stride;
            }
            stride = half;
        }
        Ok(())
    }
}
