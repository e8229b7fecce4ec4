//! `cell up --sim` for 30 s: real samples flow camera → inference (and → this
//! test process) through iceoryx2 at >= 10 frames/s, zero-copy, without gaps; the
//! inference process publishes fields and candidates for every frame it takes and
//! accounts for every frame it skips.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use cell_contract::{FrameView, SequenceTracker};
use cell_ipc::CellNode;
use cell_system_tests::{mapping_of, unique_cell, RunningCell};

const RUN: Duration = Duration::from_secs(30);

#[test]
fn replayed_frames_reach_other_processes_zero_copy_without_gaps() {
    let name = unique_cell("flow");
    // The replay from the first frame: the shipped simulated camera renders the
    // table until steps i-ii have run, which `cell up` does not.
    let dir = tempfile::tempdir().unwrap();
    let config = cell_system_tests::shipped_config(dir.path(), cell_system_tests::replay_camera);
    let mut cell = RunningCell::start(&name, &["--config", config.to_str().unwrap()]);
    let initial = cell.wait_all_running(Duration::from_secs(30));

    let node = CellNode::create(&name, "test-subscriber").unwrap();
    // Same QoS as rt_config/cell.toml: the service exists with it already.
    let subscriber = node.frame_subscriber(&cell_system_tests::shipped_frame_qos()).unwrap();
    let fields = node.fields_subscriber().unwrap();
    let candidates = node.candidates_subscriber().unwrap();
    let (mut fields_frames, mut candidate_frames) = (BTreeSet::new(), BTreeSet::new());
    let listener = node.listener(&node.names().camera_frame()).unwrap();

    let mut tracker = SequenceTracker::default();
    let mut sources = BTreeSet::new();
    let mut in_shared_memory = 0u64;
    let start = Instant::now();
    while start.elapsed() < RUN {
        listener.timed_wait(|_| {}, Duration::from_millis(500)).unwrap();
        while let Some(sample) = subscriber.receive().unwrap() {
            let view = FrameView::new(sample.user_header(), sample.payload()).expect("a valid frame");
            tracker.observe(view.header.header.sequence);
            sources.insert(view.header.source.as_str().to_owned());
            // Zero-copy: the pixels are read where the camera wrote them, in a
            // /dev/shm segment mapped into this process, not in a copy.
            let mapping = mapping_of(view.rgb.as_ptr() as usize).unwrap_or_default();
            if mapping.starts_with("/dev/shm/") {
                in_shared_memory += 1;
            }
        }
        while let Some(sample) = fields.receive().unwrap() {
            let header = sample.user_header();
            header.validate(sample.payload().len()).expect("valid fields");
            assert_eq!(header.channel_count, 11, "the 6-DoF model's ten channels and LocNet's heat");
            fields_frames.insert(header.frame_sequence);
        }
        while let Some(sample) = candidates.receive().unwrap() {
            sample.validate().expect("valid candidates");
            candidate_frames.insert(sample.frame_sequence);
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    let rate = tracker.received as f64 / elapsed;
    println!("received {} frames in {elapsed:.1} s ({rate:.1}/s), gaps {}, sources {sources:?}", tracker.received, tracker.gaps);
    assert!(rate >= 10.0, "frame rate {rate:.1}/s below 10/s");
    assert_eq!(tracker.gaps, 0, "sequence gaps seen by the test subscriber");
    assert_eq!(tracker.restarts, 0);
    assert_eq!(in_shared_memory, tracker.received, "every frame read in place from /dev/shm");
    assert_eq!(sources.len(), 10, "all ten shared samples replayed: {sources:?}");

    let status = cell.status().unwrap();
    let inference = status.as_slice().iter().find(|p| p.name.as_str() == "inference").unwrap();
    let camera = status.as_slice().iter().find(|p| p.name.as_str() == "camera").unwrap();
    println!(
        "camera published {}, inference received {} ran {} skipped {} (overwritten {}) rejected {}; the test saw fields of {} frames, candidates of {}",
        camera.published, inference.received, inference.published, inference.skipped, inference.sequence_gaps, inference.rejected, fields_frames.len(), candidate_frames.len()
    );
    assert_eq!(inference.rejected, 0);
    assert!(inference.published > 0, "the inference process ran no frame");
    // Every frame the camera sent was run or counted as skipped, but for those in
    // flight: the counts travel by heartbeat (100 ms) and the supervisor's tick
    // (50 ms), and a frame may be in the model; a second of frames bounds them.
    let accounted = inference.published + inference.skipped;
    let in_flight = 15;
    assert!(accounted + in_flight >= camera.published && accounted <= camera.published, "camera {} vs ran + skipped {accounted}", camera.published);
    // A candidate list for every frame run (the last few may be in flight), and the
    // fields of the same frames (the test misses some: their queue is one deep).
    assert!(candidate_frames.len() as u64 + 5 >= inference.published, "lists seen {} of {}", candidate_frames.len(), inference.published);
    let last = *candidate_frames.last().expect("candidate lists");
    assert!(fields_frames.iter().all(|f| candidate_frames.contains(f) || *f > last), "fields without candidates");
    assert!(fields_frames.len() as f64 >= 0.5 * candidate_frames.len() as f64, "fields {} vs candidates {}", fields_frames.len(), candidate_frames.len());
    assert_eq!(camera.restarts + inference.restarts, 0);
    assert_eq!(camera.pid, initial.as_slice()[0].pid, "no process was restarted");
}
