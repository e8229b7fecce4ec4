//! The grasps `cell judge` shows: each model's predicted grasp per image, read from
//! one directory per model, either
//! - `cell detect --json` outputs, one `*.json` per image (`cell detect SAMPLE --json >
//!   DIR/NAME.json`): the image is the output's `input`, the grasp its first candidate
//!   (the one the planner tries first), drawn from its `pixel` and `pose_camera`; or
//! - a `cell demo` run (`trials.jsonl`): per trial the chosen grasp (`grasp_chosen`:
//!   its frame and rank in the `candidates` records give the pixel), drawn on the
//!   frame it was found on: the replayed sample the `candidates` record names
//!   (`frame_source`), in the replay directory of the run's config (`run_start`'s
//!   `config`): the image the camera replayed (`image_left.png`, or the frontal
//!   image of a sample without one). A run whose config or samples are not there any more (or an older
//!   record without `frame_source`) falls back to the only image a run keeps,
//!   `trial_NNN/observation_result/image_left.png`, taken after the stretch: the
//!   grasp is then drawn at its pixel in its own frame on the result frame, and
//!   matched by the result frame's sample.
//!
//! Images are matched across models by name: a sample's name where the image lies in a
//! sample directory (`sample_NNNNNN/observation_start/image_left.png`), the result
//! frame's source for a run's trial (the replayed sample), else the image's file name.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use icra_dataset::{read_intrinsics_json, read_pose_json, CameraIntrinsics, Pose};
use nalgebra::{Isometry3, Point3, Vector3};
use serde_json::Value;
use trial_sequencer::RunLog;

/// Length of each drawn gripper axis, as `cell detect --overlay` draws them.
const AXIS_M: f64 = 0.05;
const RUN_LOG: &str = "trials.jsonl";

/// One model's grasp on one image, in that image's pixels.
#[derive(Clone, Debug)]
pub struct Grasp {
    pub image: PathBuf,
    pub pixel: [f64; 2],
    /// The grasp frame's origin and the ends of its x (closing), y and z (approach)
    /// axes, projected; `None` where the camera is unknown (no intrinsics beside the
    /// image) or the pose was not recorded, so only the point can be drawn.
    pub axes: Option<Axes>,
    /// The model's input crop `[x0, y0, x1, y1]` (the robot-aware crop: the cloth
    /// between the arms), which the page zooms to.
    pub crop: Option<[f64; 4]>,
    /// Where this grasp was read, for messages.
    pub from: String,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axes {
    pub origin: [f64; 2],
    pub ends: [Option<[f64; 2]>; 3],
}

/// One model: its label and its grasps by image name.
pub struct ModelSet {
    pub label: String,
    pub dir: PathBuf,
    pub kind: &'static str,
    pub grasps: BTreeMap<String, Grasp>,
    /// What was passed over (no candidate, a failed trial, a name seen twice), for the log.
    pub skipped: Vec<String>,
}

/// `LABEL=DIR` or `DIR` (labelled by its last path component).
pub fn parse_spec(arg: &str) -> anyhow::Result<(String, PathBuf)> {
    let (label, dir) = match arg.split_once('=') {
        Some((label, dir)) if !label.is_empty() && !label.contains('/') && !Path::new(arg).exists() => (label.to_owned(), PathBuf::from(dir)),
        _ => {
            let dir = PathBuf::from(arg);
            let name = dir.canonicalize().ok().and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()));
            let name = name.or_else(|| dir.file_name().map(|n| n.to_string_lossy().into_owned()));
            (name.unwrap_or_default(), dir)
        }
    };
    anyhow::ensure!(!label.trim().is_empty(), "`{arg}`: no model name: give it as LABEL={arg}");
    // The label goes into the CSV unquoted, as `cell eval elo` reads it.
    anyhow::ensure!(
        !label.contains([',', '\n', '\r', '"']) && label.trim() == label,
        "`{arg}`: model name `{label}` has a comma, quote, line break or outer space (the judgements CSV cannot hold it): name it as LABEL=DIR"
    );
    Ok((label, dir))
}

