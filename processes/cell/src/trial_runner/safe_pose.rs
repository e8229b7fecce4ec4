//! Where a trial leaves the arms: what still moves at its end is stopped
//! ([`ArmsToRest`]), and after a failed trial the right arm goes home.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use cell_config::CellConfig;
use cell_contract::{ArmCommand, ArmCommandKind, ArmId, ArmMode, CommandSource, MessageHeader};
use serde_json::json;
use trial_sequencer::{ArmsToRest, RestCommand, RunLog};

use super::{observe_arms, Ports, Seen, TICK};
use crate::trial_arm_moves::TrialArmMoves;

/// The right arm's way home after a failed trial, planning and motion.
const SAFE_POSE_TIMEOUT: Duration = Duration::from_secs(30);
/// The right arm counts as home within this, per joint, radians.
const AT_HOME_RAD: f64 = 0.02;
/// At most this for a controlled stop and the clear after it.
const REST_TIMEOUT: Duration = Duration::from_secs(5);

/// At a trial's end: an arm still tracking or stretching is stopped before its
/// keepalives run out, and its stop cleared once it holds ([`ArmsToRest`]). The
/// record's `arms_stopped` says how each ended.
pub(super) fn arms_to_rest(ports: &Ports, seen: &mut Seen, moves: &mut TrialArmMoves, trial: u64, log: &mut RunLog) -> anyhow::Result<()> {
    moves.abandon();
    observe_arms(ports, seen)?;
    let mut commands = Vec::new();
    let mut rest = ArmsToRest::begin([seen.arms[0].as_ref(), seen.arms[1].as_ref()], &mut commands);
    if rest.is_empty() {
        return Ok(());
    }
    let deadline = Instant::now() + REST_TIMEOUT;
    loop {
        for command in commands.drain(..) {
            match command {
                RestCommand::Stop(arm) => send(ports, seen, arm, ArmCommandKind::Stop)?,
                RestCommand::ClearFaults(arm) => send(ports, seen, arm, ArmCommandKind::ClearFaults)?,
            }
        }
        std::thread::sleep(TICK);
        observe_arms(ports, seen)?;
        if rest.update([seen.arms[0].as_ref(), seen.arms[1].as_ref()], &mut commands) || Instant::now() > deadline {
            break;
        }
    }
    let mut outcomes = serde_json::Map::new();
    for (arm, outcome) in rest.outcomes([seen.arms[0].as_ref(), seen.arms[1].as_ref()]) {
        println!("trial {trial}: {} arm stopped at the trial's end: {outcome}", arm.name());
        outcomes.insert(arm.name().to_owned(), outcome.into());
    }
    log.append(&json!({ "event": "arms_stopped", "trial": trial, "arms": outcomes }))?;
    Ok(())
}

fn send(ports: &Ports, seen: &mut Seen, arm: ArmId, kind: ArmCommandKind) -> anyhow::Result<()> {
    seen.sequence += 1;
    let command = ArmCommand::new(MessageHeader::now(seen.sequence), kind, CommandSource::Planner);
    ports.commands[arm.index()]
        .send_copy(command)
        .map_err(|e| anyhow::anyhow!("sending {kind:?} to the {} arm: {e:?}", arm.name()))?;
    Ok(())
}

/// After a failed trial the right arm goes back to its home (`q_start`), clear of
/// the cloth, the table and the camera's view; the left arm holds on (it may hold
/// the cloth). A faulted arm is left as it is: it needs an operator's clear first.
pub(super) fn right_arm_home(
    config: &CellConfig,
    ports: &Ports,
    seen: &mut Seen,
    moves: &mut TrialArmMoves,
    trial: u64,
    log: &mut RunLog,
    stop: &AtomicBool,
) -> anyhow::Result<()> {
    let home = config.arms.right.q_start;
    let deadline = Instant::now() + SAFE_POSE_TIMEOUT;
    // A motion the trial stopped ends first: the torque loop takes a new one only while it holds.
    let outcome = loop {
        observe_arms(ports, seen)?;
        match seen.arms[ArmId::Right.index()] {
            Some(s) if s.fault_flags != 0 => break "not moved: the right arm has latched faults".to_owned(),
            Some(s) if (0..7).all(|j| (s.q[j] - home[j]).abs() < AT_HOME_RAD) => break "already home".to_owned(),
            Some(s) if s.mode == ArmMode::Holding as u32 => break move_home(ports, seen, moves, trial, &home, deadline, stop)?,
            _ if Instant::now() > deadline || stop.load(Ordering::Acquire) => break "not moved: the right arm did not come to hold".to_owned(),
            _ => std::thread::sleep(TICK),
        }
    };
    println!("trial {trial}: right arm home: {outcome}");
    log.append(&json!({ "event": "safe_pose", "trial": trial, "arm": "right", "pose": "arms.right.q_start", "outcome": outcome }))?;
    Ok(())
}

fn move_home(
    ports: &Ports,
    seen: &mut Seen,
    moves: &mut TrialArmMoves,
    trial: u64,
    home: &[f64; 7],
    deadline: Instant,
    stop: &AtomicBool,
) -> anyhow::Result<String> {
    // Beyond the trial's own request ids (trial << 32 counting up).
    let request = (trial << 32) | 0xffff_ffff;
    moves.start(
        request,
        ArmId::Right,
        &trial_sequencer::MoveGoal::Joints(*home),
        &seen.arms,
        &ports.trajectories,
        &ports.commands,
    );
    loop {
        observe_arms(ports, seen)?;
        moves.tick(&seen.arms, &ports.commands);
        match moves.report().map(|r| &r.state) {
            Some(trial_sequencer::MotionState::Reached) => return Ok("reached".into()),
            Some(trial_sequencer::MotionState::Failed(reason)) => return Ok(format!("not reached: {reason}")),
            _ if Instant::now() > deadline || stop.load(Ordering::Acquire) => {
                moves.abandon();
                send(ports, seen, ArmId::Right, ArmCommandKind::Stop)?;
                return Ok(format!("not reached within {SAFE_POSE_TIMEOUT:?}; stopped"));
            }
            _ => std::thread::sleep(TICK),
        }
    }
}
