use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use serde::Serialize;

use crate::depth::decode_float_tiff;
use crate::error::DatasetError;
use crate::grasp::read_grasp_annotation_json;
use crate::image_load::{decode_image_file, ExpectedSize};
use crate::intrinsics::{read_intrinsics_json, CameraIntrinsics};
use crate::layout;
use crate::observation::read_joints_json;
use crate::pose::read_pose_json;
use crate::sample::{list_samples, load_sample};

/// What `cell dataset check <root>` prints.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct CheckReport {
    pub root: String,
    pub samples: usize,
    /// Samples without a single problem.
    pub samples_ok: usize,
    pub problems: Vec<Problem>,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Problem {
    pub file: String,
    pub reason: String,
}

impl Problem {
    fn from_error(fallback_file: &Path, err: &DatasetError) -> Problem {
        Problem {
            file: err.path().unwrap_or(fallback_file).display().to_string(),
            reason: err.reason(),
        }
    }
}

/// Validates every sample under `root` (or `root` itself if it is a sample)
/// and lists every bad file; one broken file never hides another.
///
/// Absent large files are expected in trimmed copies of the dataset and are
/// not problems; a sample with no left image at all is.
pub fn check_dataset(root: &Path) -> Result<CheckReport, DatasetError> {
    let samples = list_samples(root)?;
    let per_sample = check_in_parallel(&samples);
    let samples_ok = per_sample.iter().filter(|p| p.is_empty()).count();
    let mut problems: Vec<Problem> = per_sample.into_iter().flatten().collect();
    if samples.is_empty() {
        problems.push(Problem {
            file: root.display().to_string(),
            reason: format!(
                "no sample directories (sub-directories with `{}/`) found",
                layout::OBSERVATION_START
            ),
        });
    }
    Ok(CheckReport {
        root: root.display().to_string(),
        samples: samples.len(),
        samples_ok,
        problems,
    })
}

/// Full decodes dominate the run time, so samples are spread over the cores;
/// results keep the sample order so reports are reproducible.
fn check_in_parallel(samples: &[PathBuf]) -> Vec<Vec<Problem>> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(samples.len())
        .max(1);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Vec<Problem>>>> = Mutex::new(vec![None; samples.len()]);
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(dir) = samples.get(i) else { break };
                let problems = check_sample(dir);
                tracing::debug!(sample = %dir.display(), problems = problems.len(), "checked");
                // A poisoned lock only means another worker panicked; the
                // slots it guards are still valid.
                let mut slots = results.lock().unwrap_or_else(|e| e.into_inner());
                slots[i] = Some(problems);
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .map(Option::unwrap_or_default)
        .collect()
}

struct Collector {
    problems: Vec<Problem>,
}

impl Collector {
    fn note<T>(&mut self, file: &Path, result: Result<T, DatasetError>) -> Option<T> {
        match result {
            Ok(v) => Some(v),
            Err(e) => {
                self.problems.push(Problem::from_error(file, &e));
                None
            }
        }
    }

    fn push(&mut self, file: &Path, reason: String) {
        self.problems.push(Problem {
            file: file.display().to_string(),
            reason,
        });
    }
}

fn check_sample(dir: &Path) -> Vec<Problem> {
    let mut c = Collector { problems: Vec::new() };

    let start = dir.join(layout::OBSERVATION_START);
    let intrinsics = check_observation(&mut c, &start);
    let result = dir.join(layout::OBSERVATION_RESULT);
    if result.is_dir() {
        check_observation(&mut c, &result);
    }

    let grasp_dir = dir.join(layout::GRASP);
    let grasp_annotated = layout::GRASP_FILES.iter().any(|f| grasp_dir.join(f).exists());
    if grasp_annotated {
        let pose_path = grasp_dir.join(layout::GRASP_POSE);
        c.note(&pose_path, read_pose_json(&pose_path));
        let ann_path = grasp_dir.join(layout::GRASP_ANNOTATION);
        c.note(&ann_path, read_grasp_annotation_json(&ann_path));
    }
    let intrinsics_path = start.join(layout::CAMERA_INTRINSICS);
    let expected = intrinsics.as_ref().map(|k| ExpectedSize {
        width: k.width,
        height: k.height,
        from: &intrinsics_path,
    });
    check_image_if_present(&mut c, &grasp_dir.join(layout::FRONTAL_GRASP_JPG), expected);
    // The top-down view is a different camera in principle, so only its
    // integrity is checked, not its size.
    check_image_if_present(&mut c, &grasp_dir.join(layout::TOPDOWN_GRASP_JPG), None);

    let left_png = start.join(layout::IMAGE_LEFT);
    let frontal_jpg = grasp_dir.join(layout::FRONTAL_GRASP_JPG);
    if !left_png.exists() && !frontal_jpg.exists() {
        c.push(
            &left_png,
            format!(
                "the sample has no left image: neither this file nor {} exists",
                frontal_jpg.display()
            ),
        );
    }

    if c.problems.is_empty() {
        check_grasp_pixel(&mut c, dir);
    }
    c.problems
}

