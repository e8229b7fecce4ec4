//! `cell eval summary <RUN | LABEL=RUN>... [--measure competition|paper]
//! [--compare A B] [--plots DIR] [--json]`: the paper's result tables from `cell
//! demo` run directories. Each run's trials are grouped by policy (the run's
//! `report.json` names it, or `LABEL=RUN` does, e.g. for ablations) and by item;
//! a trial's grasp succeeded when its right gripper closed on the cloth, and its
//! coverage is `trial_NNN/coverage.json` (written by `cell coverage --trial`).
//! Per policy and item, and per policy overall: grasp success with its 95 % Wilson
//! interval, mean coverage over all measured trials and over successful grasps with
//! 95 % t intervals; Welch's t-test on coverage between two policies; PNG plots
//! ([`crate::eval_plots`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use serde_json::{json, Value};
use unfolding_metrics::trial_statistics::{
    mean_summary, proportion, welch_t_test, MeanSummary, Proportion,
};

/// Which area definition of SPEC §1 a coverage is read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Measure {
    Competition,
    Paper,
}

impl Measure {
    fn key(self) -> &'static str {
        match self {
            Measure::Competition => "competition",
            Measure::Paper => "paper",
        }
    }
}

pub struct SummaryRequest {
    pub runs: Vec<String>,
    pub measure: Measure,
    pub compare: Option<Vec<String>>,
    pub plots: Option<PathBuf>,
    pub json: bool,
}

/// One trial as the summary sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    pub policy: String,
    pub item: String,
    pub grasp_succeeded: bool,
    pub coverage: Option<f64>,
}

/// `LABEL=PATH` or `PATH`.
fn split_label(arg: &str) -> (Option<&str>, &Path) {
    match arg.split_once('=') {
        Some((label, path)) if !label.is_empty() && !label.contains('/') => {
            (Some(label), Path::new(path))
        }
        _ => (None, Path::new(arg)),
    }
}

/// The trials of one run directory.
pub fn read_run(arg: &str, measure: Measure) -> anyhow::Result<Vec<TrialResult>> {
    let (label, dir) = split_label(arg);
    let report_path = dir.join("report.json");
    anyhow::ensure!(
        dir.is_dir(),
        "{}: not a directory (expected a `cell demo` run directory)",
        dir.display()
    );
    anyhow::ensure!(
        report_path.is_file(),
        "{}: no report.json (expected a finished `cell demo` run directory; an interrupted run has only trials.jsonl, see `cell runs show`)",
        dir.display()
    );
    let text = std::fs::read_to_string(&report_path)
        .with_context(|| format!("reading {}", report_path.display()))?;
    let report: Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not JSON", report_path.display()))?;
    let policy = match label {
        Some(l) => l.to_owned(),
        None => report["policy"].as_str().map(str::to_owned).with_context(|| {
            format!("{}: no `policy` (a run from before policies were recorded): name it on the command line as LABEL={}", report_path.display(), dir.display())
        })?,
    };
    let trials = report["trials"]
        .as_array()
        .with_context(|| format!("{}: no `trials` array", report_path.display()))?;
    anyhow::ensure!(
        !trials.is_empty(),
        "{}: the run has no trials",
        report_path.display()
    );
    let run_item = report["item"].as_str().unwrap_or("unnamed");
    trials
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let number = t["trial"].as_u64().with_context(|| {
                format!(
                    "{}: trials[{i}] has no `trial` number",
                    report_path.display()
                )
            })?;
            let grasp_succeeded = t["steps"].as_array().is_some_and(|steps| {
                steps
                    .iter()
                    .any(|s| s["step"] == "close_gripper" && s["ok"] == true)
            });
            let coverage_path = dir.join(format!("trial_{number:03}")).join("coverage.json");
            let coverage = if coverage_path.is_file() {
                Some(read_coverage(&coverage_path, measure)?)
            } else {
                None
            };
            Ok(TrialResult {
                policy: policy.clone(),
                item: t["item"].as_str().unwrap_or(run_item).to_owned(),
                grasp_succeeded,
                coverage,
            })
        })
        .collect()
}

