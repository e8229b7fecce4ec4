//! Camera image -> the dense model's input: crop, PIL-bilinear resize to the model
//! size (aspect not kept, as in training), RGB / 255, (x - mean) / std, CHW float32,
//! written straight into the session's input tensor; for the RGB-D model the depth
//! channel after them, cropped and resized the same way (PIL mode `F`).

use crate::error::InferenceError;
use crate::image::{CropRect, DepthChannel, RgbImage};
use crate::resample::{PlaneResampler, Resampler};

/// Preprocessing of one model size; its buffers are reused from frame to frame.
#[derive(Debug)]
pub struct Preprocessor {
    width: usize,
    height: usize,
    /// Normalised value of every byte per channel: the same f32 operations as
    /// `cedirnet.examples.input_tensor` (`x / 255`, `- mean`, `/ std`), done once.
    table: [[f32; 256]; 3],
    resampler: Resampler,
    /// Some for the RGB-D model.
    depth: Option<PlaneResampler>,
}

impl Preprocessor {
    /// For a `width x height` model input with the card's normalisation; `depth`: the
    /// RGB-D model's fourth channel.
    pub fn new(width: usize, height: usize, mean: [f32; 3], std: [f32; 3], depth: bool) -> Preprocessor {
        let mut table = [[0.0f32; 256]; 3];
        for (c, t) in table.iter_mut().enumerate() {
            for (v, out) in t.iter_mut().enumerate() {
                *out = (v as f32 / 255.0 - mean[c]) / std[c];
            }
        }
        Preprocessor { width, height, table, resampler: Resampler::default(), depth: depth.then(PlaneResampler::default) }
    }

    /// Reserves the buffers for crops up to `width x height`, so that no frame
    /// allocates. Without it the first frame of each larger crop does.
    pub fn reserve_for_image(&mut self, width: usize, height: usize) {
        self.resampler.reserve(width, height, self.width, self.height);
        if let Some(d) = &mut self.depth {
            d.reserve(width, height, self.width, self.height);
        }
    }

    /// Channels of the input tensor: 3, or 4 with depth.
    pub fn channels(&self) -> usize {
        3 + self.depth.is_some() as usize
    }

    /// Writes the model input of `crop` of `image` (and of `depth`, which the RGB-D
    /// model needs and the RGB model ignores) into `out` (3 or 4 x H x W).
    pub fn run(&mut self, image: &RgbImage<'_>, depth: Option<&DepthChannel<'_>>, crop: CropRect, out: &mut [f32]) -> Result<(), InferenceError> {
        crop.check(image.width(), image.height())?;
        let plane = self.width * self.height;
        let channels = self.channels();
        if out.len() != channels * plane {
            return Err(InferenceError::argument("input tensor", format!("{} floats ({channels} x {} x {})", channels * plane, self.height, self.width), out.len().to_string()));
        }
        let (rgb, d) = out.split_at_mut(3 * plane);
        if let Some(resampler) = &mut self.depth {
            let depth = depth.ok_or_else(|| InferenceError::argument("depth channel", "the RGB-D model's depth encoding (the card lists R, G, B, D)", "none"))?;
            if (depth.width(), depth.height()) != (image.width(), image.height()) {
                return Err(InferenceError::argument(
                    "depth channel",
                    format!("the image's size, {} x {}", image.width(), image.height()),
                    format!("{} x {}", depth.width(), depth.height()),
                ));
            }
            resampler.run(depth.data(), depth.width(), crop, self.width, self.height, d);
        }
        let (w, table) = (self.width, &self.table);
        let (r, rest) = rgb.split_at_mut(plane);
        let (g, b) = rest.split_at_mut(plane);
        self.resampler.run(image, crop, self.width, self.height, |x, y, rgb| {
            let i = y * w + x;
            r[i] = table[0][rgb[0] as usize];
            g[i] = table[1][rgb[1] as usize];
            b[i] = table[2][rgb[2] as usize];
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalisation_is_imagenet_after_division_by_255() {
        let mean = [0.485, 0.456, 0.406];
        let std = [0.229, 0.224, 0.225];
        let data = [255u8, 0, 128];
        let image = RgbImage::new(1, 1, &data).unwrap();
        let mut p = Preprocessor::new(1, 1, mean, std, false);
        let mut out = [0.0f32; 3];
        p.run(&image, None, CropRect::full(1, 1), &mut out).unwrap();
        assert_eq!(out[0], (1.0 - 0.485f32) / 0.229);
        assert_eq!(out[1], (0.0 - 0.456f32) / 0.224);
        assert_eq!(out[2], (128.0f32 / 255.0 - 0.406) / 0.225);
    }

    #[test]
    fn a_crop_outside_the_image_is_an_error() {
        let data = [0u8; 4 * 4 * 3];
        let image = RgbImage::new(4, 4, &data).unwrap();
        let mut p = Preprocessor::new(2, 2, [0.0; 3], [1.0; 3], false);
        let mut out = [0.0f32; 12];
        let err = p.run(&image, None, CropRect::new(1, 1, 5, 3), &mut out).unwrap_err().to_string();
        assert!(err.contains("crop") && err.contains("[1, 1, 5, 3)"), "{err}");
    }
}
