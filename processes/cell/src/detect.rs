//! `cell detect <sample_dir|image>`: the inference process's detection, offline, on
//! one sample or image: the same crop, models, depth rule and poses
//! (`inference::load_detector`), printed as JSON or text, optionally drawn.
//!
//! A sample directory brings its own camera and arm poses and, like the replay
//! camera, a synthetic fronto-parallel depth plane through the annotated grasp when
//! it has no depth map. A bare image takes the cell description's camera
//! (intrinsics, pose) and arms (bases; the holding arm at `holding.q_default`, the other at its `q_start`) and,
//! without `--depth`, a plane at `camera.replay.fallback_depth_m`. The output says
//! which depth was used.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use cell_config::LoadedConfig;
use cell_contract::transform_conversion::isometry_to_transform;
use cell_contract::{CameraIntrinsics, DepthSource, FrameLayout};
use grasp_detection::{CameraFrame, Detection, FrameGeometry};
use nalgebra::Isometry3;
use serde_json::{json, Value};

pub struct DetectRequest {
    pub input: PathBuf,
    pub depth: Option<PathBuf>,
    /// Dense model file or its card (default: `[inference].dense_model`).
    pub model: Option<PathBuf>,
    pub json: bool,
    pub overlay: Option<PathBuf>,
}

/// The frame `cell detect` runs on, owned.
struct OwnedFrame {
    name: String,
    rgb: Vec<u8>,
    depth: Vec<f32>,
    width: usize,
    height: usize,
    geometry: FrameGeometry,
    depth_note: String,
    depth_measured: bool,
}

impl OwnedFrame {
    fn view(&self) -> CameraFrame<'_> {
        CameraFrame::from_parts(&self.rgb, &self.depth, self.width, self.height, &self.geometry, self.depth_measured)
    }
}

