//! Times the inference process's detection, frame to world-frame candidates, on the
//! shared sample_000005 (its real image, robot-aware crop, camera and arm poses, a
//! flat depth at the annotated grasp's distance):
//!
//!     cargo run --release -p cell_benches --bin detection_timing -- \
//!         DENSE.onnx LOCNET.onnx [FRAMES] [THREADS] [--json]
//!
//! Prints each stage's median and worst over FRAMES frames (20 by default) after
//! one warm-up frame, and the share of the frame spent outside the two ONNX
//! Runtime sessions (what this code adds to the bare models); with `--json` also
//! the figures as one JSON object on the last line.

use std::path::Path;
use std::time::Duration;

use grasp_detection::{CameraFrame, DetectionTimings, DetectorOptions, GraspDetector};
use cell_benches::machine::{utc_now, Machine};
use grasp_inference::{PipelineOptions, Runtime, SessionOptions};
use nalgebra::Point3;
use serde_json::json;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let all: Vec<String> = std::env::args().skip(1).collect();
    let json_out = all.iter().any(|a| a == "--json");
    let args: Vec<String> = all.into_iter().filter(|a| a != "--json").collect();
    if args.len() < 2 {
        return Err("usage: detection_timing DENSE.onnx LOCNET.onnx [FRAMES] [THREADS] [--json]".into());
    }
    let frames: usize = args.get(2).map_or(Ok(20), |s| s.parse())?;
    let threads: Option<usize> = args.get(3).map(|s| s.parse()).transpose()?;
    let sample_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/icra2024/sample_000005");
    let sample = icra_dataset::load_sample(&sample_dir)?;
    let (image, _) = icra_dataset::load_left_image(&sample)?;
    let o = &sample.observation_start;
    let depth_m = sample.grasp_surface_point_camera().map_or(1.0, |p| p.z) as f32;
    let depth = vec![depth_m; (image.width * image.height) as usize];
    let k = &o.intrinsics;
    let frame = CameraFrame {
        rgb: &image.data,
        depth: &depth,
        width: image.width as usize,
        height: image.height as usize,
        intrinsics: cell_contract::CameraIntrinsics { fx: k.fx, fy: k.fy, cx: k.cx, cy: k.cy },
        world_from_camera: o.camera_pose_in_world.to_isometry(),
        left_base: Point3::from(o.arm_left_pose_in_world.position),
        right_base: Point3::from(o.arm_right_pose_in_world.position),
        left_tcp: Point3::from(o.arm_left_tcp_pose_in_world.position),
        depth_measured: false,
    };
    let runtime = Runtime::load(None)?;
    let options = DetectorOptions {
        pipeline: PipelineOptions {
            session: SessionOptions { intra_threads: threads, ..Default::default() },
            image_size: Some((frame.width, frame.height)),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut detector = GraspDetector::load(&runtime, args[0].as_ref(), args[1].as_ref(), &options)?;
    let crop = frame.crop();
    println!("{} + {}, {} threads, sample_000005 crop {crop:?}", args[0], args[1], threads.map_or("default".into(), |t| t.to_string()));
    detector.detect(&frame)?;
    let mut samples: Vec<(DetectionTimings, usize)> = Vec::new();
    for _ in 0..frames {
        let d = detector.detect(&frame)?;
        samples.push((d.timings, d.candidates.len()));
    }
    let stat = |f: &dyn Fn(&DetectionTimings) -> Duration| {
        let mut v: Vec<Duration> = samples.iter().map(|(t, _)| f(t)).collect();
        v.sort();
        (v[v.len() / 2], *v.last().unwrap())
    };
    type Stage<'a> = (&'a str, &'a dyn Fn(&DetectionTimings) -> Duration);
    let stages: [Stage; 7] = [
        ("crop + resize + normalise", &|t| t.model.preprocess),
        ("dense model", &|t| t.model.dense),
        ("LocNet", &|t| t.model.locnet),
        ("peaks + decode", &|t| t.model.decode),
        ("depth + poses", &|t| t.poses),
        ("frame -> candidates", &|t| t.total()),
        ("outside the sessions", &|t| t.model.preprocess + t.model.decode + t.poses),
    ];
    let mut figures = serde_json::Map::new();
    for (name, f) in stages {
        let (median, worst) = stat(f);
        println!("{name:>26}: median {:8.3} ms, worst {:8.3} ms", median.as_secs_f64() * 1e3, worst.as_secs_f64() * 1e3);
        figures.insert(name.to_owned(), json!({ "median_ms": median.as_secs_f64() * 1e3, "worst_ms": worst.as_secs_f64() * 1e3 }));
    }
    let share: Vec<f64> = samples.iter().map(|(t, _)| (t.model.preprocess + t.model.decode + t.poses).as_secs_f64() / t.total().as_secs_f64()).collect();
    let mut sorted = share.clone();
    sorted.sort_by(f64::total_cmp);
    println!("outside the sessions: median {:.1} % of the frame; candidates per frame {}", 100.0 * sorted[sorted.len() / 2], samples[0].1);
    if json_out {
        let report = json!({
            "command": format!("detection_timing {} {} {frames} {}", args[0], args[1], threads.map_or("default".into(), |t| t.to_string())),
            "date_utc": utc_now(),
            "machine": Machine::detect(),
            "frames": frames,
            "stages": figures,
            "outside_sessions_share_median": sorted[sorted.len() / 2],
            "candidates_per_frame": samples[0].1,
        });
        println!("{report}");
    }
    Ok(())
}
