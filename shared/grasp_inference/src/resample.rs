//! PIL's bilinear resize of 8-bit RGB (`Image.resize(size, Image.BILINEAR)`, which the
//! training package uses: `cedirnet.examples._resize`), reproduced operation for
//! operation from Pillow's `libImaging/Resample.c` so that the cell feeds the model the
//! bytes it was trained on:
//!
//! - it is not textbook bilinear interpolation: when shrinking, the triangle filter is
//!   widened by the scale (support = scale), so every source pixel contributes (an
//!   area-aware, antialiased filter); when enlarging it is plain bilinear with
//!   half-pixel centres;
//! - weights are computed in f64 per output pixel, normalised, then turned into
//!   fixed point with 22 fractional bits;
//! - two passes, horizontal first into an 8-bit intermediate image (rounded and
//!   clipped), then vertical; each sum starts at one half for rounding.
//!
//! The tests compare the output with PIL's on the real 2208 x 1242 sample image: equal
//! byte for byte.
//!
//! The RGB-D model's depth channel is a float image, which PIL resizes in mode `F`
//! (`ImagingResample*_32bpc`): the same taps and normalised f64 weights, sums in f64
//! from 0, stored as f32 after each pass, no rounding to bytes.

use crate::image::{CropRect, RgbImage};

const PRECISION_BITS: u32 = 32 - 8 - 2;
const HALF: i32 = 1 << (PRECISION_BITS - 1);

/// The resampling weights of one axis: for output pixel `i`, source pixels
/// `bounds[i].0 ..` (`bounds[i].1` of them) with `weights[i * ksize ..]`.
#[derive(Debug, Default)]
pub(crate) struct AxisPlan {
    in_size: usize,
    out_size: usize,
    ksize: usize,
    bounds: Vec<(usize, usize)>,
    weights: Vec<i32>,
    /// The same weights before the fixed-point conversion (the float path's).
    weights_f64: Vec<f64>,
    scratch: Vec<f64>,
}

/// Taps per output pixel for `in_size -> out_size` (PIL's `ksize`).
fn ksize(in_size: usize, out_size: usize) -> usize {
    let support = (in_size as f64 / out_size as f64).max(1.0);
    support.ceil() as usize * 2 + 1
}

fn bilinear(x: f64) -> f64 {
    let x = x.abs();
    if x < 1.0 {
        1.0 - x
    } else {
        0.0
    }
}

impl AxisPlan {
    /// Room for any `in_size <= max_in -> out_size` without allocating.
    pub fn reserve(&mut self, max_in: usize, out_size: usize) {
        let k = ksize(max_in.max(out_size), out_size);
        self.bounds.reserve(out_size.saturating_sub(self.bounds.len()));
        self.weights.reserve((out_size * k).saturating_sub(self.weights.len()));
        self.weights_f64.reserve((out_size * k).saturating_sub(self.weights_f64.len()));
        self.scratch.reserve(k.saturating_sub(self.scratch.len()));
    }

    /// PIL's `precompute_coeffs` + `normalize_coeffs_8bpc` for the box `[0, in_size)`.
    pub fn compute(&mut self, in_size: usize, out_size: usize) {
        if self.in_size == in_size && self.out_size == out_size {
            return;
        }
        let scale = in_size as f64 / out_size as f64;
        let filterscale = scale.max(1.0);
        let support = filterscale; // the bilinear filter's support is 1
        let k = ksize(in_size, out_size);
        let ss = 1.0 / filterscale;
        self.bounds.clear();
        self.weights.clear();
        self.weights.resize(out_size * k, 0);
        self.weights_f64.clear();
        self.weights_f64.resize(out_size * k, 0.0);
        for xx in 0..out_size {
            let center = (xx as f64 + 0.5) * scale;
            // C's `(int)` truncates toward zero, as `as i64` does.
            let xmin = ((center - support + 0.5) as i64).max(0) as usize;
            let xmax = ((center + support + 0.5) as i64).min(in_size as i64) as usize;
            let n = xmax - xmin;
            self.scratch.clear();
            let mut ww = 0.0;
            for x in 0..n {
                let w = bilinear((x as f64 + xmin as f64 - center + 0.5) * ss);
                self.scratch.push(w);
                ww += w;
            }
            for (x, &w) in self.scratch.iter().enumerate() {
                let w = if ww != 0.0 { w / ww } else { w };
                self.weights_f64[xx * k + x] = w;
                let fixed = w * (1u32 << PRECISION_BITS) as f64;
                self.weights[xx * k + x] = if w < 0.0 { (-0.5 + fixed) as i32 } else { (0.5 + fixed) as i32 };
            }
            self.bounds.push((xmin, n));
        }
        self.in_size = in_size;
        self.out_size = out_size;
        self.ksize = k;
    }

