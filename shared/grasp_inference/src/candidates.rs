//! From peaks to grasp candidates in image space: the orientation read at the peak,
//! theta = atan2(sin, cos) per axis, and the peak mapped back through the crop.
//!
//! Coordinates follow the training package: a grasp at full-image pixel u lies at
//! model pixel (u - x0) * W / (x1 - x0) (`cedirnet.examples.training_example` scales
//! the labels so, pixel indices being the coordinates, no half-pixel shift), so the
//! inverse is u = x0 + x_model * (x1 - x0) / W. A peak of a LocNet that ran at another
//! size is first scaled to dense-output pixels, and the orientation is read at the
//! dense pixel it falls in, as `cedirnet.evaluate` does.

use crate::contract::Variant;
use crate::image::CropRect;
use crate::peaks::Peak;

/// One grasp candidate of a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GraspCandidate {
    /// Full-image pixel [u, v] (u column, v row).
    pub pixel: [f64; 2],
    /// Raw LocNet heat at the peak (about 1 at a confident point).
    pub confidence: f32,
    /// [roll, pitch, yaw] of the grasp relative to the camera frame, radians in
    /// (-pi, pi]. A 3-DoF model predicts yaw only: roll = pitch = 0 and `yaw_only`.
    pub euler: [f64; 3],
    pub yaw_only: bool,
    /// The peak in dense-output pixels [x, y] (continuous when LocNet ran at another size).
    pub model_pixel: [f64; 2],
    /// The peak in LocNet's heat map [x, y].
    pub heat_pixel: [usize; 2],
}

/// Why a peak gave no candidate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DropReason {
    /// An orientation channel is NaN at the peak's dense pixel.
    NanOrientation { channel: &'static str, model_pixel: [usize; 2] },
}

impl std::fmt::Display for DropReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DropReason::NanOrientation { channel, model_pixel } => {
                write!(f, "{channel} is NaN at model pixel ({}, {})", model_pixel[0], model_pixel[1])
            }
        }
    }
}

/// A peak that gave no candidate, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DroppedCandidate {
    pub heat_pixel: [usize; 2],
    pub confidence: f32,
    pub reason: DropReason,
}

/// Geometry of one frame's decoding.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Mapping {
    pub variant: Variant,
    /// Dense output size (W, H).
    pub dense: (usize, usize),
    /// LocNet heat size (W, H).
    pub heat: (usize, usize),
    pub crop: CropRect,
}

