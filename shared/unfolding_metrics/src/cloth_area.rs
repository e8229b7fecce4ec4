//! Cloth area from a mask (and depth):
//!
//! - competition: the sum over mask pixels of the metric area each covers,
//!   (Z / fx) (Z / fy), keeping only pixels whose depth Z lies within
//!   [`DEPTH_BAND_M`] of the mask's mean depth (flying pixels, background seen
//!   through holes);
//! - paper: the number of mask pixels times the area of one pixel at a fixed
//!   distance d, (d / fx) (d / fy), averaged over the stereo images' masks.

/// Mask pixels farther than this from the mask's mean depth are not counted, metres.
pub const DEPTH_BAND_M: f64 = 0.5;

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CompetitionArea {
    pub area_m2: f64,
    /// Mask pixels, those with a valid depth, and those counted (inside the band).
    pub mask_pixels: usize,
    pub valid_depth_pixels: usize,
    pub counted_pixels: usize,
    pub mean_depth_m: f64,
}

/// The competition's area of the cloth in `mask` (true = cloth), with `depth` in
/// metres (non-finite or <= 0: no measurement), both row-major of the same size;
/// `None` when no mask pixel has a valid depth.
pub fn competition_area(mask: &[bool], depth: &[f32], fx: f64, fy: f64) -> Option<CompetitionArea> {
    assert_eq!(mask.len(), depth.len(), "mask and depth must have the same size");
    let valid = |z: f32| z.is_finite() && z > 0.0;
    let (mut n, mut sum) = (0usize, 0.0f64);
    for (&m, &z) in mask.iter().zip(depth) {
        if m && valid(z) {
            n += 1;
            sum += z as f64;
        }
    }
    if n == 0 {
        return None;
    }
    let mean = sum / n as f64;
    let (mut area, mut counted) = (0.0f64, 0usize);
    for (&m, &z) in mask.iter().zip(depth) {
        let z = z as f64;
        if m && valid(z as f32) && (z - mean).abs() <= DEPTH_BAND_M {
            area += (z / fx) * (z / fy);
            counted += 1;
        }
    }
    Some(CompetitionArea { area_m2: area, mask_pixels: mask.iter().filter(|m| **m).count(), valid_depth_pixels: n, counted_pixels: counted, mean_depth_m: mean })
}

/// The paper's area: mean over the masks (left and, when present, right image) of
/// their pixel count, times one pixel's area at `distance_m`.
pub fn paper_area(mask_pixel_counts: &[usize], fx: f64, fy: f64, distance_m: f64) -> f64 {
    if mask_pixel_counts.is_empty() {
        return 0.0;
    }
    let mean = mask_pixel_counts.iter().sum::<usize>() as f64 / mask_pixel_counts.len() as f64;
    mean * (distance_m / fx) * (distance_m / fy)
}

/// Coverage: the area over the reference area (the same item stretched by hand).
pub fn coverage(area_m2: f64, reference_m2: f64) -> Option<f64> {
    (reference_m2 > 0.0 && reference_m2.is_finite() && area_m2.is_finite()).then(|| area_m2 / reference_m2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `w x h` image with a `mw x mh` rectangle of cloth at the top left.
    fn rectangle(w: usize, h: usize, mw: usize, mh: usize) -> Vec<bool> {
        (0..w * h).map(|i| i % w < mw && i / w < mh).collect()
    }

    #[test]
    fn a_flat_cloth_facing_the_camera_has_its_metric_area() {
        // 100 x 50 pixels at 1.2 m with fx = fy = 1000 px: each pixel 1.2 mm wide.
        let mask = rectangle(200, 100, 100, 50);
        let depth = vec![1.2f32; 200 * 100];
        let a = competition_area(&mask, &depth, 1000.0, 1000.0).unwrap();
        let expected = 5000.0 * (1.2f64 / 1000.0).powi(2);
        assert!((a.area_m2 - expected).abs() < 1e-9, "{a:?}");
        assert_eq!((a.mask_pixels, a.valid_depth_pixels, a.counted_pixels), (5000, 5000, 5000));
        assert!((paper_area(&[5000], 1000.0, 1000.0, 1.2) - expected).abs() < 1e-12);
    }

    #[test]
    fn pixels_far_from_the_mean_depth_and_holes_are_not_counted() {
        let mask = rectangle(10, 10, 10, 10);
        let mut depth = vec![1.0f32; 100];
        depth[0] = 3.0; // background through a hole: 2 m behind
        depth[1] = f32::NAN;
        depth[2] = 0.0;
        let a = competition_area(&mask, &depth, 500.0, 400.0).unwrap();
        assert_eq!((a.mask_pixels, a.valid_depth_pixels, a.counted_pixels), (100, 98, 97));
        assert!((a.mean_depth_m - (97.0 + 3.0) / 98.0).abs() < 1e-12);
        assert!((a.area_m2 - 97.0 / (500.0 * 400.0)).abs() < 1e-12);
        assert!(competition_area(&[false; 4], &[1.0; 4], 1.0, 1.0).is_none());
    }

    #[test]
    fn the_paper_averages_the_stereo_masks_and_coverage_is_a_ratio() {
        assert!((paper_area(&[1000, 1200], 1000.0, 1000.0, 1.0) - 1100.0e-6).abs() < 1e-15);
        assert_eq!(coverage(0.3, 0.5), Some(0.6));
        assert_eq!(coverage(0.3, 0.0), None);
    }
}