pub fn load(label: &str, dir: &Path) -> anyhow::Result<ModelSet> {
    anyhow::ensure!(
        dir.is_dir(),
        "{}: {} (model `{label}`): expected a directory of `cell detect --json` outputs (*.json) or a `cell demo` run directory (trials.jsonl)",
        dir.display(),
        if dir.exists() { "not a directory" } else { "does not exist" }
    );
    let mut set = ModelSet {
        label: label.to_owned(),
        dir: dir.to_path_buf(),
        kind: "",
        grasps: BTreeMap::new(),
        skipped: Vec::new(),
    };
    if dir.join(RUN_LOG).is_file() {
        set.kind = "cell demo run";
        load_run(&mut set)?;
    } else {
        set.kind = "cell detect outputs";
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "json"))
            .collect();
        anyhow::ensure!(
            !files.is_empty(),
            "{} (model `{label}`): holds neither `cell detect --json` outputs (*.json, e.g. `cell detect SAMPLE --json > {}/SAMPLE.json`) nor a `cell demo` run ({RUN_LOG})",
            dir.display(),
            dir.display()
        );
        files.sort();
        for file in files {
            load_detection(&mut set, &file)?;
        }
    }
    Ok(set)
}

fn insert(set: &mut ModelSet, key: String, grasp: Grasp) {
    if let Some(first) = set.grasps.get(&key) {
        set.skipped
            .push(format!("{}: image `{key}` again (first in {}): kept the first", grasp.from, first.from));
    } else {
        set.grasps.insert(key, grasp);
    }
}

/// The name an image is matched by across models.
pub fn image_key(image: &Path) -> String {
    let parent = image.parent().and_then(Path::file_name).and_then(|n| n.to_str());
    let sample = image.parent().and_then(Path::parent).and_then(Path::file_name).and_then(|n| n.to_str());
    match (parent, sample) {
        (Some("observation_start" | "observation_result" | "grasp"), Some(sample)) => sample.to_owned(),
        _ => image.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
    }
}

fn load_detection(set: &mut ModelSet, file: &Path) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(file).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
    let doc: Value =
        serde_json::from_str(&text).map_err(|e| anyhow::anyhow!("{}: not JSON ({e}): expected the output of `cell detect --json`", file.display()))?;
    let (Some(input), Some(candidates)) = (doc["input"].as_str(), doc["candidates"].as_array()) else {
        anyhow::bail!("{}: no `input` and `candidates`: expected the output of `cell detect --json`", file.display());
    };
    // `input` is as `cell detect` was given it: relative to where it ran, which is
    // most often here, else to the file.
    let image = [PathBuf::from(input), file.parent().unwrap_or(Path::new(".")).join(input)]
        .into_iter()
        .find(|p| p.is_file())
        .ok_or_else(|| {
            anyhow::anyhow!(
                "{}: its image `{input}` does not exist (looked from here and from {})",
                file.display(),
                file.parent().unwrap_or(Path::new(".")).display()
            )
        })?;
    let from = file.display().to_string();
    let Some(best) = candidates.first() else {
        set.skipped.push(format!("{from}: no candidate"));
        return Ok(());
    };
    let pixel = pixel_of(&best["pixel"]).ok_or_else(|| anyhow::anyhow!("{from}: candidate 0 has no `pixel` [u, v]"))?;
    let camera = intrinsics_beside(&image);
    let axes = match (camera, pose_of(&best["pose_camera"])) {
        (Some(k), Some(camera_from_grasp)) => Some(project_axes(&k, &camera_from_grasp)),
        _ => None,
    };
    let crop = doc["crop"]
        .as_array()
        .and_then(|c| Some([c.first()?.as_f64()?, c.get(1)?.as_f64()?, c.get(2)?.as_f64()?, c.get(3)?.as_f64()?]));
    insert(
        set,
        image_key(&image),
        Grasp {
            image,
            pixel,
            axes,
            crop,
            from,
        },
    );
    Ok(())
}

