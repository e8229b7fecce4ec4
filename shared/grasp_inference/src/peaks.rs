//! Grasp-point peaks of LocNet's heat map, the rule of SPEC §2 and `cedirnet.peaks`:
//! heat = relu(output); smoothed = heat convolved with a normalised 7x7 Gaussian
//! (sigma 1, zero padding); a peak is a pixel where smoothed equals its 11x11
//! neighbourhood maximum (the window clipped at the border: padding never wins) and
//! the raw heat > threshold (0.01); pixels within 5 px of the border are dropped;
//! confidence = raw heat; sorted by confidence descending, ties by row then column.
//!
//! Differences from the PyTorch code, none of which changes a peak except at exact
//! ties of nearly equal smoothed values: the Gaussian is applied as two 1-D passes
//! (the 2-D kernel is their product) with f64 sums, and the max-pool is evaluated
//! only at pixels above the threshold (the others cannot be peaks). A NaN heat pixel
//! counts as 0 (PyTorch would spread NaN through the smoothing and the pool and lose
//! every peak near it); the number of such pixels is reported.

use crate::contract::{BORDER_PX, MAX_POOL, PEAK_THRESHOLD, SMOOTH_KERNEL, SMOOTH_SIGMA};

/// The numbers of the peak rule (a LocNet card may restate them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeakSettings {
    pub threshold: f32,
    pub smooth_kernel: usize,
    pub smooth_sigma: f64,
    pub max_pool: usize,
    pub border_px: usize,
}

impl Default for PeakSettings {
    fn default() -> Self {
        PeakSettings {
            threshold: PEAK_THRESHOLD,
            smooth_kernel: SMOOTH_KERNEL,
            smooth_sigma: SMOOTH_SIGMA,
            max_pool: MAX_POOL,
            border_px: BORDER_PX,
        }
    }
}

/// A peak at pixel (x column, y row) of the heat map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    pub x: usize,
    pub y: usize,
    pub confidence: f32,
}

/// Peak search on a fixed-size heat map; all buffers allocated at construction.
#[derive(Debug)]
pub struct PeakFinder {
    settings: PeakSettings,
    width: usize,
    height: usize,
    /// 1-D Gaussian, normalised.
    kernel: Vec<f64>,
    heat: Vec<f32>,
    horizontal: Vec<f32>,
    smoothed: Vec<f32>,
    /// The best `keep` peaks, sorted.
    peaks: Vec<Peak>,
    keep: usize,
    total: usize,
    nan_pixels: usize,
}

impl PeakFinder {
    /// For `width x height` heat maps, keeping the best `keep` peaks of each.
    pub fn new(settings: PeakSettings, width: usize, height: usize, keep: usize) -> PeakFinder {
        let size = settings.smooth_kernel;
        let half = (size as f64 - 1.0) / 2.0;
        let g: Vec<f64> = (0..size).map(|i| (-(i as f64 - half).powi(2) / (2.0 * settings.smooth_sigma.powi(2))).exp()).collect();
        let sum: f64 = g.iter().sum();
        let n = width * height;
        PeakFinder {
            settings,
            width,
            height,
            kernel: g.iter().map(|v| v / sum).collect(),
            heat: vec![0.0; n],
            horizontal: vec![0.0; n],
            smoothed: vec![0.0; n],
            peaks: Vec::with_capacity(keep + 1),
            keep,
            total: 0,
            nan_pixels: 0,
        }
    }

    pub fn settings(&self) -> &PeakSettings {
        &self.settings
    }

    /// Peaks of `raw` (H x W, row-major), best first; at most `keep` of them.
    pub fn find(&mut self, raw: &[f32]) -> &[Peak] {
        assert_eq!(raw.len(), self.width * self.height, "heat map size");
        self.nan_pixels = 0;
        for (h, &r) in self.heat.iter_mut().zip(raw) {
            if r.is_nan() {
                self.nan_pixels += 1;
                *h = 0.0;
            } else {
                *h = r.max(0.0);
            }
        }
        self.smooth();
        self.peaks.clear();
        self.total = 0;
        let b = self.settings.border_px;
        let (w, h) = (self.width, self.height);
        if w <= 2 * b || h <= 2 * b {
            return &self.peaks;
        }
        for y in b..h - b {
            for x in b..w - b {
                let conf = self.heat[y * w + x];
                if conf > self.settings.threshold && self.is_local_max(x, y) {
                    self.total += 1;
                    self.insert(Peak { x, y, confidence: conf });
                }
            }
        }
        &self.peaks
    }

    /// The peaks of the last [`find`](Self::find), best first.
    pub fn peaks(&self) -> &[Peak] {
        &self.peaks
    }

    /// Peaks found by the last [`find`](Self::find), including those beyond `keep`.
    pub fn total(&self) -> usize {
        self.total
    }

    /// NaN pixels of the last heat map (counted as 0).
    pub fn nan_pixels(&self) -> usize {
        self.nan_pixels
    }

    /// The smoothed heat of the last [`find`](Self::find).
    pub fn smoothed(&self) -> &[f32] {
        &self.smoothed
    }

