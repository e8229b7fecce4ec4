//! Camera frames as the recording keeps them: the colour image box-filtered down and
//! JPEG-encoded, the depth sampled down (averaging depth across a cloth edge would
//! invent points between cloth and background) in millimetres, and the pinhole
//! scaled to match, so the viewer back-projects the depth into the 3D scene.

use cell_contract::FrameView;
use rerun::{DepthImage, EncodedImage, MediaType, Pinhole, RecordingStream};

use crate::entity_paths::{CAMERA, CAMERA_DEPTH, CAMERA_RGB};
use crate::poses::contract_transform;
use crate::RecordingError;

/// Size of an image `width x height` downscaled by the whole `factor` (the last
/// partial block dropped); at least 1 x 1.
pub fn downscaled_size(width: u32, height: u32, factor: u32) -> (u32, u32) {
    let f = factor.max(1);
    ((width / f).max(1), (height / f).max(1))
}

/// RGB8 averaged over `factor x factor` blocks.
pub fn downscale_rgb(rgb: &[u8], width: u32, height: u32, factor: u32) -> Vec<u8> {
    let f = factor.max(1).min(width).min(height) as usize;
    let (w, h) = downscaled_size(width, height, f as u32);
    let (w, h, stride) = (w as usize, h as usize, width as usize);
    let mut out = vec![0u8; w * h * 3];
    let area = (f * f) as u32;
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0u32; 3];
            for row in y * f..(y + 1) * f {
                let start = (row * stride + x * f) * 3;
                for px in rgb[start..start + f * 3].chunks_exact(3) {
                    sum[0] += px[0] as u32;
                    sum[1] += px[1] as u32;
                    sum[2] += px[2] as u32;
                }
            }
            let o = (y * w + x) * 3;
            for c in 0..3 {
                out[o + c] = ((sum[c] + area / 2) / area) as u8;
            }
        }
    }
    out
}

/// Depth in metres sampled at each block's centre, as millimetres; invalid depth
/// (NaN, <= 0, beyond 65.5 m) is 0, which the viewer shows as no depth.
pub fn downscale_depth_mm(depth: &[f32], width: u32, height: u32, factor: u32) -> Vec<u16> {
    let f = factor.max(1).min(width).min(height) as usize;
    let (w, h) = downscaled_size(width, height, f as u32);
    let (w, h, stride) = (w as usize, h as usize, width as usize);
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let d = depth[(y * f + f / 2) * stride + x * f + f / 2];
            let mm = d * 1000.0;
            out.push(if mm.is_finite() && mm >= 1.0 && mm <= u16::MAX as f32 {
                mm.round() as u16
            } else {
                0
            });
        }
    }
    out
}

pub fn encode_jpeg(rgb: &[u8], width: u32, height: u32, quality: u8) -> Result<Vec<u8>, image::ImageError> {
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, quality).encode(rgb, width, height, image::ExtendedColorType::Rgb8)?;
    Ok(jpeg)
}

/// Logs the camera's pose and pinhole, its colour image and its depth, at `factor`.
pub fn log_frame(rec: &RecordingStream, view: &FrameView<'_>, factor: u32, jpeg_quality: u8) -> Result<(), RecordingError> {
    let h = view.header;
    let f = factor.max(1).min(h.width).min(h.height);
    let (w, hh) = downscaled_size(h.width, h.height, f);
    let k = &h.intrinsics;
    let s = f as f64;
    rec.log(CAMERA, &contract_transform(&h.world_from_camera))?;
    rec.log(
        CAMERA,
        &Pinhole::from_focal_length_and_resolution([(k.fx / s) as f32, (k.fy / s) as f32], [w as f32, hh as f32])
            .with_principal_point([(k.cx / s) as f32, (k.cy / s) as f32]),
    )?;
    let rgb = downscale_rgb(view.rgb, h.width, h.height, f);
    let jpeg = encode_jpeg(&rgb, w, hh, jpeg_quality).map_err(|e| RecordingError::Encode(format!("JPEG of frame {}: {e}", h.header.sequence)))?;
    rec.log(CAMERA_RGB, &EncodedImage::from_file_contents(jpeg).with_media_type(MediaType::jpeg()))?;
    let depth = downscale_depth_mm(view.depth, h.width, h.height, f);
    let bytes: Vec<u8> = depth.iter().flat_map(|d| d.to_le_bytes()).collect();
    rec.log(CAMERA_DEPTH, &DepthImage::from_gray16(bytes, [w, hh]).with_meter(1000.0_f32))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rgb_is_averaged_over_blocks() {
        // 4 x 2 image, factor 2: two blocks, one of values 0/4/8/12, one constant.
        let mut rgb = vec![0u8; 4 * 2 * 3];
        for (i, v) in [(0, 0u8), (1, 4), (4, 8), (5, 12)] {
            rgb[i * 3..i * 3 + 3].fill(v);
        }
        for i in [2, 3, 6, 7] {
            rgb[i * 3..i * 3 + 3].copy_from_slice(&[10, 20, 30]);
        }
        assert_eq!(downscale_rgb(&rgb, 4, 2, 2), vec![6, 6, 6, 10, 20, 30]);
        assert_eq!(downscaled_size(2208, 1242, 4), (552, 310));
        assert_eq!(downscaled_size(3, 3, 8), (1, 1));
    }

    #[test]
    fn depth_is_sampled_in_millimetres_with_invalid_as_zero() {
        // 4 x 4, factor 2: block centres at (1,1), (3,1), (1,3), (3,3).
        let mut depth = vec![0.5f32; 16];
        depth[5] = 1.25;
        depth[7] = f32::NAN;
        depth[13] = -1.0;
        depth[15] = 70.0;
        assert_eq!(downscale_depth_mm(&depth, 4, 4, 2), vec![1250, 0, 0, 0]);
        depth[15] = 2.0;
        assert_eq!(downscale_depth_mm(&depth, 4, 4, 2)[3], 2000);
    }

    #[test]
    fn jpeg_decodes_to_the_logged_size() {
        let rgb = downscale_rgb(&vec![128u8; 64 * 32 * 3], 64, 32, 4);
        let jpeg = encode_jpeg(&rgb, 16, 8, 85).unwrap();
        let back = image::load_from_memory_with_format(&jpeg, image::ImageFormat::Jpeg).unwrap();
        assert_eq!((back.width(), back.height()), (16, 8));
    }
}
