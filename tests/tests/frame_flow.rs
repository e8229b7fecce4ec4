//! `cell up --sim` for 30 s: real samples flow camera → inference (and → this
//! test process) through iceoryx2 at >= 10 frames/s, zero-copy, without gaps.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use cell_contract::{qos::ServiceQos, FrameView, SequenceTracker};
use cell_ipc::CellNode;
use cell_system_tests::{mapping_of, unique_cell, RunningCell};

const RUN: Duration = Duration::from_secs(30);

#[test]
fn replayed_frames_reach_other_processes_zero_copy_without_gaps() {
    let name = unique_cell("flow");
    let mut cell = RunningCell::start(&name, &[]);
    let initial = cell.wait_all_running(Duration::from_secs(30));

    let node = CellNode::create(&name, "test-subscriber").unwrap();
    // Same QoS as rt_config/cell.toml: the service exists with it already.
    let subscriber = node.frame_subscriber(&ServiceQos::frame(3, 2)).unwrap();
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
    println!("camera published {}, inference received {} gaps {} rejected {}", camera.published, inference.received, inference.sequence_gaps, inference.rejected);
    assert_eq!(inference.sequence_gaps, 0, "the inference process missed frames");
    assert_eq!(inference.rejected, 0);
    assert!(inference.received as f64 >= 10.0 * RUN.as_secs_f64());
    assert_eq!(camera.restarts + inference.restarts, 0);
    assert_eq!(camera.pid, initial.as_slice()[0].pid, "no process was restarted");
}
