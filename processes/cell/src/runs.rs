//! `cell runs list [--runs-dir DIR]` and `cell runs show RUN_DIR`: the records of
//! `cell demo` read back from `trials.jsonl` (not from `report.json`, which a run
//! that stopped early never wrote), so a crashed run shows everything it recorded.

use std::path::Path;
use std::process::ExitCode;

use serde_json::{json, Value};
use trial_sequencer::RunLog;

const LOG: &str = "trials.jsonl";

/// The trials of one run's records: each trial's report, or where it stopped.
fn summarise(records: &[Value]) -> Value {
    let mut trials: Vec<Value> = Vec::new();
    for r in records {
        match r["event"].as_str() {
            Some("trial_start") => trials.push(json!({ "trial": r["trial"], "outcome": "unfinished", "last_step": null })),
            Some("step_start") => {
                if let Some(t) = trials.last_mut() {
                    t["last_step"] = r["step"].clone();
                }
            }
            Some("trial_end") => {
                if let Some(t) = trials.last_mut() {
                    *t = r["report"].clone();
                }
            }
            _ => {}
        }
    }
    let count = |o: &str| trials.iter().filter(|t| t["outcome"] == o).count();
    json!({
        "started_unix_ms": records.first().map(|r| r["unix_ms"].clone()),
        "planned_trials": records.first().map(|r| r["trials"].clone()),
        "succeeded": count("succeeded"),
        "failed": count("failed"),
        "unfinished": count("unfinished"),
        "trials": trials,
    })
}

fn read_run(dir: &Path) -> anyhow::Result<Vec<Value>> {
    let log = dir.join(LOG);
    anyhow::ensure!(log.is_file(), "{}: no {LOG} (not a run directory of `cell demo`)", dir.display());
    let records = RunLog::read(&log).map_err(anyhow::Error::msg)?;
    anyhow::ensure!(records.first().is_some_and(|r| r["event"] == "run_start"), "{}: empty, or its first record is not the run's start", log.display());
    Ok(records)
}

pub fn list(runs_dir: &Path, json_out: bool) -> anyhow::Result<ExitCode> {
    let entries = std::fs::read_dir(runs_dir).map_err(|e| anyhow::anyhow!("{}: {e} (run directories are created by `cell demo`)", runs_dir.display()))?;
    let mut dirs: Vec<_> = entries.filter_map(Result::ok).map(|e| e.path()).filter(|p| p.join(LOG).is_file()).collect();
    dirs.sort();
    let mut out = Vec::new();
    for dir in dirs {
        let entry = match read_run(&dir) {
            Ok(records) => {
                let s = summarise(&records);
                json!({ "run_dir": dir.display().to_string(), "trials": s["trials"].as_array().map_or(0, Vec::len), "succeeded": s["succeeded"], "failed": s["failed"], "unfinished": s["unfinished"] })
            }
            Err(e) => json!({ "run_dir": dir.display().to_string(), "error": format!("{e:#}") }),
        };
        out.push(entry);
    }
    if json_out {
        println!("{}", Value::Array(out));
    } else if out.is_empty() {
        println!("no runs under {}", runs_dir.display());
    } else {
        for r in &out {
            match r["error"].as_str() {
                Some(e) => println!("{}  unreadable: {e}", r["run_dir"].as_str().unwrap_or("")),
                None => println!(
                    "{}  trials {} succeeded {} failed {} unfinished {}",
                    r["run_dir"].as_str().unwrap_or(""),
                    r["trials"],
                    r["succeeded"],
                    r["failed"],
                    r["unfinished"]
                ),
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

pub fn show(run_dir: &Path, json_out: bool) -> anyhow::Result<ExitCode> {
    let records = read_run(run_dir)?;
    let s = summarise(&records);
    if json_out {
        println!("{s}");
        return Ok(ExitCode::SUCCESS);
    }
    println!("{}: {} trial(s), {} succeeded, {} failed, {} unfinished", run_dir.display(), s["trials"].as_array().map_or(0, Vec::len), s["succeeded"], s["failed"], s["unfinished"]);
    for t in s["trials"].as_array().into_iter().flatten() {
        let outcome = t["outcome"].as_str().unwrap_or("?");
        match outcome {
            "unfinished" => println!("trial {}: no end record (the run stopped during {})", t["trial"], t["last_step"].as_str().unwrap_or("its start")),
            _ => {
                println!("trial {}: {outcome}{}", t["trial"], t["reason"].as_str().map_or(String::new(), |r| format!(" ({r})")));
                for step in t["steps"].as_array().into_iter().flatten() {
                    println!(
                        "  {:<13} {:<6} {:>8.1} ms  {}",
                        step["step"].as_str().unwrap_or(""),
                        if step["ok"] == true { "ok" } else { "FAILED" },
                        step["duration_ms"].as_f64().unwrap_or(0.0),
                        step["detail"].as_str().unwrap_or("")
                    );
                }
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_that_stopped_mid_trial_shows_where() {
        let records = vec![
            json!({ "event": "run_start", "trials": 2, "unix_ms": 1 }),
            json!({ "event": "trial_start", "trial": 1 }),
            json!({ "event": "trial_end", "report": { "trial": 1, "outcome": "succeeded", "steps": [] } }),
            json!({ "event": "trial_start", "trial": 2 }),
            json!({ "event": "step_start", "trial": 2, "step": "grasp" }),
        ];
        let s = summarise(&records);
        assert_eq!((s["succeeded"].as_u64(), s["unfinished"].as_u64()), (Some(1), Some(1)));
        assert_eq!(s["trials"][1]["last_step"], "grasp");
    }

    #[test]
    fn an_empty_or_foreign_directory_is_named() {
        let dir = std::env::temp_dir().join(format!("runs-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_run(&dir).unwrap_err().to_string();
        assert!(e.contains("no trials.jsonl"), "{e}");
        std::fs::write(dir.join(LOG), "").unwrap();
        let e = read_run(&dir).unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
