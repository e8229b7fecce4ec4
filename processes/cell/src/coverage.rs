//! `cell coverage <observation_result_dir> --mask MASK.png [--mask-right MASK.png]
//! [--distance-m D] [--reference REF.json | --reference-area-m2 A] [--trial DIR]
//! [--json]`: the cloth's area in a result observation both ways of SPEC §1
//! (`unfolding_metrics`) and, against the item's reference, its coverage. The
//! reference is this command's `--json` output for the item stretched by hand, or
//! an area. With `--trial RUN/trial_NNN` the result is also that trial's
//! coverage.json, which `cell eval summary` reads.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use serde_json::{json, Value};
use unfolding_metrics::{competition_area, coverage, paper_area, DEPTH_BAND_M};

pub struct CoverageRequest {
    pub observation: PathBuf,
    pub mask: PathBuf,
    pub mask_right: Option<PathBuf>,
    pub distance_m: Option<f64>,
    pub reference: Option<PathBuf>,
    pub reference_area_m2: Option<f64>,
    pub trial: Option<PathBuf>,
    pub json: bool,
}

/// A mask image (nonzero = cloth) of exactly `width x height`.
fn read_mask(path: &Path, width: u32, height: u32) -> anyhow::Result<Vec<bool>> {
    let image = image::open(path).with_context(|| format!("{}: cannot read the mask image", path.display()))?.into_luma8();
    anyhow::ensure!(
        image.dimensions() == (width, height),
        "{}: mask is {}x{}: expected {width}x{height} (the observation's image size, camera_intrinsics.json)",
        path.display(),
        image.width(),
        image.height()
    );
    Ok(image.into_raw().into_iter().map(|v| v > 0).collect())
}

/// The reference areas (competition, paper), from `--reference` or `--reference-area-m2`.
fn reference_areas(request: &CoverageRequest) -> anyhow::Result<Option<(Option<f64>, Option<f64>)>> {
    if let Some(a) = request.reference_area_m2 {
        anyhow::ensure!(a.is_finite() && a > 0.0, "--reference-area-m2 {a}: expected an area > 0 (square metres)");
        return Ok(Some((Some(a), Some(a))));
    }
    let Some(path) = &request.reference else { return Ok(None) };
    let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read the reference (the `cell coverage --json` output for the item stretched by hand)", path.display()))?;
    let doc: Value = serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let field = |key: &str| doc[key].as_f64().filter(|v| v.is_finite() && *v > 0.0);
    let (c, p) = (field("competition_area_m2"), field("paper_area_m2"));
    anyhow::ensure!(c.is_some() || p.is_some(), "{}: no `competition_area_m2` or `paper_area_m2` > 0 (expected a `cell coverage --json` output)", path.display());
    Ok(Some((c, p)))
}

pub fn run(request: &CoverageRequest) -> anyhow::Result<ExitCode> {
    let dir = &request.observation;
    let k = icra_dataset::read_intrinsics_json(&dir.join("camera_intrinsics.json"))?;
    let mask = read_mask(&request.mask, k.width, k.height)?;
    let masks = std::iter::once(Ok(mask.iter().filter(|m| **m).count()))
        .chain(request.mask_right.iter().map(|p| read_mask(p, k.width, k.height).map(|m| m.iter().filter(|v| **v).count())))
        .collect::<anyhow::Result<Vec<usize>>>()?;
    let reference = reference_areas(request)?;
    let depth_path = dir.join("depth_map.tiff");
    let competition = if depth_path.is_file() {
        let depth = icra_dataset::read_depth_tiff(&depth_path)?;
        anyhow::ensure!((depth.width, depth.height) == (k.width, k.height), "{}: depth is {}x{}, the image {}x{}", depth_path.display(), depth.width, depth.height, k.width, k.height);
        competition_area(&mask, &depth.values, k.fx, k.fy)
    } else {
        None
    };
    let distance = request.distance_m.or(competition.map(|c| c.mean_depth_m)).with_context(|| {
        format!("{}: no depth_map.tiff (or no valid depth under the mask): the paper's area needs --distance-m", dir.display())
    })?;
    anyhow::ensure!(distance.is_finite() && distance > 0.0, "--distance-m {distance}: expected a distance > 0 (metres)");
    let paper = paper_area(&masks, k.fx, k.fy, distance);
    let report = json!({
        "observation": dir.display().to_string(),
        "competition_area_m2": competition.map(|c| c.area_m2),
        "paper_area_m2": paper,
        "competition": competition.map(|c| json!({
            "area_m2": c.area_m2,
            "mask_pixels": c.mask_pixels,
            "valid_depth_pixels": c.valid_depth_pixels,
            "counted_pixels": c.counted_pixels,
            "mean_depth_m": c.mean_depth_m,
            "depth_band_m": DEPTH_BAND_M,
            "coverage": reference.and_then(|(r, _)| r).and_then(|r| coverage(c.area_m2, r)),
        })),
        "paper": {
            "area_m2": paper,
            "mask_pixels": masks,
            "distance_m": distance,
            "distance_from": if request.distance_m.is_some() { "--distance-m" } else { "the mask's mean depth" },
            "coverage": reference.and_then(|(_, r)| r).and_then(|r| coverage(paper, r)),
        },
    });
    if let Some(trial) = &request.trial {
        anyhow::ensure!(trial.is_dir(), "--trial {}: not a directory (expected a `cell demo` run's trial_NNN directory)", trial.display());
        anyhow::ensure!(reference.is_some(), "--trial {}: a trial's coverage needs the item's --reference or --reference-area-m2", trial.display());
        let path = trial.join("coverage.json");
        std::fs::write(&path, serde_json::to_string_pretty(&report)? + "\n").with_context(|| format!("writing {}", path.display()))?;
    }
    if request.json {
        println!("{report}");
    } else {
        match &report["competition"] {
            Value::Null => println!("competition  - (no depth under the mask)"),
            c => println!(
                "competition  {:.4} m2 over {} of {} mask pixels (mean depth {:.3} m +- {DEPTH_BAND_M} m){}",
                c["area_m2"].as_f64().unwrap_or(0.0),
                c["counted_pixels"],
                c["mask_pixels"],
                c["mean_depth_m"].as_f64().unwrap_or(0.0),
                c["coverage"].as_f64().map_or(String::new(), |v| format!(", coverage {:.1} %", 100.0 * v))
            ),
        }
        let p = &report["paper"];
        println!(
            "paper        {:.4} m2 ({} mask(s) at {distance:.3} m){}",
            paper,
            masks.len(),
            p["coverage"].as_f64().map_or(String::new(), |v| format!(", coverage {:.1} %", 100.0 * v))
        );
    }
    Ok(ExitCode::SUCCESS)
}
