use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::DatasetError;
use crate::json::JsonDoc;
use crate::pose::{read_pose_json, Pose};

/// `grasp/grasp_annotation.json`: where the annotator clicked and how deep
/// the gripper goes past the cloth surface.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspAnnotation {
    pub clicked_point_frontal: [f64; 2],
    /// Older samples were annotated in the frontal view only.
    pub clicked_point_topdown: Option<[f64; 2]>,
    /// Metres along the grasp Z axis from the cloth surface to the grasp
    /// position.
    pub grasp_depth: f64,
}

/// The annotated grasp of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grasp {
    pub pose_in_world: Pose,
    pub annotation: GraspAnnotation,
}

pub fn read_grasp_annotation_json(path: &Path) -> Result<GraspAnnotation, DatasetError> {
    let doc = JsonDoc::read(path, "a grasp annotation JSON")?;
    let point = |field: &str, v: Vec<f64>| -> Result<[f64; 2], DatasetError> {
        <[f64; 2]>::try_from(v).map_err(|v| DatasetError::InvalidField {
            path: doc.path().to_path_buf(),
            field: field.to_owned(),
            expected: "2 numbers".to_owned(),
            got: format!("{} numbers", v.len()),
        })
    };
    let frontal = doc.required_number_array("clicked_point_frontal", 2)?;
    let topdown = doc.number_array("clicked_point_topdown", Some(2))?;
    Ok(GraspAnnotation {
        clicked_point_frontal: point("clicked_point_frontal", frontal)?,
        clicked_point_topdown: topdown
            .map(|v| point("clicked_point_topdown", v))
            .transpose()?,
        grasp_depth: doc.number_where("grasp_depth", "a finite number >= 0 (metres)", |x| x >= 0.0)?,
    })
}

/// Reads `grasp_pose.json` and `grasp_annotation.json` from a `grasp/` directory.
pub fn read_grasp(grasp_dir: &Path) -> Result<Grasp, DatasetError> {
    Ok(Grasp {
        pose_in_world: read_pose_json(&grasp_dir.join(crate::layout::GRASP_POSE))?,
        annotation: read_grasp_annotation_json(&grasp_dir.join(crate::layout::GRASP_ANNOTATION))?,
    })
}
