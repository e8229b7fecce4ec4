//! Depth at a grasp pixel, robust to the holes and flying pixels of stereo depth:
//! the median of the valid values in a small square window around it.

/// Largest window side, pixels; the window's values are sorted on the stack.
pub const MAX_DEPTH_WINDOW_PX: usize = 31;

/// Why a pixel has no depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NoDepth {
    /// The pixel lies outside the depth image.
    OutsideImage { pixel: [f64; 2], width: usize, height: usize },
    /// No value of the window was finite and inside the valid range.
    NoValidValue { pixel: [i64; 2], window_px: usize, range_m: [f32; 2] },
}

impl std::fmt::Display for NoDepth {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoDepth::OutsideImage { pixel, width, height } => {
                write!(f, "pixel ({:.1}, {:.1}) is outside the {width}x{height} depth image", pixel[0], pixel[1])
            }
            NoDepth::NoValidValue { pixel, window_px, range_m } => write!(
                f,
                "no valid depth in the {window_px}x{window_px} window at ({}, {}) (valid: finite, {}..={} m)",
                pixel[0], pixel[1], range_m[0], range_m[1]
            ),
        }
    }
}

/// The median-of-window rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthWindow {
    half: usize,
    range_m: [f32; 2],
}

impl DepthWindow {
    /// `size_px`: odd, 1..=[`MAX_DEPTH_WINDOW_PX`]; `range_m`: valid depths, metres.
    /// The caller validates both (the cell description does); out-of-range values
    /// are clamped to the nearest allowed window.
    pub fn new(size_px: usize, range_m: [f32; 2]) -> Self {
        let size = size_px.clamp(1, MAX_DEPTH_WINDOW_PX) | 1;
        DepthWindow { half: size / 2, range_m }
    }

    pub fn size_px(&self) -> usize {
        2 * self.half + 1
    }

    pub fn range_m(&self) -> [f32; 2] {
        self.range_m
    }

    /// Depth (metres along the camera axis) at `pixel` [u, v] of a row-major
    /// `width x height` depth image. Pixel coordinates are pixel indices (the
    /// training package's convention), so the window is centred on the nearest index.
    /// With an even count of valid values the upper median is taken. Allocates nothing.
    pub fn depth_at(&self, depth: &[f32], width: usize, height: usize, pixel: [f64; 2]) -> Result<f32, NoDepth> {
        let (u, v) = (pixel[0].round(), pixel[1].round());
        if !(u >= 0.0 && v >= 0.0 && u < width as f64 && v < height as f64) || depth.len() < width * height {
            return Err(NoDepth::OutsideImage { pixel, width, height });
        }
        let (u, v) = (u as usize, v as usize);
        let mut values = [0.0f32; MAX_DEPTH_WINDOW_PX * MAX_DEPTH_WINDOW_PX];
        let mut n = 0;
        let [lo, hi] = self.range_m;
        for row in v.saturating_sub(self.half)..(v + self.half + 1).min(height) {
            let line = &depth[row * width..(row + 1) * width];
            for &d in &line[u.saturating_sub(self.half)..(u + self.half + 1).min(width)] {
                if d.is_finite() && d >= lo && d <= hi {
                    values[n] = d;
                    n += 1;
                }
            }
        }
        if n == 0 {
            return Err(NoDepth::NoValidValue { pixel: [u as i64, v as i64], window_px: self.size_px(), range_m: self.range_m });
        }
        let valid = &mut values[..n];
        let (_, median, _) = valid.select_nth_unstable_by(n / 2, f32::total_cmp);
        Ok(*median)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_ignores_holes_and_outliers() {
        let (w, h) = (5, 5);
        let mut depth = vec![1.0f32; w * h];
        depth[12] = f32::NAN; // the centre is a hole
        depth[0] = 9.0; // out of range
        depth[6] = 1.3; // a flying pixel inside the range
        depth[7] = 0.0; // invalid
        let window = DepthWindow::new(3, [0.2, 5.0]);
        assert_eq!(window.depth_at(&depth, w, h, [2.2, 1.8]), Ok(1.0));
        // The window is clipped at the border, not shifted.
        depth[24] = 2.0;
        depth[23] = 2.0;
        depth[19] = 2.0;
        assert_eq!(window.depth_at(&depth, w, h, [4.0, 4.0]), Ok(2.0));
    }

    #[test]
    fn an_even_count_takes_the_upper_median() {
        let depth = [1.0f32, 2.0, 3.0, 4.0];
        assert_eq!(DepthWindow::new(3, [0.2, 5.0]).depth_at(&depth, 2, 2, [0.0, 0.0]), Ok(3.0));
    }

    #[test]
    fn no_valid_value_and_outside_are_reasons() {
        let depth = [f32::NAN; 9];
        let window = DepthWindow::new(3, [0.2, 5.0]);
        let e = window.depth_at(&depth, 3, 3, [1.0, 1.0]).unwrap_err();
        assert_eq!(e.to_string(), "no valid depth in the 3x3 window at (1, 1) (valid: finite, 0.2..=5 m)");
        let e = window.depth_at(&depth, 3, 3, [3.6, 1.0]).unwrap_err();
        assert!(matches!(e, NoDepth::OutsideImage { .. }), "{e}");
        assert!(window.depth_at(&depth, 3, 3, [f64::NAN, 1.0]).is_err());
    }

    #[test]
    fn window_sizes_are_odd_and_bounded() {
        assert_eq!(DepthWindow::new(4, [0.2, 5.0]).size_px(), 5);
        assert_eq!(DepthWindow::new(0, [0.2, 5.0]).size_px(), 1);
        assert_eq!(DepthWindow::new(99, [0.2, 5.0]).size_px(), MAX_DEPTH_WINDOW_PX);
    }
}