/// A sample's intrinsics: `camera_intrinsics.json` beside the image, or in the
/// sample's `observation_start/` for its `grasp/frontal_image_grasp.jpg`.
fn intrinsics_beside(image: &Path) -> Option<CameraIntrinsics> {
    let dir = image.parent()?;
    let candidates = [
        dir.join("camera_intrinsics.json"),
        dir.parent()?.join("observation_start/camera_intrinsics.json"),
    ];
    candidates.iter().find(|p| p.is_file()).and_then(|p| read_intrinsics_json(p).ok())
}

fn pixel_of(v: &Value) -> Option<[f64; 2]> {
    let (u, v) = (v.get(0)?.as_f64()?, v.get(1)?.as_f64()?);
    (u.is_finite() && v.is_finite()).then_some([u, v])
}

fn triple(v: &Value) -> Option<[f64; 3]> {
    let t = [v.get(0)?.as_f64()?, v.get(1)?.as_f64()?, v.get(2)?.as_f64()?];
    t.iter().all(|x| x.is_finite()).then_some(t)
}

/// `{"position": [x, y, z], "euler_xyz": [r, p, y]}`, as `cell detect` writes poses.
fn pose_of(v: &Value) -> Option<Isometry3<f64>> {
    Some(
        Pose {
            position: triple(&v["position"])?,
            euler_xyz: triple(&v["euler_xyz"])?,
        }
        .to_isometry(),
    )
}

pub fn project_axes(k: &CameraIntrinsics, camera_from_grasp: &Isometry3<f64>) -> Axes {
    let origin = Point3::from(camera_from_grasp.translation.vector);
    let ends = [Vector3::x(), Vector3::y(), Vector3::z()].map(|axis| k.project(&(origin + camera_from_grasp.rotation * axis * AXIS_M)));
    // An origin behind the camera has no pixel: draw its point only.
    match k.project(&origin) {
        Some(o) => Axes { origin: o, ends },
        None => Axes {
            origin: [f64::NAN; 2],
            ends: [None; 3],
        },
    }
}

#[derive(Default)]
struct TrialRecords {
    /// frame_sequence -> the recorded best candidates.
    candidates: BTreeMap<u64, Vec<Value>>,
    /// frame_sequence -> the frame's source (a replayed sample's name).
    frame_sources: BTreeMap<u64, String>,
    chosen: Option<Value>,
    source: Option<String>,
}