    /// Separable Gaussian with zero padding ('same' size).
    fn smooth(&mut self) {
        let (w, h) = (self.width, self.height);
        let r = self.kernel.len() / 2;
        for y in 0..h {
            let row = &self.heat[y * w..(y + 1) * w];
            for x in 0..w {
                let mut s = 0.0f64;
                for (k, &kv) in self.kernel.iter().enumerate() {
                    let xi = x + k;
                    if xi >= r && xi - r < w {
                        s += kv * row[xi - r] as f64;
                    }
                }
                self.horizontal[y * w + x] = s as f32;
            }
        }
        for y in 0..h {
            for x in 0..w {
                let mut s = 0.0f64;
                for (k, &kv) in self.kernel.iter().enumerate() {
                    let yi = y + k;
                    if yi >= r && yi - r < h {
                        s += kv * self.horizontal[(yi - r) * w + x] as f64;
                    }
                }
                self.smoothed[y * w + x] = s as f32;
            }
        }
    }

    /// smoothed(x, y) == max of its pool window (clipped to the map).
    fn is_local_max(&self, x: usize, y: usize) -> bool {
        let (w, h) = (self.width, self.height);
        let r = self.settings.max_pool / 2;
        let v = self.smoothed[y * w + x];
        for yy in y.saturating_sub(r)..(y + r + 1).min(h) {
            let row = &self.smoothed[yy * w..(yy + 1) * w];
            if row[x.saturating_sub(r)..(x + r + 1).min(w)].iter().any(|&n| n > v) {
                return false;
            }
        }
        true
    }

    /// Into the sorted best-`keep` list (no allocation: capacity keep + 1).
    fn insert(&mut self, p: Peak) {
        // Pixels arrive in row-major order, so among equal confidences the earlier
        // one (smaller y, then x) stays first: `cedirnet.peaks`' tie order.
        let at = self.peaks.partition_point(|q| q.confidence >= p.confidence);
        if at >= self.keep {
            return;
        }
        self.peaks.insert(at, p);
        self.peaks.truncate(self.keep);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blob(cx: f64, cy: f64, amplitude: f32) -> impl Fn(usize, usize) -> f32 {
        move |x, y| amplitude * (-((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)) / 8.0).exp() as f32
    }

    fn map(w: usize, h: usize, f: impl Fn(usize, usize) -> f32) -> Vec<f32> {
        (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect()
    }

    #[test]
    fn blobs_give_their_centres_sorted_by_height() {
        let (w, h) = (40, 30);
        let a = blob(10.0, 12.0, 0.5);
        let b = blob(28.0, 20.0, 0.9);
        let heat = map(w, h, |x, y| a(x, y) + b(x, y));
        let mut finder = PeakFinder::new(PeakSettings::default(), w, h, 64);
        let peaks = finder.find(&heat).to_vec();
        assert_eq!(peaks.len(), 2, "{peaks:?}");
        assert_eq!((peaks[0].x, peaks[0].y), (28, 20));
        assert_eq!((peaks[1].x, peaks[1].y), (10, 12));
        assert_eq!(peaks[0].confidence, heat[20 * w + 28], "confidence is the raw heat");
    }

    #[test]
    fn threshold_border_and_negative_heat() {
        let (w, h) = (30, 30);
        let mut heat = vec![-1.0f32; w * h];
        heat[15 * w + 15] = 0.0099; // under the threshold
        heat[3 * w + 15] = 1.0; // within 5 px of the top
        heat[15 * w + 25] = 1.0; // x = 25 > W - 1 - 5
        heat[15 * w + 24] = 0.0; // so that the previous one is the only max
        heat[20 * w + 8] = 0.02; // a real one
        let mut finder = PeakFinder::new(PeakSettings::default(), w, h, 64);
        let peaks = finder.find(&heat).to_vec();
        assert_eq!(peaks, vec![Peak { x: 8, y: 20, confidence: 0.02 }]);
    }

    #[test]
    fn nan_heat_counts_as_zero_and_is_reported() {
        let (w, h) = (30, 30);
        let b = blob(15.0, 15.0, 1.0);
        let mut heat = map(w, h, b);
        heat[2 * w + 2] = f32::NAN;
        heat[15 * w + 20] = f32::NAN;
        let mut finder = PeakFinder::new(PeakSettings::default(), w, h, 64);
        assert_eq!(finder.find(&heat).len(), 1);
        assert_eq!(finder.nan_pixels(), 2);
    }

    #[test]
    fn only_the_best_are_kept_but_all_are_counted() {
        let (w, h) = (80, 80);
        let mut heat = vec![0.0f32; w * h];
        for (i, (x, y)) in [(10, 10), (30, 10), (50, 10), (10, 40), (30, 40)].into_iter().enumerate() {
            heat[y * w + x] = 0.1 * (i + 1) as f32;
        }
        let mut finder = PeakFinder::new(PeakSettings::default(), w, h, 3);
        let peaks = finder.find(&heat).to_vec();
        assert_eq!(finder.total(), 5);
        assert_eq!(peaks.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>(), vec![(30, 40), (10, 40), (50, 10)]);
    }

    #[test]
    fn equal_confidences_keep_row_then_column_order() {
        let (w, h) = (80, 40);
        let mut heat = vec![0.0f32; w * h];
        for (x, y) in [(60, 20), (10, 20), (35, 10)] {
            heat[y * w + x] = 0.5;
        }
        let mut finder = PeakFinder::new(PeakSettings::default(), w, h, 64);
        let order: Vec<_> = finder.find(&heat).iter().map(|p| (p.x, p.y)).collect();
        assert_eq!(order, vec![(35, 10), (10, 20), (60, 20)]);
    }
}