/// Checks every file of one observation directory; returns the intrinsics
/// when they parse, for the size checks that follow.
fn check_observation(c: &mut Collector, dir: &Path) -> Option<CameraIntrinsics> {
    if !dir.is_dir() {
        c.push(dir, "directory is missing (expected an observation directory)".to_owned());
        return None;
    }
    let intrinsics_path = dir.join(layout::CAMERA_INTRINSICS);
    let intrinsics = c.note(&intrinsics_path, read_intrinsics_json(&intrinsics_path));
    for name in [
        layout::CAMERA_POSE,
        layout::ARM_LEFT_POSE,
        layout::ARM_RIGHT_POSE,
        layout::ARM_LEFT_TCP_POSE,
        layout::ARM_RIGHT_TCP_POSE,
    ] {
        let path = dir.join(name);
        c.note(&path, read_pose_json(&path));
    }
    let right_cam = dir.join(layout::RIGHT_CAMERA_POSE);
    if right_cam.exists() {
        c.note(&right_cam, read_pose_json(&right_cam));
    }
    for name in [layout::ARM_LEFT_JOINTS, layout::ARM_RIGHT_JOINTS] {
        let path = dir.join(name);
        if path.exists() {
            c.note(&path, read_joints_json(&path));
        }
    }

    let expected = intrinsics.as_ref().map(|k| ExpectedSize {
        width: k.width,
        height: k.height,
        from: &intrinsics_path,
    });
    for name in [layout::IMAGE_LEFT, layout::IMAGE_RIGHT, layout::DEPTH_IMAGE_JPG] {
        check_image_if_present(c, &dir.join(name), expected);
    }
    for (name, label) in [
        (layout::DEPTH_MAP, "depth TIFF"),
        (layout::CONFIDENCE_MAP, "confidence TIFF"),
    ] {
        let path = dir.join(name);
        if path.exists() {
            c.note(&path, decode_float_tiff(&path, expected, label));
        }
    }
    let cloud = dir.join(layout::POINT_CLOUD);
    if cloud.exists() {
        if let Err(reason) = check_ply_header(&cloud) {
            c.push(&cloud, reason);
        }
    }
    intrinsics
}

fn check_image_if_present(c: &mut Collector, path: &Path, expected: Option<ExpectedSize<'_>>) {
    if path.exists() {
        c.note(path, decode_image_file(path, expected).map(drop));
    }
}

/// Only the magic is checked: parsing a multi-million-point cloud would
/// dominate the check and nothing in the cell reads it.
fn check_ply_header(path: &Path) -> Result<(), String> {
    let mut head = [0u8; 4];
    let mut file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let n = file.read(&mut head).map_err(|e| format!("cannot read: {e}"))?;
    if head[..n].starts_with(b"ply") && n >= 4 && (head[3] == b'\n' || head[3] == b'\r') {
        Ok(())
    } else {
        Err(format!(
            "not a PLY file: expected it to start with \"ply\\n\", got {:?}",
            String::from_utf8_lossy(&head[..n])
        ))
    }
}

/// Runs only on an otherwise clean sample, so a broken pose is reported once
/// (as itself) rather than again as a bad projection.
fn check_grasp_pixel(c: &mut Collector, dir: &Path) {
    let sample = match load_sample(dir) {
        Ok(s) => s,
        Err(e) => {
            c.note::<()>(dir, Err(e));
            return;
        }
    };
    let Some(grasp) = &sample.grasp else { return };
    let pose_path = dir.join(layout::GRASP).join(layout::GRASP_POSE);
    let k = &sample.observation_start.intrinsics;
    match sample.grasp_pixel() {
        None => c.push(
            &pose_path,
            format!(
                "the grasp surface point (position - {} m along the grasp z axis) is behind \
                 the camera, so it has no pixel",
                grasp.annotation.grasp_depth
            ),
        ),
        Some(px) if !k.contains(px) => c.push(
            &pose_path,
            format!(
                "the grasp projects to pixel ({:.1}, {:.1}), outside the {}x{} image",
                px[0], px[1], k.width, k.height
            ),
        ),
        Some(_) => {}
    }
}
