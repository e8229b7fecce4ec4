use nalgebra::{Isometry3, Point3};

use crate::error::{SceneError, SettingViolation};

/// A pinhole camera (the ZED's left image): optical frame, Z forward, X right,
/// Y down; pixel (u, v) = (fx X / Z + cx, fy Y / Z + cy), integer coordinates at
/// pixel centres. `world_from_camera` maps camera-frame points to the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneCamera {
    pub width: usize,
    pub height: usize,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub world_from_camera: Isometry3<f64>,
}

impl SceneCamera {
    /// Pixel coordinates (u, v) and camera-Z depth of a world point; `None` behind
    /// the camera. The pixel may lie outside the image.
    pub fn project(&self, p_world: &Point3<f64>) -> Option<[f64; 3]> {
        let p = self.world_from_camera.inverse_transform_point(p_world);
        (p.z > 0.0).then(|| [self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy, p.z])
    }

    pub fn validate(&self) -> Result<(), SceneError> {
        let bad = |field: &str, value: String, expected: &str| {
            Err(SceneError::Camera(SettingViolation {
                field: field.into(),
                value,
                expected: expected.into(),
            }))
        };
        if self.width == 0 || self.height == 0 {
            return bad("width x height", format!("{} x {}", self.width, self.height), "both > 0");
        }
        for (field, v) in [("fx", self.fx), ("fy", self.fy)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, v.to_string(), "finite and > 0");
            }
        }
        for (field, v) in [("cx", self.cx), ("cy", self.cy)] {
            if !v.is_finite() {
                return bad(field, v.to_string(), "finite");
            }
        }
        let t = &self.world_from_camera;
        if !(t.translation.vector.iter().chain(t.rotation.coords.iter()).all(|c| c.is_finite())) {
            return bad("world_from_camera", format!("{t:?}"), "finite");
        }
        Ok(())
    }
}