pub fn run(loaded: &LoadedConfig, request: &DetectRequest) -> anyhow::Result<ExitCode> {
    let mut frame = if request.input.is_dir() { sample_frame(loaded, &request.input)? } else { image_frame(loaded, &request.input)? };
    if let Some(path) = &request.depth {
        let map = icra_dataset::read_depth_tiff(path)?;
        anyhow::ensure!(
            (map.width as usize, map.height as usize) == (frame.width, frame.height),
            "{}: depth is {}x{}, the image {}x{}",
            path.display(),
            map.width,
            map.height,
            frame.width,
            frame.height
        );
        frame.depth = map.values;
        frame.depth_note = format!("measured ({})", path.display());
        frame.depth_measured = true;
    }
    let dense = request.model.as_deref().map(model_file);
    let mut detector = inference::load_detector(loaded, dense.as_deref())?;
    let model = dense.unwrap_or_else(|| loaded.resolve_path(&loaded.config.inference.dense_model));
    let detection = detector.detect(&frame.view())?;
    let report = report(&frame, &model, &detection);
    if request.json {
        println!("{report}");
    } else {
        print_text(&report);
    }
    if let Some(path) = &request.overlay {
        let mut image = image::RgbImage::from_raw(frame.width as u32, frame.height as u32, frame.rgb.clone()).context("overlay image")?;
        crate::detection_overlay::draw(&mut image, &detection, &frame.geometry.intrinsics);
        image.save(path).with_context(|| format!("writing the overlay {}", path.display()))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// `x.onnx` for `x.card.json` (the card lies beside its model).
fn model_file(path: &Path) -> PathBuf {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    match name.strip_suffix(".card.json") {
        Some(stem) => path.with_file_name(format!("{stem}.onnx")),
        None => path.to_path_buf(),
    }
}

fn sample_frame(loaded: &LoadedConfig, dir: &Path) -> anyhow::Result<OwnedFrame> {
    let sample = icra_dataset::load_sample(dir)?;
    let k = &sample.observation_start.intrinsics;
    let decoded = camera_replay::DecodedFrame::decode(&sample, FrameLayout::new(k.width, k.height), loaded.config.camera.replay.fallback_depth_m)
        .map_err(anyhow::Error::msg)?;
    let depth_note = match decoded.depth_source {
        DepthSource::Measured => "measured (depth_map.tiff)".to_owned(),
        DepthSource::SyntheticPlaneThroughGrasp => "synthetic: no depth_map.tiff, a fronto-parallel plane through the annotated grasp point (as the replay camera)".to_owned(),
        DepthSource::SyntheticPlaneFixed => format!(
            "synthetic: no depth_map.tiff nor grasp annotation, a fronto-parallel plane at camera.replay.fallback_depth_m = {} m (as the replay camera)",
            loaded.config.camera.replay.fallback_depth_m
        ),
    };
    Ok(OwnedFrame {
        name: decoded.image_source.path_in(&sample).display().to_string(),
        width: k.width as usize,
        height: k.height as usize,
        geometry: FrameGeometry {
            intrinsics: decoded.intrinsics,
            world_from_camera: decoded.world_from_camera,
            world_from_arm_base: decoded.world_from_arm_base,
            world_from_tcp: decoded.world_from_tcp,
        },
        depth_measured: decoded.depth_source == DepthSource::Measured,
        depth_note,
        rgb: decoded.rgb,
        depth: decoded.depth,
    })
}

fn image_frame(loaded: &LoadedConfig, path: &Path) -> anyhow::Result<OwnedFrame> {
    let c = &loaded.config;
    let image = icra_dataset::load_rgb_image(path)?;
    anyhow::ensure!(
        (image.width, image.height) == (c.camera.width, c.camera.height),
        "{}: image is {}x{}: expected {}x{} (camera.width x camera.height of {}, whose intrinsics it needs)",
        path.display(),
        image.width,
        image.height,
        c.camera.width,
        c.camera.height,
        loaded.source
    );
    let (left_base, right_base) = (c.arms.left.base.to_isometry(), c.arms.right.base.to_isometry());
    let tcp = |base: &Isometry3<f64>, q| isometry_to_transform(&(base * fr3_model::kinematics::tcp_pose(q)));
    let plane = c.camera.replay.fallback_depth_m;
    let k = &c.camera.intrinsics;
    Ok(OwnedFrame {
        name: path.display().to_string(),
        width: image.width as usize,
        height: image.height as usize,
        depth: vec![plane as f32; image.width as usize * image.height as usize],
        rgb: image.data,
        geometry: FrameGeometry {
            intrinsics: CameraIntrinsics { fx: k.fx, fy: k.fy, cx: k.cx, cy: k.cy },
            world_from_camera: isometry_to_transform(&c.camera.pose_in_world.to_isometry()),
            world_from_arm_base: [isometry_to_transform(&left_base), isometry_to_transform(&right_base)],
            world_from_tcp: [tcp(&left_base, &c.holding.q_default), tcp(&right_base, &c.arms.right.q_start)],
        },
        depth_note: format!("synthetic: a fronto-parallel plane at camera.replay.fallback_depth_m = {plane} m (no --depth)"),
        depth_measured: false,
    })
}

fn pose_json(pose: &Isometry3<f64>) -> Value {
    let (roll, pitch, yaw) = pose.rotation.euler_angles();
    let t = pose.translation.vector;
    json!({ "position": [t.x, t.y, t.z], "euler_xyz": [roll, pitch, yaw] })
}

fn report(frame: &OwnedFrame, model: &Path, d: &Detection<'_>) -> Value {
    let ms = |t: std::time::Duration| t.as_secs_f64() * 1e3;
    let candidates: Vec<Value> = d
        .candidates
        .iter()
        .map(|c| {
            json!({
                "pixel": c.image.pixel,
                "confidence": c.image.confidence,
                "depth_m": c.depth_m,
                "pose_camera": pose_json(&c.camera_from_grasp),
                "pose_world": pose_json(&c.world_from_grasp),
            })
        })
        .collect();
    let dropped: Vec<Value> = d.dropped.iter().map(|x| json!({ "pixel": x.pixel, "confidence": x.confidence, "reason": x.reason.to_string() })).collect();
    let t = &d.timings;
    json!({
        "input": frame.name,
        "model": model.display().to_string(),
        "variant": d.variant.name(),
        "crop": [d.crop.x0, d.crop.y0, d.crop.x1, d.crop.y1],
        "depth": frame.depth_note,
        "peaks": d.peaks_total,
        "candidates": candidates,
        "dropped": dropped,
        "timing_ms": {
            "preprocess": ms(t.model.preprocess),
            "dense": ms(t.model.dense),
            "locnet": ms(t.model.locnet),
            "decode": ms(t.model.decode),
            "poses": ms(t.poses),
            "total": ms(t.total()),
        },
    })
}

fn print_text(r: &Value) {
    println!("input   {}", r["input"].as_str().unwrap_or(""));
    println!("model   {} ({})", r["model"].as_str().unwrap_or(""), r["variant"].as_str().unwrap_or(""));
    println!("crop    {}", r["crop"]);
    println!("depth   {}", r["depth"].as_str().unwrap_or(""));
    let candidates = r["candidates"].as_array().cloned().unwrap_or_default();
    println!("{} candidates ({} peaks), {:.1} ms", candidates.len(), r["peaks"], r["timing_ms"]["total"].as_f64().unwrap_or(0.0));
    for (i, c) in candidates.iter().enumerate() {
        let p = &c["pose_world"]["position"];
        println!(
            "  #{i:<2} pixel ({:.1}, {:.1}) confidence {:.3} world ({:.3}, {:.3}, {:.3}) m euler {}",
            c["pixel"][0].as_f64().unwrap_or(0.0),
            c["pixel"][1].as_f64().unwrap_or(0.0),
            c["confidence"].as_f64().unwrap_or(0.0),
            p[0].as_f64().unwrap_or(0.0),
            p[1].as_f64().unwrap_or(0.0),
            p[2].as_f64().unwrap_or(0.0),
            c["pose_world"]["euler_xyz"]
        );
    }
    for x in r["dropped"].as_array().into_iter().flatten() {
        println!("  dropped: {}", x["reason"].as_str().unwrap_or(""));
    }
}