/// The normalised coverage of a `cell coverage --json` output.
fn read_coverage(path: &Path, measure: Measure) -> anyhow::Result<f64> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let doc: Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let value = doc[measure.key()]["coverage"].as_f64().with_context(|| {
        format!(
            "{}: no `{}.coverage` (was `cell coverage` given the item's --reference?)",
            path.display(),
            measure.key()
        )
    })?;
    anyhow::ensure!(
        value.is_finite() && value >= 0.0,
        "{}: `{}.coverage` is {value}: expected a finite value >= 0",
        path.display(),
        measure.key()
    );
    Ok(value)
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GroupSummary {
    pub trials: usize,
    pub grasp_success: Option<Proportion>,
    pub coverage: Option<MeanSummary>,
    pub coverage_successful_grasps: Option<MeanSummary>,
    /// The measured coverages, in trial order (for the plots).
    pub coverages: Vec<f64>,
}

pub fn summarise(trials: &[&TrialResult]) -> GroupSummary {
    let coverages: Vec<f64> = trials.iter().filter_map(|t| t.coverage).collect();
    let successful: Vec<f64> = trials
        .iter()
        .filter(|t| t.grasp_succeeded)
        .filter_map(|t| t.coverage)
        .collect();
    GroupSummary {
        trials: trials.len(),
        grasp_success: proportion(
            trials.iter().filter(|t| t.grasp_succeeded).count(),
            trials.len(),
        ),
        coverage: mean_summary(&coverages),
        coverage_successful_grasps: mean_summary(&successful),
        coverages,
    }
}

/// Per policy: overall and per item, policies and items in name order.
pub type Summaries = BTreeMap<String, (GroupSummary, BTreeMap<String, GroupSummary>)>;

pub fn summaries(trials: &[TrialResult]) -> Summaries {
    let mut by_policy: BTreeMap<&str, Vec<&TrialResult>> = BTreeMap::new();
    for t in trials {
        by_policy.entry(&t.policy).or_default().push(t);
    }
    by_policy
        .into_iter()
        .map(|(policy, ts)| {
            let mut by_item: BTreeMap<&str, Vec<&TrialResult>> = BTreeMap::new();
            for t in &ts {
                by_item.entry(&t.item).or_default().push(t);
            }
            let items = by_item
                .into_iter()
                .map(|(item, its)| (item.to_owned(), summarise(&its)))
                .collect();
            (policy.to_owned(), (summarise(&ts), items))
        })
        .collect()
}

fn group_json(g: &GroupSummary) -> Value {
    json!({
        "trials": g.trials,
        "grasp_success": g.grasp_success,
        "coverage": g.coverage,
        "coverage_successful_grasps": g.coverage_successful_grasps,
    })
}

/// Welch's t-test on coverage between two policies, overall and per shared item.
fn comparison(summaries: &Summaries, a: &str, b: &str) -> anyhow::Result<Value> {
    let known = || summaries.keys().cloned().collect::<Vec<_>>().join(", ");
    let (sa, ia) = summaries.get(a).with_context(|| {
        format!(
            "--compare: no policy `{a}` in the runs (they have {})",
            known()
        )
    })?;
    let (sb, ib) = summaries.get(b).with_context(|| {
        format!(
            "--compare: no policy `{b}` in the runs (they have {})",
            known()
        )
    })?;
    let per_item: serde_json::Map<String, Value> = ia
        .iter()
        .filter_map(|(item, ga)| {
            ib.get(item).map(|gb| {
                (
                    item.clone(),
                    json!(welch_t_test(&ga.coverages, &gb.coverages)),
                )
            })
        })
        .collect();
    Ok(
        json!({ "a": a, "b": b, "coverage": welch_t_test(&sa.coverages, &sb.coverages), "per_item": per_item }),
    )
}

