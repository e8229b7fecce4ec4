//! `cell demo [--trials N] [--item NAME] [--grasp-policy P] [--json] [--record FILE.rrd]`: the unfolding
//! task on the simulated cell. The supervisor of `cell up` runs the shipped graph
//! (replay camera on the shared real samples, the shipped grasp models, planner, two
//! simulated FR3s) and the trial runner ([`crate::trial_runner`]) runs N trials,
//! printing each step as it ends. The run directory `runs/<UTC time>/` gets the
//! append-only record (`trials.jsonl`), each trial's chosen grasp
//! (`trial_NNN/grasp_pose.json`) and result frame (`trial_NNN/observation_result/`,
//! for `cell coverage --trial`), and the report (`report.json`, with the grasp
//! policy and the item, which `cell eval summary` groups by); a summary table closes
//! the output, and with `--json` the last line is the report as one JSON object.
//! `--record` also writes the run as a Rerun recording ([`crate::recorder`]).

use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::Context;
use cell_config::{CameraSource, CellConfig};
use cell_process::ProcessArgs;
use serde_json::{json, Value};
use trial_sequencer::RunLog;

use crate::recorder::Recorder;
use crate::trial_runner::TrialRunner;
use crate::up::{supervise, Supervision};

/// What the report says about the simulation, so no figure is mistaken for a real cell's.
fn simulation_note(config: &CellConfig) -> String {
    let arms = "simulated cell: two simulated FR3 arms (rigid-body dynamics) and a spring-model cloth between the grippers once both hold it; ";
    let camera = match (config.camera.source, config.trial.pick.enabled) {
        (CameraSource::Sim, true) => {
            "steps i-ii run on the simulated camera's rendering of a kinematic cloth model (a pile on the table, hanging below the gripper that holds it); \
from the moment the cloth hangs from the left gripper alone the camera replays recorded ICRA 2024 samples (their frames do not show the simulated cloth: \
each trial's observation_result is a replayed frame, and a coverage measured on it says nothing about the simulated stretch)"
        }
        _ => {
            "the camera replays recorded ICRA 2024 samples (their frames do not show the simulated cloth: each trial's observation_result is the replayed frame, \
and a coverage measured on it says nothing about the simulated stretch); steps i-ii are not run (trial.pick.enabled = false): each trial starts with \
the cloth held by the left arm at holding.q_default"
        }
    };
    format!("{arms}{camera}; the simulated arms are restarted between trials")
}

pub fn run(args: &ProcessArgs, trials: u32, json_out: bool, runs_dir: &Path, item: &str, record: Option<&Path>) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(trials >= 1, "--trials {trials}: expected at least 1");
    anyhow::ensure!(!item.trim().is_empty(), "--item \"{item}\": expected the cloth item's name");
    let (loaded, cell) = args.load().map_err(anyhow::Error::msg)?;
    let policy = loaded.config.inference.policy;
    let model = policy.uses_model().then(|| loaded.resolve_path(&loaded.config.inference.dense_model).display().to_string());
    let started = std::time::SystemTime::now();
    // Before anything of the run exists: a path that cannot be written is the command's error.
    let recorder = record.map(|path| Recorder::start(path, &loaded.config, &cell, &format!("cell demo {}", utc_stamp(started)))).transpose()?;
    let run_dir = runs_dir.join(utc_stamp(started));
    std::fs::create_dir_all(&run_dir).with_context(|| format!("creating the run directory {}", run_dir.display()))?;
    let mut log = RunLog::open(&run_dir.join("trials.jsonl")).with_context(|| format!("opening {}", run_dir.join("trials.jsonl").display()))?;
    log.append(&json!({
        "event": "run_start", "cell": cell, "config": loaded.source, "trials": trials, "policy": policy.name(), "model": model, "item": item, "note": simulation_note(&loaded.config),
        "recording": record.map(|p| p.display().to_string()),
    }))?;
    if let Some(recorder) = &recorder {
        log.observe(recorder.record_observer());
    }
    println!("cell demo: {trials} trial(s) on the simulated cell, grasp policy {}; run directory {}", policy.name(), run_dir.display());

    let done = Arc::new(AtomicBool::new(false));
    let runner = TrialRunner::start(&loaded.config, &cell, trials, run_dir.clone(), log, done.clone())?;
    let supervised = supervise(&loaded, &cell, args, &Supervision { quiet: true, one_attempt: false, stop: Some(done) });
    let reports = runner.finish()?;
    drop(recorder);
    supervised?;

    let succeeded = reports.iter().filter(|r| r["outcome"] == "succeeded").count();
    let report = json!({
        "run_dir": run_dir.display().to_string(),
        "trials": reports,
        "succeeded": succeeded,
        "policy": policy.name(),
        "model": model,
        "item": item,
        "note": simulation_note(&loaded.config),
    });
    let path = run_dir.join("report.json");
    std::fs::write(&path, serde_json::to_string_pretty(&report)? + "\n").with_context(|| format!("writing {}", path.display()))?;
    print_summary(&report);
    if json_out {
        println!("{report}");
    }
    Ok(if reports.len() == trials as usize { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

fn print_summary(report: &Value) {
    println!("\n trial | outcome   | failed step   | pick (s) | regrasp (s) | grasp (s) | stretch (s) | total (s) | grasp / stretch");
    for t in report["trials"].as_array().into_iter().flatten() {
        let s = |key: &str| t["timing_ms"][key].as_f64().map_or("-".to_owned(), |v| format!("{:.1}", v / 1000.0));
        let grasp = &t["details"]["grasp"];
        let stretch = &t["details"]["stretch"];
        let what = match (grasp.is_object(), stretch.is_object()) {
            (true, true) => format!(
                "candidate {} at {}, {:.3} m apart",
                grasp["candidate_rank"], grasp["holding_pose"].as_str().unwrap_or("?"), stretch["final_distance_m"].as_f64().unwrap_or(0.0)
            ),
            (true, false) => format!("candidate {} at {}", grasp["candidate_rank"], grasp["holding_pose"].as_str().unwrap_or("?")),
            _ => t["reason"].as_str().unwrap_or("").chars().take(60).collect(),
        };
        println!(
            " {:>5} | {:<9} | {:<13} | {:>8} | {:>11} | {:>9} | {:>11} | {:>9} | {what}",
            t["trial"].as_u64().unwrap_or(0),
            t["outcome"].as_str().unwrap_or("?"),
            t["failed_step"].as_str().unwrap_or("-"),
            s("pick"),
            s("regrasp"),
            s("grasp"),
            s("stretch"),
            s("total")
        );
    }
    println!(
        " {} of {} succeeded; record {}/trials.jsonl\n {}",
        report["succeeded"],
        report["trials"].as_array().map_or(0, Vec::len),
        report["run_dir"].as_str().unwrap_or(""),
        report["note"].as_str().unwrap_or("")
    );
}

/// `YYYYmmddTHHMMSSZ` of a wall-clock time (UTC), a sortable directory name.
fn utc_stamp(t: std::time::SystemTime) -> String {
    let secs = t.duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + (month <= 2) as i64;
    format!("{year:04}{month:02}{day:02}T{:02}{:02}{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    #[test]
    fn run_directories_are_named_by_utc_time() {
        let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(1_797_000_000 + 3_723);
        assert_eq!(super::utc_stamp(t), "20261211T154203Z");
        assert_eq!(super::utc_stamp(std::time::UNIX_EPOCH), "19700101T000000Z");
    }
}
