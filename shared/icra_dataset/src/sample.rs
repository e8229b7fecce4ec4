use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;

use crate::error::DatasetError;
use crate::grasp::{read_grasp, Grasp};
use crate::layout;
use crate::observation::{load_observation, Observation};
use crate::pose::Pose;

/// One `sample_NNNNNN/` directory: its start observation and, for training
/// samples, the annotated grasp.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sample {
    pub dir: PathBuf,
    pub name: String,
    pub observation_start: Observation,
    /// `None` for samples without `grasp/` files (the competition's
    /// evaluation observations).
    pub grasp: Option<Grasp>,
}

/// Loads the geometry of a sample. Images are never decoded here, so this is
/// cheap enough to call on every sample of a dataset.
pub fn load_sample(dir: &Path) -> Result<Sample, DatasetError> {
    if !dir.is_dir() {
        return Err(if dir.exists() {
            DatasetError::NotASample {
                path: dir.to_path_buf(),
                message: "not a directory (expected a sample directory)".to_owned(),
            }
        } else {
            DatasetError::MissingFile {
                path: dir.to_path_buf(),
                what: "expected a sample directory".to_owned(),
            }
        });
    }
    let start_dir = dir.join(layout::OBSERVATION_START);
    if !start_dir.is_dir() {
        return Err(DatasetError::NotASample {
            path: dir.to_path_buf(),
            message: format!("no `{}/` directory, so this is not a sample", layout::OBSERVATION_START),
        });
    }
    let observation_start = load_observation(&start_dir)?;
    let grasp_dir = dir.join(layout::GRASP);
    // A half-present grasp is a broken sample, not an unannotated one, so
    // only the absence of both files means "no grasp".
    let has_grasp = layout::GRASP_FILES
        .iter()
        .any(|f| grasp_dir.join(f).exists());
    let grasp = if has_grasp { Some(read_grasp(&grasp_dir)?) } else { None };
    Ok(Sample {
        dir: dir.to_path_buf(),
        name: sample_name(dir),
        observation_start,
        grasp,
    })
}

fn sample_name(dir: &Path) -> String {
    let named = |p: &Path| p.file_name().map(|n| n.to_string_lossy().into_owned());
    // `.` or `..` have no file name of their own; the canonical path does.
    named(dir)
        .or_else(|| dir.canonicalize().ok().and_then(|p| named(&p)))
        .unwrap_or_else(|| dir.display().to_string())
}

/// Sample directories under `root`, sorted by name. A `root` that is itself a
/// sample yields just `[root]`, so tools accept either.
pub fn list_samples(root: &Path) -> Result<Vec<PathBuf>, DatasetError> {
    if !root.exists() {
        return Err(DatasetError::MissingFile {
            path: root.to_path_buf(),
            what: "expected a dataset or sample directory".to_owned(),
        });
    }
    if !root.is_dir() {
        return Err(DatasetError::NotASample {
            path: root.to_path_buf(),
            message: "not a directory (expected a dataset or sample directory)".to_owned(),
        });
    }
    if root.join(layout::OBSERVATION_START).is_dir() {
        return Ok(vec![root.to_path_buf()]);
    }
    let entries = std::fs::read_dir(root).map_err(|e| DatasetError::io(root, e))?;
    let mut samples = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| DatasetError::io(root, e))?;
        let path = entry.path();
        if path.join(layout::OBSERVATION_START).is_dir() {
            samples.push(path);
        }
    }
    samples.sort();
    Ok(samples)
}

impl Sample {
    /// The cloth surface point the annotator clicked, in the camera frame.
    /// The grasp position sits `grasp_depth` beyond the surface along the
    /// grasp's approach (Z) axis, so the surface is found by stepping back.
    pub fn grasp_surface_point_camera(&self) -> Option<Point3<f64>> {
        let grasp = self.grasp.as_ref()?;
        let grasp_iso = grasp.pose_in_world.to_isometry();
        let approach = grasp_iso.rotation * Vector3::z();
        let surface_world =
            Point3::from(grasp_iso.translation.vector) - approach * grasp.annotation.grasp_depth;
        Some(self.world_to_camera().transform_point(&surface_world))
    }

    /// Where the annotated grasp lands in the left image, in pixels.
    pub fn grasp_pixel(&self) -> Option<[f64; 2]> {
        let p = self.grasp_surface_point_camera()?;
        self.observation_start.intrinsics.project(&p)
    }

    /// The annotated grasp pose in the left camera frame.
    pub fn grasp_pose_in_camera(&self) -> Option<Pose> {
        let grasp = self.grasp.as_ref()?;
        let in_camera = self.world_to_camera() * grasp.pose_in_world.to_isometry();
        Some(Pose::from_isometry(&in_camera))
    }

    /// Files of the SPEC §3 layout (`observation_start/` and `grasp/`) that
    /// are absent, relative to the sample directory, sorted. The shipped
    /// samples lack the large images, so this is informative, not an error.
    pub fn missing_files(&self) -> Vec<String> {
        layout::standard_files()
            .into_iter()
            .filter(|rel| !self.dir.join(rel).exists())
            .collect()
    }

    fn world_to_camera(&self) -> Isometry3<f64> {
        self.observation_start.camera_pose_in_world.to_isometry().inverse()
    }
}
