//! The run log's records of `cell demo` (trial_sequencer's `trials.jsonl`) that mark
//! the task on the timeline: trial and step boundaries and outcomes, the chosen or
//! failed grasp as text, and the stretch samples as time series.

use rerun::{RecordingStream, Scalars, SeriesLines, TextLog, TextLogLevel};
use serde_json::Value;

use crate::entity_paths::{STRETCH_DISTANCE, STRETCH_FORCE, TRIAL_STEPS};
use crate::RecordingError;

/// The `event`s the recording shows; the others (candidate lists, motions, arm
/// excerpts) are in the record and, as messages, already in the recording.
pub const RECORDED_EVENTS: [&str; 7] = [
    "trial_start",
    "step_start",
    "step_end",
    "grasp_chosen",
    "grasp_failed",
    "stretch_sample",
    "trial_end",
];

pub fn is_recorded(record: &Value) -> bool {
    record["event"].as_str().is_some_and(|e| RECORDED_EVENTS.contains(&e))
}

/// A record as a line of the step log, with its level; None for records that are
/// not text (stretch samples) or not shown.
pub fn step_line(record: &Value) -> Option<(String, &'static str)> {
    let trial = record["trial"].as_u64().or_else(|| record["report"]["trial"].as_u64()).unwrap_or(0);
    let text = |v: &Value| v.as_str().unwrap_or("?").to_owned();
    Some(match record["event"].as_str()? {
        "trial_start" => (format!("trial {trial}: started"), TextLogLevel::INFO),
        "step_start" => (format!("trial {trial}: {} started", text(&record["step"])), TextLogLevel::INFO),
        "step_end" => {
            let r = &record["report"];
            let ok = r["ok"].as_bool().unwrap_or(false);
            let line = format!(
                "trial {trial}: {} {} after {:.1} ms: {}",
                text(&r["step"]),
                if ok { "ok" } else { "FAILED" },
                r["duration_ms"].as_f64().unwrap_or(0.0),
                text(&r["detail"])
            );
            (line, if ok { TextLogLevel::INFO } else { TextLogLevel::ERROR })
        }
        "grasp_chosen" => {
            let g = &record["grasp"];
            let line = format!(
                "trial {trial}: grasp chosen: candidate {} of frame {} (confidence {:.3}) at {}",
                g["candidate_rank"],
                g["frame_sequence"],
                g["confidence"].as_f64().unwrap_or(0.0),
                text(&g["holding_pose"])
            );
            (line, TextLogLevel::INFO)
        }
        "grasp_failed" => (format!("trial {trial}: no grasp: {}", record["selection"]), TextLogLevel::WARN),
        "trial_end" => {
            let r = &record["report"];
            let outcome = text(&r["outcome"]);
            let level = if outcome == "succeeded" { TextLogLevel::INFO } else { TextLogLevel::ERROR };
            match r["reason"].as_str() {
                Some(reason) => (format!("trial {trial}: {outcome} at {}: {reason}", text(&r["failed_step"])), level),
                None => (format!("trial {trial}: {outcome}"), level),
            }
        }
        _ => return None,
    })
}

/// The names of the stretch force series: static, once per recording.
pub fn log_trial_setup(rec: &RecordingStream) -> Result<(), RecordingError> {
    rec.log_static(STRETCH_FORCE, &SeriesLines::new().with_names(["left", "right"]))?;
    Ok(())
}

/// Logs a record at the recording's current time; records not shown are skipped.
pub fn log_record(rec: &RecordingStream, record: &Value) -> Result<(), RecordingError> {
    if record["event"] == "stretch_sample" {
        if let Some(d) = record["distance_m"].as_f64() {
            rec.log(STRETCH_DISTANCE, &Scalars::single(d))?;
        }
        if let Some(f) = record["force_n"].as_array().filter(|f| f.len() == 2) {
            rec.log(STRETCH_FORCE, &Scalars::new(f.iter().map(|v| v.as_f64().unwrap_or(f64::NAN))))?;
        }
        return Ok(());
    }
    if let Some((line, level)) = step_line(record) {
        rec.log(TRIAL_STEPS, &TextLog::new(line).with_level(level))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn steps_and_outcomes_read_as_lines() {
        let end = json!({ "event": "step_end", "trial": 2, "report": { "step": "grasp", "ok": false, "duration_ms": 1234.56, "detail": "planner: nothing feasible" } });
        assert_eq!(
            step_line(&end),
            Some(("trial 2: grasp FAILED after 1234.6 ms: planner: nothing feasible".into(), TextLogLevel::ERROR))
        );
        let start = json!({ "event": "step_start", "trial": 1, "step": "stretch" });
        assert_eq!(step_line(&start).unwrap().0, "trial 1: stretch started");
        let done = json!({ "event": "trial_end", "report": { "trial": 3, "outcome": "failed", "failed_step": "pick", "reason": "nothing found" } });
        assert_eq!(step_line(&done), Some(("trial 3: failed at pick: nothing found".into(), TextLogLevel::ERROR)));
        let ok = json!({ "event": "trial_end", "report": { "trial": 3, "outcome": "succeeded", "reason": null } });
        assert_eq!(step_line(&ok).unwrap().0, "trial 3: succeeded");
    }

    #[test]
    fn only_the_task_records_are_recorded() {
        assert!(is_recorded(&json!({ "event": "step_end" })));
        assert!(is_recorded(&json!({ "event": "stretch_sample" })));
        assert!(!is_recorded(&json!({ "event": "candidates" })));
        assert!(!is_recorded(&json!({ "no": "event" })));
        assert_eq!(step_line(&json!({ "event": "stretch_sample" })), None);
    }
}
