//! Algorithm 1's retries (SPEC §1): with the holding (left) arm at `q_default`,
//! then `q_near`, then `q_far`, detect and select; fail after the last, and at once
//! when nothing was within reach at `q_default` (moving the cloth a few centimetres
//! will not bring it into reach).

use cell_config::{HoldingConfig, PlannerConfig};
use cell_contract::{ArmId, GraspCandidate, HoldingPose};
use collision_world::CollisionWorld;
use fr3_model::Joints;

use crate::grasp_selection::{select_grasp, GraspSelection};
use crate::MotionPlan;

/// What to do after a selection.
#[derive(Debug, Clone, PartialEq)]
pub enum HoldingAction {
    /// Run the chosen candidate's motion.
    Execute,
    /// Move the holding arm here (slowly), then detect and select again.
    MoveHoldingArm { step: HoldingPose, q: Joints },
    /// Give up.
    Fail(GraspFailure),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GraspFailure {
    /// No candidate within reach with the cloth held at `q_default`.
    NothingInReach,
    /// Candidates in reach, but none feasible at any holding configuration.
    NoFeasibleCandidate,
}

impl std::fmt::Display for GraspFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GraspFailure::NothingInReach => write!(f, "no candidate within reach with the cloth at q_default"),
            GraspFailure::NoFeasibleCandidate => write!(f, "no feasible candidate at q_default, q_near or q_far"),
        }
    }
}

#[derive(Debug, Clone)]
pub struct HoldingSequence {
    steps: [(HoldingPose, Joints); 3],
    current: usize,
}

impl HoldingSequence {
    pub fn new(holding: &HoldingConfig) -> Self {
        Self {
            steps: [
                (HoldingPose::Default, holding.q_default),
                (HoldingPose::Near, holding.q_near),
                (HoldingPose::Far, holding.q_far),
            ],
            current: 0,
        }
    }

    pub fn current(&self) -> (HoldingPose, Joints) {
        self.steps[self.current]
    }

    /// The next action given the selection made at the current step.
    pub fn after_selection(&mut self, selection: &GraspSelection) -> HoldingAction {
        if selection.chosen.is_some() {
            return HoldingAction::Execute;
        }
        if self.current == 0 && selection.in_reach == 0 {
            return HoldingAction::Fail(GraspFailure::NothingInReach);
        }
        if self.current + 1 < self.steps.len() {
            self.current += 1;
            let (step, q) = self.steps[self.current];
            return HoldingAction::MoveHoldingArm { step, q };
        }
        HoldingAction::Fail(GraspFailure::NoFeasibleCandidate)
    }
}

/// The outcome of [`run_algorithm1`].
#[derive(Debug, Clone)]
pub struct GraspAttempt {
    /// The holding configurations visited, in order, each with its selection.
    pub steps: Vec<(HoldingPose, GraspSelection)>,
    /// The chosen candidate's index and motion, or why there is none.
    pub result: Result<(usize, MotionPlan), GraspFailure>,
}

/// Algorithm 1 end to end with the cell's I/O behind two callbacks: `detect` gives
/// fresh candidates for the world as it is (holding arm and cloth), `move_holding`
/// moves the holding arm and returns the world afterwards (or an error that ends
/// the attempt as infeasible).
pub fn run_algorithm1(
    mut world: CollisionWorld,
    settings: &PlannerConfig,
    holding: &HoldingConfig,
    q_right: &Joints,
    mut detect: impl FnMut(HoldingPose, &CollisionWorld) -> Vec<GraspCandidate>,
    mut move_holding: impl FnMut(HoldingPose, &Joints, CollisionWorld) -> Result<CollisionWorld, String>,
) -> GraspAttempt {
    let mut sequence = HoldingSequence::new(holding);
    let mut steps = Vec::new();
    loop {
        let (step, _) = sequence.current();
        let candidates = detect(step, &world);
        let selection = select_grasp(&world, settings, &candidates, q_right);
        for v in &selection.verdicts {
            match &v.outcome {
                Ok(()) => tracing::info!(holding = step.name(), index = v.index, confidence = v.confidence, "candidate chosen"),
                Err(reason) => tracing::info!(holding = step.name(), index = v.index, confidence = v.confidence, %reason, "candidate dropped"),
            }
        }
        tracing::info!(holding = step.name(), candidates = candidates.len(), in_reach = selection.in_reach, chosen = ?selection.chosen.as_ref().map(|c| c.0), "grasp selection");
        let action = sequence.after_selection(&selection);
        let chosen = selection.chosen.as_ref().map(|(i, _, plan)| (*i, plan.clone()));
        steps.push((step, selection));
        match action {
            HoldingAction::Execute => {
                return GraspAttempt { steps, result: Ok(chosen.expect("Execute only follows a chosen candidate")) };
            }
            HoldingAction::Fail(failure) => {
                tracing::warn!(%failure, "grasp step failed");
                return GraspAttempt { steps, result: Err(failure) };
            }
            HoldingAction::MoveHoldingArm { step, q } => {
                tracing::info!(holding = step.name(), "moving the holding arm and detecting again");
                world = match move_holding(step, &q, world) {
                    Ok(w) => w,
                    Err(e) => {
                        tracing::warn!(holding = step.name(), error = %e, "holding arm move failed");
                        return GraspAttempt { steps, result: Err(GraspFailure::NoFeasibleCandidate) };
                    }
                };
                debug_assert_eq!(world.arm_configuration(ArmId::Left), &q);
            }
        }
    }
}
