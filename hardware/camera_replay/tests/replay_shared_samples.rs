use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use camera_replay::{ReplayError, ReplayOptions, ReplaySource};
use cell_contract::{FrameHeader, FrameLayout, FrameView, MessageHeader};

fn shared_samples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/icra2024")
}

fn options(dir: &Path, looping: bool) -> ReplayOptions {
    ReplayOptions {
        dir: dir.to_path_buf(),
        looping,
        cache_bytes: 512 << 20,
        fallback_depth_m: 1.0,
        layout: FrameLayout::new(2208, 1242),
    }
}

/// Collects the names of new frames until the source finishes or `limit` passes.
fn drain(source: &mut ReplaySource, want: usize) -> Result<Vec<String>, ReplayError> {
    let start = Instant::now();
    let mut names = Vec::new();
    while names.len() < want && start.elapsed() < Duration::from_secs(120) {
        match source.next_frame()? {
            Some((frame, true)) => names.push(frame.sample_name.clone()),
            _ if source.is_finished() => break,
            _ => std::thread::sleep(Duration::from_millis(2)),
        }
    }
    Ok(names)
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

#[test]
fn replays_all_shared_samples_in_order_then_loops() {
    let mut source = ReplaySource::open(options(&shared_samples(), true)).unwrap();
    let names = drain(&mut source, 12).unwrap();
    assert_eq!(names.len(), 12);
    assert_eq!(names[0], "sample_000000");
    assert_eq!(names[9], "sample_000009");
    assert_eq!(names[10], "sample_000000", "loops back to the first sample");
}

#[test]
fn a_decoded_frame_writes_a_valid_contract_frame() {
    let mut source = ReplaySource::open(options(&shared_samples(), false)).unwrap();
    let start = Instant::now();
    let frame = loop {
        if let Some((f, _)) = source.next_frame().unwrap() {
            break f;
        }
        assert!(start.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(5));
    };
    let layout = FrameLayout::new(2208, 1242);
    let mut storage = vec![0f32; layout.payload_len() / 4 + 1];
    let payload = &mut bytemuck_bytes(&mut storage)[..layout.payload_len()];
    let mut header = FrameHeader::for_layout(layout, MessageHeader::new(7, 1));
    frame.write_into(&mut header, payload);
    let view = FrameView::new(&header, payload).unwrap();
    assert_eq!(header.header.sequence, 7, "the caller's sequence is kept");
    assert_eq!(header.source.as_str(), "sample_000000");
    assert_eq!(view.rgb, &frame.rgb[..]);
    assert!(view.depth.iter().all(|d| d.is_finite() && *d > 0.2), "synthetic plane depth");
    // The camera of sample_000000 is about 1.3 m behind the cloth.
    assert!((header.world_from_camera.translation()[0] + 1.304).abs() < 1e-3);
}

fn bytemuck_bytes(v: &mut [f32]) -> &mut [u8] {
    // SAFETY: any f32 storage is valid as bytes; alignment only grows.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast::<u8>(), v.len() * 4) }
}

#[test]
fn a_bad_sample_is_skipped_and_replay_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    for name in ["sample_000000", "sample_000001", "sample_000002"] {
        copy_dir(&shared_samples().join(name), &tmp.path().join(name));
    }
    std::fs::write(tmp.path().join("sample_000001/observation_start/camera_intrinsics.json"), "{ not json").unwrap();
    let mut source = ReplaySource::open(options(tmp.path(), false)).unwrap();
    let names = drain(&mut source, 3).unwrap();
    assert_eq!(names, ["sample_000000", "sample_000002"]);
}

#[test]
fn nothing_decodable_is_an_error_not_a_hang() {
    let tmp = tempfile::tempdir().unwrap();
    copy_dir(&shared_samples().join("sample_000003"), &tmp.path().join("sample_000003"));
    let jpg = tmp.path().join("sample_000003/grasp/frontal_image_grasp.jpg");
    let bytes = std::fs::read(&jpg).unwrap();
    std::fs::write(&jpg, &bytes[..bytes.len() / 3]).unwrap();
    let mut source = ReplaySource::open(options(tmp.path(), true)).unwrap();
    let err = drain(&mut source, 1).unwrap_err();
    assert!(matches!(err, ReplayError::NothingDecodable { count: 1, .. }), "{err}");
}

#[test]
fn an_empty_or_missing_directory_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let empty = ReplaySource::open(options(tmp.path(), true)).err().unwrap().to_string();
    assert!(empty.contains("no sample directories"), "{empty}");
    let missing = ReplaySource::open(options(&tmp.path().join("nope"), true)).err().unwrap().to_string();
    assert!(missing.contains("nope"), "{missing}");
}
