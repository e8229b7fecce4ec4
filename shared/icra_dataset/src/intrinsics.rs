use std::path::Path;

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use crate::error::DatasetError;
use crate::json::JsonDoc;

/// Pinhole intrinsics of the left ZED2i camera. The dataset's images are
/// already rectified, so there are no distortion terms.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraIntrinsics {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}

impl CameraIntrinsics {
    /// Pixel coordinates (u right, v down) of a point in the camera frame
    /// (Z forward, X right, Y down). `None` for points on or behind the image
    /// plane, where the projection has no meaning.
    pub fn project(&self, p_camera: &Point3<f64>) -> Option<[f64; 2]> {
        if p_camera.z.is_nan() || p_camera.z <= 0.0 {
            return None;
        }
        Some([
            self.fx * p_camera.x / p_camera.z + self.cx,
            self.fy * p_camera.y / p_camera.z + self.cy,
        ])
    }

    /// Whether a pixel coordinate falls on the sensor, pixel centres at
    /// integer coordinates (so the valid range is [-0.5, width - 0.5)).
    pub fn contains(&self, pixel: [f64; 2]) -> bool {
        let [u, v] = pixel;
        u >= -0.5 && v >= -0.5 && u < self.width as f64 - 0.5 && v < self.height as f64 - 0.5
    }
}

/// Reads `camera_intrinsics.json`: image_resolution {width, height},
/// focal_lengths_in_pixels {fx, fy}, principal_point_in_pixels {cx, cy}.
pub fn read_intrinsics_json(path: &Path) -> Result<CameraIntrinsics, DatasetError> {
    let doc = JsonDoc::read(path, "a camera intrinsics JSON")?;
    let positive = "a finite number > 0";
    Ok(CameraIntrinsics {
        width: doc.positive_u32("image_resolution.width")?,
        height: doc.positive_u32("image_resolution.height")?,
        fx: doc.number_where("focal_lengths_in_pixels.fx", positive, |x| x > 0.0)?,
        fy: doc.number_where("focal_lengths_in_pixels.fy", positive, |x| x > 0.0)?,
        cx: doc.finite("principal_point_in_pixels.cx")?,
        cy: doc.finite("principal_point_in_pixels.cy")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projects_and_rejects_points_behind() {
        let k = CameraIntrinsics { width: 100, height: 50, fx: 10.0, fy: 20.0, cx: 50.0, cy: 25.0 };
        assert_eq!(k.project(&Point3::new(1.0, -1.0, 2.0)), Some([55.0, 15.0]));
        assert_eq!(k.project(&Point3::new(1.0, 1.0, 0.0)), None);
        assert_eq!(k.project(&Point3::new(1.0, 1.0, -1.0)), None);
        assert_eq!(k.project(&Point3::new(1.0, 1.0, f64::NAN)), None);
        assert!(k.contains([0.0, 0.0]));
        assert!(!k.contains([99.6, 10.0]));
    }
}
