//! `cell candidates --dataset DIR`: replays the annotated grasps of ICRA-format
//! samples as grasp candidates on `<cell>/inference/candidates`, the way the
//! inference process publishes its detections, so the planner (Algorithm 1) can
//! run against real annotated grasps without the model. Each list holds every
//! sample's grasp, in sample order, with confidence falling by 0.01 per sample.

use std::path::Path;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use cell_contract::{GraspCandidate, GraspCandidates, MessageHeader, MAX_GRASP_CANDIDATES};
use cell_ipc::CellNode;
use iceoryx2_bb_posix::signal::SignalHandler;
use cell_contract::transform_conversion::isometry_to_transform;

/// The annotated grasps under `root`, as candidates (at most 64).
pub fn dataset_candidates(root: &Path) -> anyhow::Result<Vec<GraspCandidate>> {
    let mut out = Vec::new();
    for dir in icra_dataset::list_samples(root).map_err(|e| anyhow::anyhow!("{e}"))? {
        let sample = icra_dataset::load_sample(&dir).map_err(|e| anyhow::anyhow!("{e}"))?;
        let Some(grasp) = sample.grasp else {
            tracing::warn!(sample = sample.name, "no annotated grasp: skipped");
            continue;
        };
        let world_from_grasp = grasp.pose_in_world.to_isometry();
        let camera_from_grasp = sample.observation_start.camera_pose_in_world.to_isometry().inverse() * world_from_grasp;
        let confidence = 1.0 - 0.01 * out.len() as f64;
        out.push(GraspCandidate::new(grasp.annotation.clicked_point_frontal, confidence, isometry_to_transform(&camera_from_grasp), isometry_to_transform(&world_from_grasp), true));
        if out.len() == MAX_GRASP_CANDIDATES {
            break;
        }
    }
    anyhow::ensure!(!out.is_empty(), "{}: no sample with an annotated grasp (grasp/grasp_pose.json)", root.display());
    Ok(out)
}

/// Publishes the list every `period` until Ctrl-C, or `count` times.
pub fn run(cell: &str, root: &Path, period: Duration, count: Option<u64>) -> anyhow::Result<ExitCode> {
    let candidates = dataset_candidates(root)?;
    let node = CellNode::create(cell, &format!("candidates-{}", std::process::id()))?;
    let publisher = node.candidates_publisher().context("opening inference/candidates")?;
    tracing::info!(cell, candidates = candidates.len(), "publishing the dataset's annotated grasps as candidates");
    let mut sequence = 0u64;
    while count.is_none_or(|n| sequence < n) && !SignalHandler::termination_requested() {
        let header = MessageHeader::now(sequence);
        let mut list = GraspCandidates::new(header, sequence, header.stamp_monotonic_ns);
        for c in &candidates {
            list.push(*c);
        }
        publisher.send_copy(list).map_err(|e| anyhow::anyhow!("publishing candidates: {e:?}"))?;
        sequence += 1;
        std::thread::sleep(period);
    }
    println!("{}", serde_json::json!({ "lists": sequence, "candidates": candidates.len() }));
    Ok(ExitCode::SUCCESS)
}
