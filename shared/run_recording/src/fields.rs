//! The grasp model's dense output as images, one per channel, and the crop it was
//! computed on as a box on the camera image.

use cell_contract::{FieldChannel, FieldsHeader};
use rerun::{Boxes2D, ColorModel, Image, RecordingStream};

use crate::entity_paths::{field, CAMERA_CROP};
use crate::RecordingError;

/// The whole factor that brings the larger side of `width x height` to at most `max_side`.
pub fn field_factor(width: u32, height: u32, max_side: u32) -> u32 {
    width.max(height).div_ceil(max_side.max(1)).max(1)
}

/// One plane averaged over `factor x factor` blocks (the last partial block dropped).
pub fn downscale_plane(plane: &[f32], width: u32, height: u32, factor: u32) -> (Vec<f32>, u32, u32) {
    let f = factor.max(1).min(width).min(height) as usize;
    let (w, h, stride) = (width as usize / f, height as usize / f, width as usize);
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let sum: f32 = (y * f..(y + 1) * f)
                .map(|row| plane[row * stride + x * f..row * stride + (x + 1) * f].iter().sum::<f32>())
                .sum();
            out.push(sum / (f * f) as f32);
        }
    }
    (out, w as u32, h as u32)
}

/// The crop (full-image pixels, exclusive end) on an image logged at 1/`camera_factor`.
pub fn crop_box(crop: [u32; 4], camera_factor: u32) -> ([f32; 2], [f32; 2]) {
    let s = camera_factor.max(1) as f32;
    let [x0, y0, x1, y1] = crop.map(|v| v as f32 / s);
    ([x0, y0], [x1 - x0, y1 - y0])
}

/// Logs every channel of a fields message, and its crop; a message that breaks the
/// contract is refused with the reason.
pub fn log_fields(rec: &RecordingStream, header: &FieldsHeader, planes: &[f32], max_side: u32, camera_factor: u32) -> Result<(), RecordingError> {
    header.validate(planes.len())?;
    let (min, size) = crop_box(header.crop, camera_factor);
    rec.log(
        CAMERA_CROP,
        &Boxes2D::from_mins_and_sizes([min], [size]).with_labels([format!("crop of frame {}", header.frame_sequence)]),
    )?;
    let factor = field_factor(header.width, header.height, max_side);
    for (i, &raw) in header.channels[..header.channel_count as usize].iter().enumerate() {
        let Some(channel) = FieldChannel::from_raw(raw) else { continue };
        let plane = &planes[i * header.plane_len()..(i + 1) * header.plane_len()];
        let (small, w, h) = downscale_plane(plane, header.width, header.height, factor);
        rec.log(field(channel), &Image::from_elements(&small, [w, h], ColorModel::L))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planes_shrink_by_a_whole_factor_to_the_limit() {
        assert_eq!(field_factor(192, 192, 96), 2);
        assert_eq!(field_factor(768, 512, 96), 8);
        assert_eq!(field_factor(64, 64, 96), 1);
        let plane: Vec<f32> = (0..16).map(|v| v as f32).collect();
        let (small, w, h) = downscale_plane(&plane, 4, 4, 2);
        assert_eq!((w, h), (2, 2));
        assert_eq!(small, vec![2.5, 4.5, 10.5, 12.5]);
    }

    #[test]
    fn crop_is_scaled_to_the_logged_image() {
        assert_eq!(crop_box([100, 40, 500, 440], 4), ([25.0, 10.0], [100.0, 100.0]));
    }
}
