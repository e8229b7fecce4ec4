//! A trial that ends mid-motion: the moving arms are stopped, the trial end's own
//! stop is cleared once they hold, and any other fault stays latched.

use cell_contract::{arm_faults, ArmId, ArmMode, ArmState};
use trial_sequencer::{ArmsToRest, RestCommand};

fn arm(mode: ArmMode, faults: u32) -> ArmState {
    let mut s = ArmState::zeroed();
    s.mode = mode as u32;
    s.fault_flags = faults;
    s
}

#[test]
fn a_stretch_cut_short_stops_both_arms_then_clears_their_stops() {
    let stretching = arm(ArmMode::Stretching, 0);
    let mut out = Vec::new();
    let mut rest = ArmsToRest::begin([Some(&stretching), Some(&stretching)], &mut out);
    assert_eq!(out, [RestCommand::Stop(ArmId::Left), RestCommand::Stop(ArmId::Right)]);
    out.clear();
    let stopping = arm(ArmMode::Stopping, arm_faults::STOP_REQUESTED);
    assert!(!rest.update([Some(&stopping), Some(&stopping)], &mut out));
    assert!(out.is_empty(), "no clear while the arm still decelerates (the torque loop refuses it)");
    // At rest with its stop latched: one clear per arm, however often the state repeats.
    let stopped = arm(ArmMode::Faulted, arm_faults::STOP_REQUESTED);
    assert!(!rest.update([Some(&stopped), Some(&stopping)], &mut out));
    assert!(!rest.update([Some(&stopped), Some(&stopped)], &mut out));
    assert!(!rest.update([Some(&stopped), Some(&stopped)], &mut out));
    assert_eq!(out, [RestCommand::ClearFaults(ArmId::Left), RestCommand::ClearFaults(ArmId::Right)]);
    let holding = arm(ArmMode::Holding, 0);
    assert!(
        !rest.update([Some(&holding), Some(&stopped)], &mut out),
        "the right arm's clear is not in its state yet"
    );
    assert!(rest.update([Some(&holding), Some(&holding)], &mut out));
    assert_eq!(out.len(), 2);
    assert_eq!(
        rest.outcomes([Some(&holding), Some(&holding)]),
        [(ArmId::Left, "stopped; holding".to_owned()), (ArmId::Right, "stopped; holding".to_owned())]
    );
}

#[test]
fn only_moving_arms_are_stopped_and_other_faults_stay_for_the_operator() {
    let (holding, tracking) = (arm(ArmMode::Holding, 0), arm(ArmMode::Tracking, 0));
    let mut out = Vec::new();
    let mut rest = ArmsToRest::begin([Some(&holding), Some(&tracking)], &mut out);
    assert_eq!(out, [RestCommand::Stop(ArmId::Right)]);
    out.clear();
    // The right arm's stop met a tracking error: it is not the trial end's to clear.
    let faulted = arm(ArmMode::Faulted, arm_faults::STOP_REQUESTED | arm_faults::TRACKING_ERROR);
    assert!(rest.update([Some(&holding), Some(&faulted)], &mut out));
    assert!(out.is_empty());
    let outcomes = rest.outcomes([Some(&holding), Some(&faulted)]);
    assert_eq!(outcomes.len(), 1);
    assert_eq!(outcomes[0].0, ArmId::Right);
    assert!(
        outcomes[0].1.contains("left for the operator") && outcomes[0].1.contains("tracking_error"),
        "{outcomes:?}"
    );
}

#[test]
fn nothing_moving_is_nothing_to_do_and_a_silent_arm_is_waited_for() {
    let holding = arm(ArmMode::Holding, 0);
    let mut out = Vec::new();
    assert!(ArmsToRest::begin([Some(&holding), None], &mut out).is_empty());
    assert!(out.is_empty());
    let stretching = arm(ArmMode::Stretching, 0);
    let mut rest = ArmsToRest::begin([Some(&stretching), None], &mut out);
    assert!(!rest.is_empty());
    assert!(!rest.update([None, None], &mut out), "no state of the stopped arm yet");
    assert_eq!(rest.outcomes([None, None]), [(ArmId::Left, "stop sent; no state since".to_owned())]);
    assert_eq!(rest.outcomes([Some(&stretching), None])[0].1, "stop sent; still moving");
}
