//! Where a trial's end leaves an arm that still moves: a motion or a stretch cut
//! short (a step's timeout, a failure elsewhere). Its keepalives end with the
//! trial, and the torque loop would latch `command_timeout`; instead the arm gets a
//! controlled stop. Once it holds, the stop the trial's end asked for is cleared
//! again, so the arm can be commanded (the right arm's way home). Any other latched
//! fault is left for the operator.

use cell_contract::{arm_faults, ArmId, ArmMode, ArmState};

/// What to send, as the planner role, to bring the arms to rest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RestCommand {
    Stop(ArmId),
    ClearFaults(ArmId),
}

/// The arms stopped at a trial's end, until each holds again.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArmsToRest {
    stopped: [bool; 2],
    cleared: [bool; 2],
}

fn moving(s: &ArmState) -> bool {
    s.mode == ArmMode::Tracking as u32 || s.mode == ArmMode::Stretching as u32
}

fn settling(s: &ArmState) -> bool {
    moving(s) || s.mode == ArmMode::Stopping as u32
}

impl ArmsToRest {
    /// The arms (left, right) still tracking or stretching get a stop.
    pub fn begin(arms: [Option<&ArmState>; 2], out: &mut Vec<RestCommand>) -> ArmsToRest {
        let stopped = arms.map(|s| s.is_some_and(moving));
        for arm in [ArmId::Left, ArmId::Right].into_iter().filter(|a| stopped[a.index()]) {
            out.push(RestCommand::Stop(arm));
        }
        ArmsToRest { stopped, cleared: [false; 2] }
    }

    /// Nothing was moving: nothing to wait for or to record.
    pub fn is_empty(&self) -> bool {
        self.stopped == [false; 2]
    }

    /// With the newest states: true once every stopped arm is at rest, its own
    /// stop cleared (or other faults latched). Clears go out once per arm.
    pub fn update(&mut self, arms: [Option<&ArmState>; 2], out: &mut Vec<RestCommand>) -> bool {
        let mut done = true;
        for arm in [ArmId::Left, ArmId::Right] {
            let i = arm.index();
            if !self.stopped[i] {
                continue;
            }
            match arms[i] {
                Some(s) if settling(s) => done = false,
                // Only the trial end's own stop latched: clear it, then wait for a
                // state that shows the clear.
                Some(s) if s.fault_flags == arm_faults::STOP_REQUESTED => {
                    if !std::mem::replace(&mut self.cleared[i], true) {
                        out.push(RestCommand::ClearFaults(arm));
                    }
                    done = false;
                }
                Some(_) => {}
                None => done = false,
            }
        }
        done
    }

    /// How each stopped arm ended, for the record (`arms_stopped`).
    pub fn outcomes(&self, arms: [Option<&ArmState>; 2]) -> Vec<(ArmId, String)> {
        [ArmId::Left, ArmId::Right]
            .into_iter()
            .filter(|a| self.stopped[a.index()])
            .map(|arm| {
                let outcome = match arms[arm.index()] {
                    None => "stop sent; no state since".to_owned(),
                    Some(s) if settling(s) => "stop sent; still moving".to_owned(),
                    Some(s) if s.fault_flags == 0 => "stopped; holding".to_owned(),
                    Some(s) => format!(
                        "stopped; latched faults left for the operator: {}",
                        arm_faults::names(s.fault_flags).collect::<Vec<_>>().join(", ")
                    ),
                };
                (arm, outcome)
            })
            .collect()
    }
}
