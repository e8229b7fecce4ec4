//! `cell coverage` on a synthetic observation with known areas: a flat cloth facing
//! the camera at 1.5 m with a hole showing the background 2 m behind, both
//! definitions of SPEC §1, coverage against a reference written by the command
//! itself, kept as a trial's coverage.json; bad input (mask size, missing
//! reference) named.

use std::path::Path;

use cell_system_tests::{run_cell, shared_samples};
use serde_json::Value;

const W: u32 = 2208;
const H: u32 = 1242;

/// An observation: the real sample's intrinsics, a depth map at 1.5 m with the
/// region `hole` (x0, y0, x1, y1) at 3.5 m, and a mask of `cloth` (x0, y0, x1, y1).
fn observation(dir: &Path, cloth: (u32, u32, u32, u32), hole: Option<(u32, u32, u32, u32)>) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::copy(shared_samples().join("sample_000000/observation_start/camera_intrinsics.json"), dir.join("camera_intrinsics.json")).unwrap();
    let inside = |(x0, y0, x1, y1): (u32, u32, u32, u32), x: u32, y: u32| x >= x0 && x < x1 && y >= y0 && y < y1;
    let depth: Vec<f32> = (0..W * H).map(|i| if hole.is_some_and(|h| inside(h, i % W, i / W)) { 3.5 } else { 1.5 }).collect();
    let file = std::fs::File::create(dir.join("depth_map.tiff")).unwrap();
    let mut enc = tiff::encoder::TiffEncoder::new(std::io::BufWriter::new(file)).unwrap();
    enc.write_image::<tiff::encoder::colortype::Gray32Float>(W, H, &depth).unwrap();
    let mask = image::GrayImage::from_fn(W, H, |x, y| image::Luma([if inside(cloth, x, y) { 255 } else { 0 }]));
    mask.save(dir.join("mask.png")).unwrap();
}

fn coverage(args: &[&str]) -> Value {
    let mut all = vec!["coverage"];
    all.extend_from_slice(args);
    all.push("--json");
    let out = run_cell(&all);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn areas_and_coverage_of_a_synthetic_cloth() {
    let tmp = tempfile::tempdir().unwrap();
    let k: Value = serde_json::from_str(&std::fs::read_to_string(shared_samples().join("sample_000000/observation_start/camera_intrinsics.json")).unwrap()).unwrap();
    let (fx, fy) = (k["focal_lengths_in_pixels"]["fx"].as_f64().unwrap(), k["focal_lengths_in_pixels"]["fy"].as_f64().unwrap());
    let pixel = (1.5 / fx) * (1.5 / fy);

    // The reference: 600 x 400 pixels of cloth, no hole.
    let reference = tmp.path().join("reference");
    observation(&reference, (800, 400, 1400, 800), None);
    let r = coverage(&[reference.to_str().unwrap(), "--mask", reference.join("mask.png").to_str().unwrap()]);
    let expected = 240_000.0 * pixel;
    assert!((r["competition_area_m2"].as_f64().unwrap() - expected).abs() < 1e-9 * expected.max(1.0), "{r}");
    assert!((r["paper_area_m2"].as_f64().unwrap() - expected).abs() < 1e-9, "{r}");
    let reference_json = tmp.path().join("reference.json");
    std::fs::write(&reference_json, r.to_string()).unwrap();

    // The result: 300 x 400 pixels of mask, 50 x 40 of them seeing the background.
    let result = tmp.path().join("result");
    observation(&result, (800, 400, 1100, 800), Some((900, 500, 950, 540)));
    let c = coverage(&[result.to_str().unwrap(), "--mask", result.join("mask.png").to_str().unwrap(), "--reference", reference_json.to_str().unwrap()]);
    let comp = &c["competition"];
    assert_eq!(comp["counted_pixels"], 120_000 - 2_000, "{c}");
    let area = 118_000.0 * pixel;
    assert!((comp["area_m2"].as_f64().unwrap() - area).abs() < 1e-9);
    assert!((comp["coverage"].as_f64().unwrap() - area / expected).abs() < 1e-9);
    // The paper counts every mask pixel at the mask's mean depth (the hole pulls it back).
    let mean = (118_000.0 * 1.5 + 2_000.0 * 3.5) / 120_000.0;
    assert!((c["paper"]["distance_m"].as_f64().unwrap() - mean).abs() < 1e-6);
    let paper = 120_000.0 * (mean / fx) * (mean / fy);
    assert!((c["paper_area_m2"].as_f64().unwrap() - paper).abs() < 1e-6 * paper);
    // At a given distance, with both stereo masks (the same here).
    let mask = result.join("mask.png");
    let d = coverage(&[result.to_str().unwrap(), "--mask", mask.to_str().unwrap(), "--mask-right", mask.to_str().unwrap(), "--distance-m", "1.5", "--reference-area-m2", "0.5"]);
    assert!((d["paper_area_m2"].as_f64().unwrap() - 120_000.0 * pixel).abs() < 1e-9);
    assert!((d["paper"]["coverage"].as_f64().unwrap() - 120_000.0 * pixel / 0.5).abs() < 1e-9);

    // --trial keeps the result as the trial's coverage.json, the one `cell eval summary` reads.
    let trial = tmp.path().join("run/trial_001");
    std::fs::create_dir_all(&trial).unwrap();
    let t = coverage(&[result.to_str().unwrap(), "--mask", mask.to_str().unwrap(), "--reference", reference_json.to_str().unwrap(), "--trial", trial.to_str().unwrap()]);
    let kept: Value = serde_json::from_str(&std::fs::read_to_string(trial.join("coverage.json")).unwrap()).unwrap();
    assert_eq!(kept, t);
    let out = run_cell(&["coverage", result.to_str().unwrap(), "--mask", mask.to_str().unwrap(), "--trial", trial.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && e.contains("needs the item's --reference"), "{e}");
}

#[test]
fn a_wrong_sized_mask_and_a_missing_reference_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("obs");
    observation(&dir, (0, 0, 10, 10), None);
    let small = tmp.path().join("small.png");
    image::GrayImage::new(640, 480).save(&small).unwrap();
    let out = run_cell(&["coverage", dir.to_str().unwrap(), "--mask", small.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && e.contains("small.png") && e.contains("640x480") && e.contains("expected 2208x1242"), "{e}");
    let mask = dir.join("mask.png");
    let out = run_cell(&["coverage", dir.to_str().unwrap(), "--mask", mask.to_str().unwrap(), "--reference", "/nonexistent/ref.json"]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && e.contains("/nonexistent/ref.json"), "{e}");
    let bad = tmp.path().join("bad.json");
    std::fs::write(&bad, "{\"area\": 1}").unwrap();
    let out = run_cell(&["coverage", dir.to_str().unwrap(), "--mask", mask.to_str().unwrap(), "--reference", bad.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && e.contains("competition_area_m2"), "{e}");
}
