//! What must hold of an arm's published states whatever else the cell suffers:
//! ticks continuous within each torque loop's life, commanded torque and torque
//! rate within the FR3's limits, no robot reflex.

use cell_contract::{arm_faults, ArmId, ArmState};
use fr3_model::limits::{DTAU_MAX, TAU_MAX};

/// Problems kept word for word; the rest are only counted.
const KEPT_PROBLEMS: usize = 20;

/// The checks, one state at a time in the order received (a long run keeps only
/// the previous state).
pub struct ArmStateCheck {
    arm: ArmId,
    prev: Option<ArmState>,
    /// Torque-loop lives seen: a tick count that starts again is a new loop.
    pub lives: usize,
    pub states: u64,
    pub problems: Vec<String>,
    pub problem_count: u64,
}

impl ArmStateCheck {
    pub fn new(arm: ArmId) -> Self {
        ArmStateCheck { arm, prev: None, lives: 0, states: 0, problems: Vec::new(), problem_count: 0 }
    }

    fn problem(&mut self, message: String) {
        self.problem_count += 1;
        if self.problems.len() < KEPT_PROBLEMS {
            self.problems.push(message);
        }
    }

    pub fn observe(&mut self, s: &ArmState) {
        let arm = self.arm.name();
        self.states += 1;
        for (j, (tau, max)) in s.tau_commanded.iter().zip(TAU_MAX).enumerate() {
            if tau.abs() > max + 1e-9 {
                self.problem(format!("{arm} arm tick {}: joint {} torque {tau:.3} Nm over {max} Nm", s.tick, j + 1));
            }
        }
        let Some(prev) = self.prev.replace(*s) else {
            self.lives = 1;
            self.reflex(s, 0);
            return;
        };
        if s.tick < prev.tick {
            self.lives += 1;
            self.reflex(s, 0);
            return;
        }
        self.reflex(s, prev.fault_flags);
        if s.tick == prev.tick {
            self.problem(format!("{arm} arm: tick {} published twice", s.tick));
            return;
        }
        let dt = (s.tick - prev.tick) as f64 * 1e-3;
        for (j, ((now, before), max)) in s.tau_commanded.iter().zip(&prev.tau_commanded).zip(DTAU_MAX).enumerate() {
            let rate = (now - before).abs() / dt;
            if rate > max * (1.0 + 1e-6) {
                self.problem(format!("{arm} arm ticks {}..{}: joint {} torque rate {rate:.1} Nm/s over {max} Nm/s", prev.tick, s.tick, j + 1));
            }
        }
    }

    /// A robot reflex, once when it appears (it stays latched).
    fn reflex(&mut self, s: &ArmState, before: u32) {
        let new = s.fault_flags & arm_faults::ROBOT_REFLEXES & !before;
        if new != 0 {
            self.problem(format!("{} arm tick {}: robot reflex {:?}", self.arm.name(), s.tick, arm_faults::names(new).collect::<Vec<_>>()));
        }
    }
}

/// Checks one arm's states in the order received, adding each violation to
/// `problems`; returns the number of torque-loop lives seen.
pub fn check_arm_states(arm: ArmId, states: &[ArmState], problems: &mut Vec<String>) -> usize {
    let mut check = ArmStateCheck::new(arm);
    states.iter().for_each(|s| check.observe(s));
    if check.problem_count > check.problems.len() as u64 {
        check.problems.push(format!("... {} problems in all", check.problem_count));
    }
    problems.extend(check.problems);
    check.lives
}
