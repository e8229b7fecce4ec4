//! What must hold of an arm's published states whatever else the cell suffers:
//! ticks continuous within each torque loop's life, commanded torque and torque
//! rate within the FR3's limits, no robot reflex.

use cell_contract::{arm_faults, ArmId, ArmState};
use fr3_model::limits::{DTAU_MAX, TAU_MAX};

/// Checks one arm's states in the order received, adding each violation to
/// `problems`; returns the number of torque-loop lives seen (a tick count that
/// starts again is a new loop).
pub fn check_arm_states(arm: ArmId, states: &[ArmState], problems: &mut Vec<String>) -> usize {
    let mut runs = usize::from(!states.is_empty());
    for (i, s) in states.iter().enumerate() {
        for j in 0..7 {
            if s.tau_commanded[j].abs() > TAU_MAX[j] + 1e-9 {
                problems.push(format!("{} arm tick {}: joint {} torque {:.3} Nm over {} Nm", arm.name(), s.tick, j + 1, s.tau_commanded[j], TAU_MAX[j]));
            }
        }
        if s.fault_flags & arm_faults::ROBOT_REFLEXES != 0 {
            problems.push(format!("{} arm tick {}: robot reflex {:?}", arm.name(), s.tick, arm_faults::names(s.fault_flags).collect::<Vec<_>>()));
        }
        let Some(prev) = i.checked_sub(1).map(|k| &states[k]) else { continue };
        if s.tick < prev.tick {
            runs += 1;
            continue;
        }
        if s.tick == prev.tick {
            problems.push(format!("{} arm: tick {} published twice", arm.name(), s.tick));
            continue;
        }
        let dt = (s.tick - prev.tick) as f64 * 1e-3;
        for j in 0..7 {
            let rate = (s.tau_commanded[j] - prev.tau_commanded[j]).abs() / dt;
            if rate > DTAU_MAX[j] * (1.0 + 1e-6) {
                problems.push(format!("{} arm ticks {}..{}: joint {} torque rate {rate:.1} Nm/s over {} Nm/s", arm.name(), prev.tick, s.tick, j + 1, DTAU_MAX[j]));
            }
        }
    }
    runs
}