    fn taps(&self, i: usize) -> (usize, &[i32]) {
        let (start, n) = self.bounds[i];
        (start, &self.weights[i * self.ksize..i * self.ksize + n])
    }

    fn taps_f64(&self, i: usize) -> (usize, &[f64]) {
        let (start, n) = self.bounds[i];
        (start, &self.weights_f64[i * self.ksize..i * self.ksize + n])
    }
}

/// PIL's `clip8`: the fixed-point sum back to a byte.
#[inline]
fn clip8(v: i32) -> u8 {
    (v >> PRECISION_BITS).clamp(0, 255) as u8
}

/// Buffers of one resize: the plans of both axes, the 8-bit intermediate image and
/// the vertical pass's row of sums. Reused from frame to frame.
#[derive(Debug, Default)]
pub(crate) struct Resampler {
    horizontal: AxisPlan,
    vertical: AxisPlan,
    intermediate: Vec<u8>,
    sums: Vec<i32>,
}

impl Resampler {
    /// Room for crops up to `max_w x max_h` into `out_w x out_h` without allocating.
    pub fn reserve(&mut self, max_w: usize, max_h: usize, out_w: usize, out_h: usize) {
        self.horizontal.reserve(max_w, out_w);
        self.vertical.reserve(max_h, out_h);
        self.intermediate.reserve((out_w * 3 * max_h.max(out_h)).saturating_sub(self.intermediate.len()));
        self.sums.reserve((out_w * 3).saturating_sub(self.sums.len()));
    }

    /// Resizes `crop` of `image` to `out_w x out_h`; `sink(x, y, rgb)` gets every
    /// output pixel, row by row.
    pub fn run(&mut self, image: &RgbImage<'_>, crop: CropRect, out_w: usize, out_h: usize, mut sink: impl FnMut(usize, usize, [u8; 3])) {
        self.horizontal.compute(crop.width(), out_w);
        self.vertical.compute(crop.height(), out_h);
        // Only the source rows the vertical pass reads go through the horizontal one.
        let first = self.vertical.bounds[0].0;
        let last = self.vertical.bounds.last().map_or(first, |&(s, n)| s + n);
        let rows = last - first;
        self.intermediate.clear();
        self.intermediate.resize(rows * out_w * 3, 0);
        for r in 0..rows {
            let src = &image.row(crop.y0 + first + r)[crop.x0 * 3..crop.x1 * 3];
            let dst = &mut self.intermediate[r * out_w * 3..(r + 1) * out_w * 3];
            for xx in 0..out_w {
                let (start, k) = self.horizontal.taps(xx);
                let mut ss = [HALF; 3];
                for (j, &w) in k.iter().enumerate() {
                    let p = &src[(start + j) * 3..(start + j) * 3 + 3];
                    ss[0] += p[0] as i32 * w;
                    ss[1] += p[1] as i32 * w;
                    ss[2] += p[2] as i32 * w;
                }
                dst[xx * 3] = clip8(ss[0]);
                dst[xx * 3 + 1] = clip8(ss[1]);
                dst[xx * 3 + 2] = clip8(ss[2]);
            }
        }
        let row_len = out_w * 3;
        self.sums.clear();
        self.sums.resize(row_len, 0);
        for yy in 0..out_h {
            let (start, k) = self.vertical.taps(yy);
            self.sums.fill(HALF);
            for (j, &w) in k.iter().enumerate() {
                let r = start - first + j;
                let row = &self.intermediate[r * row_len..(r + 1) * row_len];
                for (s, &p) in self.sums.iter_mut().zip(row) {
                    *s += p as i32 * w;
                }
            }
            for xx in 0..out_w {
                let s = &self.sums[xx * 3..xx * 3 + 3];
                sink(xx, yy, [clip8(s[0]), clip8(s[1]), clip8(s[2])]);
            }
        }
    }
}

/// PIL's mode-`F` bilinear resize of one float plane, with its own buffers.
#[derive(Debug, Default)]
pub(crate) struct PlaneResampler {
    horizontal: AxisPlan,
    vertical: AxisPlan,
    intermediate: Vec<f32>,
}

impl PlaneResampler {
    pub fn reserve(&mut self, max_w: usize, max_h: usize, out_w: usize, out_h: usize) {
        self.horizontal.reserve(max_w, out_w);
        self.vertical.reserve(max_h, out_h);
        self.intermediate.reserve((out_w * max_h.max(out_h)).saturating_sub(self.intermediate.len()));
    }