/// Appends the candidates of `peaks` (best first) to `out` until it holds `max`;
/// peaks with a NaN orientation go to `dropped`. `fields`: the dense output (N x H x W).
pub(crate) fn decode(
    peaks: &[Peak],
    fields: &[f32],
    m: &Mapping,
    max: usize,
    out: &mut Vec<GraspCandidate>,
    dropped: &mut Vec<DroppedCandidate>,
) {
    let (dw, dh) = m.dense;
    let plane = dw * dh;
    let channels = m.variant.channels();
    'peaks: for p in peaks {
        if out.len() >= max {
            break;
        }
        let mx = p.x as f64 * dw as f64 / m.heat.0 as f64;
        let my = p.y as f64 * dh as f64 / m.heat.1 as f64;
        let (ix, iy) = ((mx as usize).min(dw - 1), (my as usize).min(dh - 1));
        let mut euler = [0.0f64; 3];
        for &(axis, sin_ch, cos_ch) in m.variant.axes() {
            let s = fields[sin_ch * plane + iy * dw + ix];
            let c = fields[cos_ch * plane + iy * dw + ix];
            let bad = if s.is_nan() { Some(sin_ch) } else if c.is_nan() { Some(cos_ch) } else { None };
            if let Some(ch) = bad {
                if dropped.len() < dropped.capacity() {
                    dropped.push(DroppedCandidate {
                        heat_pixel: [p.x, p.y],
                        confidence: p.confidence,
                        reason: DropReason::NanOrientation { channel: channels[ch], model_pixel: [ix, iy] },
                    });
                }
                continue 'peaks;
            }
            euler[axis] = (s as f64).atan2(c as f64);
        }
        let sx = m.crop.width() as f64 / dw as f64;
        let sy = m.crop.height() as f64 / dh as f64;
        out.push(GraspCandidate {
            pixel: [m.crop.x0 as f64 + mx * sx, m.crop.y0 as f64 + my * sy],
            confidence: p.confidence,
            euler,
            yaw_only: m.variant == Variant::ThreeDof,
            model_pixel: [mx, my],
            heat_pixel: [p.x, p.y],
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields_6dof(w: usize, h: usize, angle: [f32; 3]) -> Vec<f32> {
        let plane = w * h;
        let mut f = vec![0.0; 10 * plane];
        for (a, &theta) in angle.iter().enumerate() {
            f[(4 + 2 * a) * plane..(5 + 2 * a) * plane].fill(theta.sin());
            f[(5 + 2 * a) * plane..(6 + 2 * a) * plane].fill(theta.cos());
        }
        f
    }

    #[test]
    fn angles_and_the_crop_mapping() {
        let f = fields_6dof(8, 4, [0.3, -1.2, 2.9]);
        let m = Mapping { variant: Variant::SixDof, dense: (8, 4), heat: (8, 4), crop: CropRect::new(100, 50, 116, 62) };
        let (mut out, mut dropped) = (Vec::with_capacity(4), Vec::with_capacity(4));
        decode(&[Peak { x: 2, y: 3, confidence: 0.7 }], &f, &m, 4, &mut out, &mut dropped);
        let c = out[0];
        assert_eq!(c.pixel, [104.0, 59.0]); // 100 + 2 * 16 / 8, 50 + 3 * 12 / 4
        for (got, want) in c.euler.iter().zip([0.3, -1.2, 2.9]) {
            assert!((got - want).abs() < 1e-6, "{got} {want}");
        }
        assert!(!c.yaw_only && dropped.is_empty());
    }

    #[test]
    fn a_smaller_heat_map_is_scaled_to_dense_pixels() {
        let f = fields_6dof(64, 48, [0.0; 3]);
        let m = Mapping { variant: Variant::SixDof, dense: (64, 48), heat: (32, 32), crop: CropRect::full(64, 48) };
        let (mut out, mut dropped) = (Vec::with_capacity(4), Vec::with_capacity(4));
        decode(&[Peak { x: 31, y: 31, confidence: 1.0 }], &f, &m, 4, &mut out, &mut dropped);
        assert_eq!(out[0].model_pixel, [62.0, 46.5]);
        assert_eq!(out[0].heat_pixel, [31, 31]);
    }

    #[test]
    fn three_dof_reads_yaw_only() {
        let plane = 4 * 4;
        let mut f = vec![0.0; 6 * plane];
        f[4 * plane..5 * plane].fill(1.0); // Dz_sin
        f[5 * plane..6 * plane].fill(0.0); // Dz_cos
        let m = Mapping { variant: Variant::ThreeDof, dense: (4, 4), heat: (4, 4), crop: CropRect::full(4, 4) };
        let (mut out, mut dropped) = (Vec::with_capacity(4), Vec::with_capacity(4));
        decode(&[Peak { x: 1, y: 1, confidence: 1.0 }], &f, &m, 4, &mut out, &mut dropped);
        assert_eq!(out[0].euler, [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        assert!(out[0].yaw_only);
    }

    #[test]
    fn nan_orientation_drops_the_candidate_with_a_reason() {
        let mut f = fields_6dof(8, 8, [0.1; 3]);
        f[6 * 64 + 2 * 8 + 5] = f32::NAN; // Dy_sin at (5, 2)
        let m = Mapping { variant: Variant::SixDof, dense: (8, 8), heat: (8, 8), crop: CropRect::full(8, 8) };
        let (mut out, mut dropped) = (Vec::with_capacity(4), Vec::with_capacity(4));
        let peaks = [Peak { x: 5, y: 2, confidence: 0.9 }, Peak { x: 1, y: 1, confidence: 0.5 }];
        decode(&peaks, &f, &m, 4, &mut out, &mut dropped);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].heat_pixel, [1, 1]);
        assert_eq!(dropped[0].reason.to_string(), "Dy_sin is NaN at model pixel (5, 2)");
    }

    #[test]
    fn at_most_max_candidates() {
        let f = fields_6dof(8, 8, [0.1; 3]);
        let m = Mapping { variant: Variant::SixDof, dense: (8, 8), heat: (8, 8), crop: CropRect::full(8, 8) };
        let peaks: Vec<Peak> = (0..8).map(|i| Peak { x: i, y: i, confidence: 1.0 - i as f32 * 0.1 }).collect();
        let (mut out, mut dropped) = (Vec::with_capacity(3), Vec::with_capacity(3));
        decode(&peaks, &f, &m, 3, &mut out, &mut dropped);
        assert_eq!(out.len(), 3);
    }
}
