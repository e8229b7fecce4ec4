//! LocNet's input from the dense output: the direction field [C_cos, C_sin] (the
//! dense output lists C_sin first), at LocNet's size, at unit length.
//!
//! At another size (a LocNet exported with a fixed H, W) the field is resized as
//! `cedirnet.evaluate.locnet_heat` does: `F.interpolate(..., mode="bilinear",
//! align_corners=False)` (no antialiasing), then divided by its length
//! (clamped at 1e-6); interpolation shortens the vectors, directions do not change
//! with scale. The renormalisation is also done at the same size by default, as
//! `evaluate` does (it always renormalises), which is what the card's metrics
//! measured; LocNet was trained on unit fields.

use crate::contract::{C_COS, C_SIN};

/// Source pixels and weights of one output coordinate.
#[derive(Clone, Copy, Debug)]
struct Tap {
    i0: usize,
    i1: usize,
    l0: f32,
    l1: f32,
}

/// PyTorch's `area_pixel_compute_source_index` + `compute_indices_weights_linear`.
fn taps(in_size: usize, out_size: usize) -> Vec<Tap> {
    let scale = in_size as f32 / out_size as f32;
    (0..out_size)
        .map(|d| {
            let real = (scale * (d as f32 + 0.5) - 0.5).max(0.0);
            let i0 = (real as usize).min(in_size - 1);
            let i1 = if i0 < in_size - 1 { i0 + 1 } else { i0 };
            let l1 = (real - i0 as f32).clamp(0.0, 1.0);
            Tap { i0, i1, l0: 1.0 - l1, l1 }
        })
        .collect()
}

/// The fixed mapping from a dense output size to LocNet's input size.
#[derive(Debug)]
pub(crate) struct LocNetInput {
    src: (usize, usize),
    dst: (usize, usize),
    renormalise: bool,
    xs: Vec<Tap>,
    ys: Vec<Tap>,
}

impl LocNetInput {
    /// From `src = (W, H)` fields to a `dst = (W, H)` LocNet input.
    pub fn new(src: (usize, usize), dst: (usize, usize), renormalise: bool) -> LocNetInput {
        LocNetInput { src, dst, renormalise, xs: taps(src.0, dst.0), ys: taps(src.1, dst.1) }
    }

    pub fn resizes(&self) -> bool {
        self.src != self.dst
    }

    /// Writes [C_cos, C_sin] of `fields` (N x H x W) into `out` (2 x H' x W');
    /// returns the number of dense pixels whose direction is NaN. A NaN direction
    /// enters LocNet as (0, 0), "no direction", so that one bad pixel does not turn
    /// LocNet's whole receptive field into NaN.
    pub fn fill(&self, fields: &[f32], out: &mut [f32]) -> usize {
        let (sw, sh) = self.src;
        let (dw, dh) = self.dst;
        let plane = sw * sh;
        let s_plane = &fields[C_SIN * plane..(C_SIN + 1) * plane];
        let c_plane = &fields[C_COS * plane..(C_COS + 1) * plane];
        let nan = s_plane.iter().zip(c_plane).filter(|(s, c)| s.is_nan() || c.is_nan()).count();
        let (out_c, out_s) = out.split_at_mut(dw * dh);
        if !self.resizes() {
            out_c.copy_from_slice(c_plane);
            out_s.copy_from_slice(s_plane);
        } else {
            for (y, ty) in self.ys.iter().enumerate() {
                for (x, tx) in self.xs.iter().enumerate() {
                    let at = |p: &[f32]| {
                        let v = |yy: usize, xx: usize| p[yy * sw + xx];
                        ty.l0 * (tx.l0 * v(ty.i0, tx.i0) + tx.l1 * v(ty.i0, tx.i1)) + ty.l1 * (tx.l0 * v(ty.i1, tx.i0) + tx.l1 * v(ty.i1, tx.i1))
                    };
                    out_c[y * dw + x] = at(c_plane);
                    out_s[y * dw + x] = at(s_plane);
                }
            }
        }
        for (c, s) in out_c.iter_mut().zip(out_s.iter_mut()) {
            if c.is_nan() || s.is_nan() {
                (*c, *s) = (0.0, 0.0);
            } else if self.renormalise || self.resizes() {
                let n = (*c * *c + *s * *s).sqrt().max(1e-6);
                (*c, *s) = (*c / n, *s / n);
            }
        }
        nan
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(w: usize, h: usize, f: impl Fn(usize, usize) -> (f32, f32)) -> Vec<f32> {
        // Channels C_sin, C_cos and one more (R), as the dense output has.
        let mut out = vec![0.0; 3 * w * h];
        for y in 0..h {
            for x in 0..w {
                let (s, c) = f(x, y);
                out[y * w + x] = s;
                out[w * h + y * w + x] = c;
            }
        }
        out
    }

    #[test]
    fn same_size_swaps_the_channels_and_renormalises() {
        let f = fields(4, 2, |x, y| (x as f32, 1.0 + y as f32));
        let mut out = vec![0.0; 2 * 8];
        assert_eq!(LocNetInput::new((4, 2), (4, 2), true).fill(&f, &mut out), 0);
        let (c, s) = (out[5], out[8 + 5]); // x = 1, y = 1: sin 1, cos 2
        assert!((c - 2.0 / 5f32.sqrt()).abs() < 1e-6 && (s - 1.0 / 5f32.sqrt()).abs() < 1e-6, "{c} {s}");
        LocNetInput::new((4, 2), (4, 2), false).fill(&f, &mut out);
        assert_eq!((out[5], out[8 + 5]), (2.0, 1.0));
    }

    #[test]
    fn resizing_keeps_unit_length_and_a_constant_direction() {
        let a = 0.7f32;
        let f = fields(64, 48, |_, _| (a.sin(), a.cos()));
        let mut out = vec![0.0; 2 * 32 * 32];
        LocNetInput::new((64, 48), (32, 32), false).fill(&f, &mut out);
        for i in 0..32 * 32 {
            assert!((out[i] - a.cos()).abs() < 1e-6 && (out[1024 + i] - a.sin()).abs() < 1e-6);
        }
    }

    #[test]
    fn torch_source_indices() {
        // F.interpolate(64 -> 32): real = 2 (d + 0.5) - 0.5 = 2d + 0.5.
        let t = taps(64, 32);
        assert_eq!((t[0].i0, t[0].i1), (0, 1));
        assert!((t[0].l1 - 0.5).abs() < 1e-7);
        assert_eq!((t[31].i0, t[31].i1), (62, 63));
        // Upscaling clamps below 0 and at the last pixel.
        let t = taps(2, 4);
        assert_eq!((t[0].i0, t[0].l1), (0, 0.0));
        assert_eq!((t[3].i0, t[3].i1), (1, 1));
    }

    #[test]
    fn nan_directions_become_zero_and_are_counted() {
        let f = fields(4, 4, |x, _| if x == 2 { (f32::NAN, 1.0) } else { (0.0, 1.0) });
        let mut out = vec![0.0; 2 * 16];
        assert_eq!(LocNetInput::new((4, 4), (4, 4), true).fill(&f, &mut out), 4);
        assert_eq!((out[2], out[16 + 2]), (0.0, 0.0));
        assert_eq!(out[1], 1.0);
    }
}
