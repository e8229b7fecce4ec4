//! The camera image as the model stage receives it, and the crop taken from it.

use crate::error::InferenceError;

/// A borrowed RGB8 image: row-major, 3 bytes per pixel, no row padding.
#[derive(Clone, Copy, Debug)]
pub struct RgbImage<'a> {
    width: usize,
    height: usize,
    data: &'a [u8],
}

impl<'a> RgbImage<'a> {
    pub fn new(width: usize, height: usize, data: &'a [u8]) -> Result<RgbImage<'a>, InferenceError> {
        let expected = width.checked_mul(height).and_then(|n| n.checked_mul(3));
        if width == 0 || height == 0 || expected != Some(data.len()) {
            return Err(InferenceError::argument(
                "image",
                format!("{width} x {height} x 3 = {} bytes of RGB8", expected.map_or("overflow".into(), |n| n.to_string())),
                format!("{} bytes", data.len()),
            ));
        }
        Ok(RgbImage { width, height, data })
    }

    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    pub fn data(&self) -> &'a [u8] {
        self.data
    }

    /// The `width * 3` bytes of row `y`.
    pub(crate) fn row(&self, y: usize) -> &'a [u8] {
        &self.data[y * self.width * 3..(y + 1) * self.width * 3]
    }
}

/// The RGB-D model's fourth input channel at the camera image's resolution: the depth
/// encoding of SPEC §2 (signed distance to the world XZ-plane through the holding
/// gripper, [-0.5, 0.5] m -> [-1, 1], 0 without depth), computed by the caller, who
/// knows the geometry (`grasp_detection`). Cropped and resized with the image.
#[derive(Clone, Copy, Debug)]
pub struct DepthChannel<'a> {
    width: usize,
    height: usize,
    data: &'a [f32],
}

impl<'a> DepthChannel<'a> {
    pub fn new(width: usize, height: usize, data: &'a [f32]) -> Result<DepthChannel<'a>, InferenceError> {
        if data.len() != width * height {
            return Err(InferenceError::argument("depth channel", format!("{} values ({width} x {height})", width * height), data.len().to_string()));
        }
        Ok(DepthChannel { width, height, data })
    }

    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    pub fn data(&self) -> &'a [f32] {
        self.data
    }
}

/// Pixel bounds `[x0, x1) x [y0, y1)` (x column, y row), as `icra_dataset::Crop` and
/// `cedirnet.crop` give them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CropRect {
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
}

impl CropRect {
    pub fn new(x0: usize, y0: usize, x1: usize, y1: usize) -> CropRect {
        CropRect { x0, y0, x1, y1 }
    }

    /// The whole image.
    pub fn full(width: usize, height: usize) -> CropRect {
        CropRect { x0: 0, y0: 0, x1: width, y1: height }
    }

    pub fn width(&self) -> usize {
        self.x1.saturating_sub(self.x0)
    }
    pub fn height(&self) -> usize {
        self.y1.saturating_sub(self.y0)
    }

    /// Non-empty and inside a `width x height` image.
    pub fn check(&self, width: usize, height: usize) -> Result<(), InferenceError> {
        if self.x0 < self.x1 && self.y0 < self.y1 && self.x1 <= width && self.y1 <= height {
            return Ok(());
        }
        Err(InferenceError::argument(
            "crop",
            format!("a non-empty [x0, y0, x1, y1) inside the {width} x {height} image"),
            format!("[{}, {}, {}, {})", self.x0, self.y0, self.x1, self.y1),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_and_crops_are_checked() {
        let data = vec![0u8; 4 * 2 * 3];
        assert!(RgbImage::new(4, 2, &data).is_ok());
        let err = RgbImage::new(4, 3, &data).unwrap_err().to_string();
        assert!(err.contains("36 bytes") && err.contains("24 bytes"), "{err}");
        assert!(CropRect::new(0, 0, 4, 2).check(4, 2).is_ok());
        let err = CropRect::new(2, 0, 2, 2).check(4, 2).unwrap_err().to_string();
        assert!(err.contains("[2, 0, 2, 2)") && err.contains("4 x 2"), "{err}");
        assert!(CropRect::new(0, 0, 5, 2).check(4, 2).is_err());
    }
}
