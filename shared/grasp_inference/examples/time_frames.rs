//! Times the grasp model frame by frame on a real image:
//!
//!     cargo run --release -p grasp_inference --example time_frames -- \
//!         DENSE.onnx LOCNET.onnx [IMAGE.png] [FRAMES] [cpu|cuda|tensorrt] [THREADS]
//!
//! IMAGE (`-`: the default) defaults to the shared sample_000005 image with its robot-aware crop
//! (807, 149, 1415, 852); any other image is used whole. Prints the median and the
//! worst of each stage over FRAMES frames (10 by default) after one warm-up frame.

use std::path::{Path, PathBuf};
use std::time::Duration;

use grasp_inference::{CropRect, ExecutionProvider, GraspPipeline, PipelineOptions, RgbImage, Runtime, SessionOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        return Err("usage: time_frames DENSE.onnx LOCNET.onnx [IMAGE.png] [FRAMES] [cpu|cuda|tensorrt] [THREADS]".into());
    }
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/icra2024/sample_000005/observation_start/image_left.png");
    let image_path = args.get(2).filter(|s| !s.is_empty() && *s != "-").map(PathBuf::from).unwrap_or(shared.clone());
    let frames: usize = args.get(3).map_or(Ok(10), |s| s.parse())?;
    let provider: ExecutionProvider = args.get(4).map_or(Ok(ExecutionProvider::Cpu), |s| s.parse())?;
    let threads: Option<usize> = args.get(5).map(|s| s.parse()).transpose()?;

    let rgb = image::open(&image_path)?.into_rgb8();
    let (w, h) = (rgb.width() as usize, rgb.height() as usize);
    let image = RgbImage::new(w, h, rgb.as_raw())?;
    let crop = if image_path == shared { CropRect::new(807, 149, 1415, 852) } else { CropRect::full(w, h) };

    let runtime = Runtime::load(None)?;
    let options = PipelineOptions {
        session: SessionOptions { execution_provider: provider, intra_threads: threads },
        image_size: Some((w, h)),
        ..Default::default()
    };
    let mut model = GraspPipeline::load(&runtime, args[0].as_ref(), args[1].as_ref(), &options)?;
    let card = model.dense_card();
    println!(
        "dense {} ({} {}x{}), LocNet {} at {:?}, {} on {}, image {w}x{h} crop {crop:?}",
        args[0],
        card.variant.name(),
        card.input.width(),
        card.input.height(),
        args[1],
        model.locnet_input_size(),
        provider.name(),
        runtime.library().display()
    );
    model.run(&image, crop)?;
    let mut samples = Vec::new();
    for _ in 0..frames {
        let d = model.run(&image, crop)?;
        samples.push((d.timings, d.candidates.len()));
    }
    let stat = |f: fn(&grasp_inference::StageTimings) -> Duration| {
        let mut v: Vec<Duration> = samples.iter().map(|(t, _)| f(t)).collect();
        v.sort();
        (v[v.len() / 2], *v.last().unwrap())
    };
    for (name, f) in [
        ("preprocess", (|t: &grasp_inference::StageTimings| t.preprocess) as fn(&_) -> Duration),
        ("dense", |t| t.dense),
        ("locnet", |t| t.locnet),
        ("decode", |t| t.decode),
        ("total", |t| t.total()),
    ] {
        let (median, worst) = stat(f);
        println!("{name:>10}: median {:8.2} ms, worst {:8.2} ms", median.as_secs_f64() * 1e3, worst.as_secs_f64() * 1e3);
    }
    println!("candidates per frame: {}", samples[0].1);
    Ok(())
}