    /// Resizes `crop` of the row-major `plane` (`plane_w` wide) into `out` (`out_w x out_h`).
    pub fn run(&mut self, plane: &[f32], plane_w: usize, crop: CropRect, out_w: usize, out_h: usize, out: &mut [f32]) {
        self.horizontal.compute(crop.width(), out_w);
        self.vertical.compute(crop.height(), out_h);
        let first = self.vertical.bounds[0].0;
        let last = self.vertical.bounds.last().map_or(first, |&(s, n)| s + n);
        let rows = last - first;
        self.intermediate.clear();
        self.intermediate.resize(rows * out_w, 0.0);
        for r in 0..rows {
            let y = crop.y0 + first + r;
            let src = &plane[y * plane_w + crop.x0..y * plane_w + crop.x1];
            let dst = &mut self.intermediate[r * out_w..(r + 1) * out_w];
            for (xx, d) in dst.iter_mut().enumerate() {
                let (start, k) = self.horizontal.taps_f64(xx);
                let mut ss = 0.0f64;
                for (j, &w) in k.iter().enumerate() {
                    ss += src[start + j] as f64 * w;
                }
                *d = ss as f32;
            }
        }
        for yy in 0..out_h {
            let (start, k) = self.vertical.taps_f64(yy);
            let row = &mut out[yy * out_w..(yy + 1) * out_w];
            for (xx, o) in row.iter_mut().enumerate() {
                let mut ss = 0.0f64;
                for (j, &w) in k.iter().enumerate() {
                    ss += self.intermediate[(start - first + j) * out_w + xx] as f64 * w;
                }
                *o = ss as f32;
            }
        }
    }
}

/// PIL's bilinear resize of `crop` of `image` to `out_w x out_h` RGB8 (allocates;
/// for tests and tools; the model stage resizes straight into its input tensor).
pub fn pil_bilinear_resize(image: &RgbImage<'_>, crop: CropRect, out_w: usize, out_h: usize) -> Vec<u8> {
    let mut out = vec![0u8; out_w * out_h * 3];
    Resampler::default().run(image, crop, out_w, out_h, |x, y, rgb| {
        out[(y * out_w + x) * 3..(y * out_w + x) * 3 + 3].copy_from_slice(&rgb);
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_size_is_the_identity() {
        let data: Vec<u8> = (0..5 * 4 * 3).map(|i| (i * 7 % 256) as u8).collect();
        let image = RgbImage::new(5, 4, &data).unwrap();
        assert_eq!(pil_bilinear_resize(&image, CropRect::full(5, 4), 5, 4), data);
    }

    #[test]
    fn a_constant_image_stays_constant_at_any_scale() {
        let data = vec![200u8; 37 * 23 * 3];
        let image = RgbImage::new(37, 23, &data).unwrap();
        for (w, h) in [(5, 3), (64, 48), (37, 7)] {
            assert!(pil_bilinear_resize(&image, CropRect::full(37, 23), w, h).iter().all(|&v| v == 200), "{w}x{h}");
        }
    }

    #[test]
    fn shrinking_averages_every_source_pixel() {
        // Halving a 1-row stripe 0,255,0,255 averages pairs (support 2): not the
        // 0 or 255 that point-sampled bilinear interpolation would give.
        let row: Vec<u8> = (0..8).flat_map(|i| [if i % 2 == 0 { 0 } else { 255 }; 3]).collect();
        let image = RgbImage::new(8, 1, &row).unwrap();
        let out = pil_bilinear_resize(&image, CropRect::full(8, 1), 4, 1);
        assert!(out.iter().all(|&v| (100..=155).contains(&v)), "{out:?}");
    }

    #[test]
    fn float_planes_keep_constants_and_average_when_shrinking() {
        let plane = vec![0.25f32; 37 * 23];
        let mut out = vec![0.0f32; 5 * 3];
        PlaneResampler::default().run(&plane, 37, CropRect::full(37, 23), 5, 3, &mut out);
        assert!(out.iter().all(|&v| (v - 0.25).abs() < 1e-7), "{out:?}");
        let stripe: Vec<f32> = (0..8).map(|i| if i % 2 == 0 { 0.0 } else { 1.0 }).collect();
        let mut half = vec![0.0f32; 4];
        PlaneResampler::default().run(&stripe, 8, CropRect::full(8, 1), 4, 1, &mut half);
        assert!(half.iter().all(|&v| (0.4..=0.6).contains(&v)), "{half:?}");
    }

    #[test]
    fn plans_are_reused_without_allocating() {
        let mut plan = AxisPlan::default();
        plan.reserve(2208, 768);
        let capacity = (plan.bounds.capacity(), plan.weights.capacity(), plan.scratch.capacity());
        for n in [2208, 1000, 768, 500, 17] {
            plan.compute(n, 768);
        }
        assert_eq!(capacity, (plan.bounds.capacity(), plan.weights.capacity(), plan.scratch.capacity()));
    }
}