fn load_run(set: &mut ModelSet) -> anyhow::Result<()> {
    let log = set.dir.join(RUN_LOG);
    let records = RunLog::read(&log).map_err(anyhow::Error::msg)?;
    anyhow::ensure!(
        records.first().is_some_and(|r| r["event"] == "run_start"),
        "{}: empty, or its first record is not the run's start",
        log.display()
    );
    // The samples the run replayed, where its config says they are.
    let replay_dir = records[0]["config"].as_str().and_then(|c| {
        let loaded = cell_config::load_file(Path::new(c)).ok()?;
        Some(loaded.resolve_path(&loaded.config.camera.replay.dir))
    });
    let mut trials: BTreeMap<u64, TrialRecords> = BTreeMap::new();
    for r in &records {
        let Some(trial) = r["trial"].as_u64() else { continue };
        let t = trials.entry(trial).or_default();
        match r["event"].as_str() {
            Some("candidates") => {
                if let (Some(seq), Some(best)) = (r["frame_sequence"].as_u64(), r["best"].as_array()) {
                    t.candidates.insert(seq, best.clone());
                    if let Some(source) = r["frame_source"].as_str() {
                        t.frame_sources.insert(seq, source.to_owned());
                    }
                }
            }
            Some("grasp_chosen") => t.chosen = Some(r["grasp"].clone()),
            Some("result_frame") => t.source = r["frame"]["source"].as_str().map(str::to_owned),
            _ => {}
        }
    }
    for (trial, t) in trials {
        let from = format!("{} trial {trial}", log.display());
        let Some(chosen) = t.chosen else {
            set.skipped.push(format!("{from}: no grasp chosen"));
            continue;
        };
        let grasp_frame = chosen["frame_sequence"]
            .as_u64()
            .and_then(|seq| t.frame_sources.get(&seq))
            .zip(replay_dir.as_ref())
            .and_then(|(source, dir)| {
                // The image the camera replayed for that frame (`image_left.png`, or the
                // sample's frontal image where it has none).
                let sample = icra_dataset::load_sample(&dir.join(source)).ok()?;
                let image = icra_dataset::left_image_source(&sample)?.path_in(&sample);
                Some((source.clone(), sample.observation_start.dir.clone(), image))
            });
        let (key, observation, image) = grasp_frame.unwrap_or_else(|| {
            let observation = set.dir.join(format!("trial_{trial:03}/observation_result"));
            let key = t.source.clone().filter(|s| !s.is_empty()).unwrap_or_else(|| format!("trial_{trial:03}"));
            (key, observation.clone(), observation.join("image_left.png"))
        });
        if !image.is_file() {
            set.skipped.push(format!("{from}: no {}", image.display()));
            continue;
        }
        let world_from_grasp = pose_of(&chosen["pose_world"]);
        let camera = read_intrinsics_json(&observation.join("camera_intrinsics.json")).ok();
        let world_from_camera = read_pose_json(&observation.join("camera_pose_in_world.json")).ok().map(|p| p.to_isometry());
        let camera_from_grasp = match (world_from_camera, world_from_grasp) {
            (Some(c), Some(g)) => Some(c.inverse() * g),
            _ => None,
        };
        let recorded_pixel = chosen["frame_sequence"]
            .as_u64()
            .zip(chosen["candidate_rank"].as_u64())
            .and_then(|(seq, rank)| t.candidates.get(&seq)?.get(rank as usize).and_then(|c| pixel_of(&c["pixel"])));
        let axes = camera.zip(camera_from_grasp).map(|(k, g)| project_axes(&k, &g));
        // Only the best 8 of each list are recorded: a later rank has its pose only.
        let pixel = recorded_pixel.or_else(|| axes.map(|a| a.origin).filter(|o| o[0].is_finite()));
        let Some(pixel) = pixel else {
            set.skipped
                .push(format!("{from}: the chosen grasp has no recorded pixel nor a pose to project"));
            continue;
        };
        let crop = icra_dataset::load_observation(&observation)
            .ok()
            .map(|o| icra_dataset::observation_crop(&o).as_array().map(f64::from));
        insert(
            set,
            key,
            Grasp {
                image,
                pixel,
                axes,
                crop,
                from,
            },
        );
    }
    anyhow::ensure!(
        !set.grasps.is_empty(),
        "{} (model `{}`): a `cell demo` run without a trial to judge: expected a trial with a chosen grasp and its observation_result/image_left.png ({})",
        set.dir.display(),
        set.label,
        set.skipped.join("; ")
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-trial run whose grasp was chosen on `sample_000003`'s frame and whose
    /// result frame is `sample_000005`'s; `config`: its run_start's config path.
    fn demo_run(dir: &Path, config: &Path, with_source: bool) {
        let samples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/icra2024");
        let result = dir.join("trial_001/observation_result");
        std::fs::create_dir_all(&result).unwrap();
        for f in ["image_left.png", "camera_intrinsics.json", "camera_pose_in_world.json"] {
            std::fs::copy(samples.join("sample_000005/observation_start").join(f), result.join(f)).unwrap();
        }
        let pose = serde_json::json!({ "position": [0.0, 0.0, 1.0], "euler_xyz": [0.0, 0.0, 0.0] });
        let mut candidates = serde_json::json!({ "event": "candidates", "trial": 1, "frame_sequence": 7, "best": [{ "rank": 0, "pixel": [1000.0, 600.0] }] });
        if with_source {
            candidates["frame_source"] = "sample_000003".into();
        }
        let records = [
            serde_json::json!({ "event": "run_start", "config": config }),
            candidates,
            serde_json::json!({ "event": "grasp_chosen", "trial": 1, "grasp": { "frame_sequence": 7, "candidate_rank": 0, "pose_world": pose } }),
            serde_json::json!({ "event": "result_frame", "trial": 1, "frame": { "source": "sample_000005" } }),
        ];
        std::fs::write(dir.join(RUN_LOG), records.iter().map(|r| format!("{r}\n")).collect::<String>()).unwrap();
    }

    #[test]
    fn a_demo_runs_grasp_is_drawn_on_the_frame_it_was_found_on() {
        let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../rt_config/cell.toml");
        let dir = tempfile::tempdir().unwrap();
        demo_run(dir.path(), &shipped, true);
        let set = load("run", dir.path()).unwrap();
        let grasp = set.grasps.get("sample_000003").unwrap_or_else(|| panic!("{:?} {:?}", set.grasps.keys().collect::<Vec<_>>(), set.skipped));
        // sample_000003 has no image_left.png: the camera replayed its frontal image.
        assert!(grasp.image.ends_with("sample_000003/grasp/frontal_image_grasp.jpg"), "{}", grasp.image.display());
        assert_eq!(grasp.pixel, [1000.0, 600.0]);
        // Without the frame's source, or without the config that says where the
        // samples are, the result frame stands in.
        for (config, with_source) in [(shipped.as_path(), false), (Path::new("/nonexistent/cell.toml"), true)] {
            let dir = tempfile::tempdir().unwrap();
            demo_run(dir.path(), config, with_source);
            let set = load("run", dir.path()).unwrap();
            assert!(set.grasps["sample_000005"].image.ends_with("trial_001/observation_result/image_left.png"));
        }
    }

    #[test]
    fn images_are_named_by_their_sample() {
        assert_eq!(
            image_key(Path::new("../shared/data/icra2024/sample_000005/observation_start/image_left.png")),
            "sample_000005"
        );
        assert_eq!(image_key(Path::new("d/sample_000001/grasp/frontal_image_grasp.jpg")), "sample_000001");
        assert_eq!(image_key(Path::new("/tmp/shots/cloth_3.png")), "cloth_3.png");
    }

    #[test]
    fn labels_come_from_the_argument_or_the_directory() {
        assert_eq!(parse_spec("six=/tmp/x/y").unwrap(), ("six".to_owned(), PathBuf::from("/tmp/x/y")));
        assert_eq!(parse_spec("/nonexistent/dets/atto").unwrap().0, "atto");
        assert!(parse_spec("a,b=/tmp").unwrap_err().to_string().contains("comma"));
    }

    #[test]
    fn the_axes_start_at_the_projected_origin() {
        let k = CameraIntrinsics {
            width: 100,
            height: 100,
            fx: 100.0,
            fy: 100.0,
            cx: 50.0,
            cy: 50.0,
        };
        let a = project_axes(&k, &Isometry3::translation(0.0, 0.0, 1.0));
        assert_eq!(a.origin, [50.0, 50.0]);
        assert_eq!(a.ends[0], Some([55.0, 50.0]));
        assert_eq!(a.ends[1], Some([50.0, 55.0]));
        assert_eq!(a.ends[2], Some([50.0, 50.0]));
        let behind = project_axes(&k, &Isometry3::translation(0.0, 0.0, -1.0));
        assert!(behind.origin[0].is_nan() && behind.ends.iter().all(Option::is_none));
    }
}