fn percent_ci(m: &Option<MeanSummary>) -> String {
    match m {
        None => "-".to_owned(),
        Some(MeanSummary {
            mean,
            ci95: Some([lo, hi]),
            n,
            ..
        }) => format!(
            "{:.1} [{:.1}, {:.1}] (n {n})",
            100.0 * mean,
            100.0 * lo,
            100.0 * hi
        ),
        Some(MeanSummary { mean, n, .. }) => format!("{:.1} (n {n})", 100.0 * mean),
    }
}

fn print_table(summaries: &Summaries, measure: Measure) {
    println!("coverage ({} area), % with 95 % intervals", measure.key());
    println!(
        " {:<16} {:<16} {:>6} | {:<26} | {:<26} | {:<26}",
        "policy", "item", "trials", "grasp success", "coverage", "coverage, grasp succeeded"
    );
    for (policy, (overall, items)) in summaries {
        let rows = items
            .iter()
            .map(|(item, g)| (item.as_str(), g))
            .chain(std::iter::once(("(all)", overall)));
        for (item, g) in rows {
            let success = g.grasp_success.as_ref().map_or("-".to_owned(), |p| {
                format!(
                    "{}/{} = {:.0} [{:.0}, {:.0}]",
                    p.successes,
                    p.n,
                    100.0 * p.rate,
                    100.0 * p.ci95[0],
                    100.0 * p.ci95[1]
                )
            });
            println!(
                " {:<16} {:<16} {:>6} | {:<26} | {:<26} | {:<26}",
                policy,
                item,
                g.trials,
                success,
                percent_ci(&g.coverage),
                percent_ci(&g.coverage_successful_grasps)
            );
        }
    }
}

pub fn run(request: &SummaryRequest) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(!request.runs.is_empty(), "no run directories given");
    let mut trials = Vec::new();
    for run in &request.runs {
        trials.extend(read_run(run, request.measure)?);
    }
    let summaries = summaries(&trials);
    let compare = match request.compare.as_deref() {
        Some([a, b]) => Some(comparison(&summaries, a, b)?),
        Some(other) => anyhow::bail!("--compare takes two policies, got {}", other.len()),
        None => None,
    };
    let plots = match &request.plots {
        Some(dir) => crate::eval_plots::write(dir, &summaries, request.measure.key())?,
        None => Vec::new(),
    };
    if !request.json {
        print_table(&summaries, request.measure);
        if let Some(c) = &compare {
            match &c["coverage"] {
                Value::Null => println!("Welch's t-test {} vs {}: needs two or more coverages with spread on each side", c["a"], c["b"]),
                w => println!(
                    "Welch's t-test {} vs {} on coverage: difference {:.1} % [{:.1}, {:.1}], t {:.3}, df {:.1}, p {:.4}",
                    c["a"].as_str().unwrap_or(""),
                    c["b"].as_str().unwrap_or(""),
                    100.0 * w["mean_difference"].as_f64().unwrap_or(f64::NAN),
                    100.0 * w["difference_ci95"][0].as_f64().unwrap_or(f64::NAN),
                    100.0 * w["difference_ci95"][1].as_f64().unwrap_or(f64::NAN),
                    w["t"].as_f64().unwrap_or(f64::NAN),
                    w["df"].as_f64().unwrap_or(f64::NAN),
                    w["p_value"].as_f64().unwrap_or(f64::NAN)
                ),
            }
        }
        for p in &plots {
            println!("plot {}", p.display());
        }
    } else {
        let policies: serde_json::Map<String, Value> = summaries
            .iter()
            .map(|(policy, (overall, items))| {
                let items: serde_json::Map<String, Value> = items
                    .iter()
                    .map(|(i, g)| (i.clone(), group_json(g)))
                    .collect();
                (
                    policy.clone(),
                    json!({ "overall": group_json(overall), "items": items }),
                )
            })
            .collect();
        let plots: Vec<String> = plots.iter().map(|p| p.display().to_string()).collect();
        println!(
            "{}",
            json!({ "measure": request.measure.key(), "policies": policies, "compare": compare, "plots": plots })
        );
    }
    Ok(ExitCode::SUCCESS)
}
