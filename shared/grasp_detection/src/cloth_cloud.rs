//! What the step i and ii locators share: the frame's sampled pixels as world
//! points, and the cloth's robust extreme (highest or lowest) with the median of
//! the band next to it.
//!
//! Why a support rule and not simply the extreme point: the median band alone
//! does not protect against a single flying pixel far above (or below) the
//! cloth, since such a pixel is then alone in its own band. The extreme is
//! therefore the first point, in height order, that has [`MIN_SUPPORT`] other
//! points of the cloud within [`support_radius`]; isolated depth noise has none.

use cell_contract::CameraIntrinsics;
use nalgebra::{Point3, Vector3};

use crate::camera_frame::CameraFrame;
use crate::grasp_pose::back_project;

/// Neighbours a point needs to be the cloth's extreme, itself not counted. Three
/// keeps out a lone flying pixel and small clusters of them, yet a pointed
/// corner sampled at the usual stride has several times that many.
pub const MIN_SUPPORT: usize = 3;
/// Smallest neighbourhood the support is counted in, metres.
pub const SUPPORT_RADIUS_M: f64 = 0.02;
/// The neighbourhood is also at least this many sample spacings, so that a
/// coarse stride or a far cloth does not turn real cloth into "noise".
const SUPPORT_SPACINGS: f64 = 3.0;
/// A neighbourhood beyond this would let noise borrow support from the cloth
/// far away, metres.
const MAX_SUPPORT_RADIUS_M: f64 = 0.1;
/// The band's points are taken within this horizontal distance of the extreme:
/// two separate lobes at similar heights would otherwise have their median in
/// the air between them. About a gripper's reach around its fingertips.
pub const PICK_RADIUS_M: f64 = 0.05;
/// Points tried as the extreme, at most, before the cloud is called scattered:
/// each try scans the points near its height, so a frame of noise would
/// otherwise cost the square of its points.
pub const MAX_EXTREME_TRIES: usize = 1000;

/// An option outside its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{options}.{field} = {value}: expected {expected}")]
pub struct InvalidOption {
    /// The options struct, e.g. `TablePickOptions`.
    pub options: &'static str,
    pub field: &'static str,
    pub value: String,
    pub expected: &'static str,
}

pub(crate) fn check_finite(options: &'static str, field: &'static str, value: f64) -> Result<(), InvalidOption> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(InvalidOption { options, field, value: value.to_string(), expected: "a finite number" })
    }
}

pub(crate) fn check_positive(options: &'static str, field: &'static str, value: f64) -> Result<(), InvalidOption> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(InvalidOption { options, field, value: value.to_string(), expected: "a finite number > 0" })
    }
}

pub(crate) fn check_non_negative(options: &'static str, field: &'static str, value: f64) -> Result<(), InvalidOption> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(InvalidOption { options, field, value: value.to_string(), expected: "a finite number >= 0" })
    }
}

pub(crate) fn check_at_least_one(options: &'static str, field: &'static str, value: usize) -> Result<(), InvalidOption> {
    if value >= 1 {
        Ok(())
    } else {
        Err(InvalidOption { options, field, value: value.to_string(), expected: "an integer >= 1" })
    }
}

/// Why a frame gives no points at all, before any cloth is looked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum FrameFault {
    Synthetic,
    Shape { width: usize, height: usize, depth: usize },
    NoValidDepth { sampled: usize },
}

/// One sampled pixel: the world point and its depth along the camera axis (the
/// depth sets the sample spacing there).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sample {
    pub world: Point3<f64>,
    pub depth_m: f64,
}

/// Every `stride`-th pixel (each way) with a finite depth > 0, in the world, kept
/// where `keep` says so. `stride` >= 1 (the options' validation ensures it).
pub(crate) fn sample_points(frame: &CameraFrame<'_>, stride: usize, mut keep: impl FnMut(&Point3<f64>) -> bool) -> Result<Vec<Sample>, FrameFault> {
    if !frame.depth_measured {
        return Err(FrameFault::Synthetic);
    }
    let (w, h) = (frame.width, frame.height);
    let fits = w.checked_mul(h).is_some_and(|n| n > 0 && n == frame.depth.len());
    if !fits {
        return Err(FrameFault::Shape { width: w, height: h, depth: frame.depth.len() });
    }
    let stride = stride.max(1);
    let mut points = Vec::new();
    let (mut sampled, mut valid) = (0usize, 0usize);
    for v in (0..h).step_by(stride) {
        let row = &frame.depth[v * w..(v + 1) * w];
        for u in (0..w).step_by(stride) {
            sampled += 1;
            let d = row[u];
            if !(d.is_finite() && d > 0.0) {
                continue;
            }
            valid += 1;
            let p = frame.world_from_camera * back_project(&frame.intrinsics, [u as f64, v as f64], d as f64);
            // Degenerate intrinsics or extrinsics give non-finite points: not cloth.
            if p.coords.iter().all(|c| c.is_finite()) && keep(&p) {
                points.push(Sample { world: p, depth_m: d as f64 });
            }
        }
    }
    if valid == 0 {
        return Err(FrameFault::NoValidDepth { sampled });
    }
    Ok(points)
}

/// The radius the support of a sample at `depth_m` is counted in.
pub(crate) fn support_radius(k: &CameraIntrinsics, stride: usize, depth_m: f64) -> f64 {
    let spacing = depth_m * stride as f64 / k.fx.abs().min(k.fy.abs());
    if spacing.is_finite() {
        (SUPPORT_SPACINGS * spacing).clamp(SUPPORT_RADIUS_M, MAX_SUPPORT_RADIUS_M)
    } else {
        SUPPORT_RADIUS_M
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Extreme {
    Highest,
    Lowest,
}

/// The robust extreme and the band next to it.
#[derive(Clone, Debug)]
pub(crate) struct BandPick {
    /// The supported extreme point itself.
    pub extreme: Point3<f64>,
    /// Component-wise median of `band` (the upper median for an even count).
    pub median: Point3<f64>,
    /// The band's points within [`PICK_RADIUS_M`] of the extreme, horizontally.
    pub band: Vec<Point3<f64>>,
}

/// The first supported point in `which` order, and the median of the points
/// within `band_m` of its height on the cloth's side of it. `None` when none of
/// the first [`MAX_EXTREME_TRIES`] is supported. Sorts `samples`.
pub(crate) fn robust_extreme(samples: &mut [Sample], which: Extreme, band_m: f64, k: &CameraIntrinsics, stride: usize) -> Option<BandPick> {
    // Sorted from the extreme inwards, so that a point's neighbours (within r in
    // 3-D, hence within r in height) are a contiguous run around it.
    match which {
        Extreme::Highest => samples.sort_unstable_by(|a, b| b.world.z.total_cmp(&a.world.z)),
        Extreme::Lowest => samples.sort_unstable_by(|a, b| a.world.z.total_cmp(&b.world.z)),
    }
    let supported = |i: usize| {
        let p = samples[i].world;
        let r = support_radius(k, stride, samples[i].depth_m);
        let mut n = 0;
        let near = |q: &Sample| (q.world - p).norm() <= r;
        for q in samples[..i].iter().rev().take_while(|q| (q.world.z - p.z).abs() <= r) {
            n += near(q) as usize;
            if n >= MIN_SUPPORT {
                return true;
            }
        }
        for q in samples[i + 1..].iter().take_while(|q| (q.world.z - p.z).abs() <= r) {
            n += near(q) as usize;
            if n >= MIN_SUPPORT {
                return true;
            }
        }
        false
    };
    let first = (0..samples.len().min(MAX_EXTREME_TRIES)).find(|&i| supported(i))?;
    let top = samples[first].world;
    let horizontal = |p: &Point3<f64>| Vector3::new(p.x - top.x, p.y - top.y, 0.0).norm();
    // Points beyond the extreme (earlier in the order) were unsupported: noise.
    let band: Vec<Point3<f64>> = samples[first..]
        .iter()
        .take_while(|s| (s.world.z - top.z).abs() <= band_m)
        .map(|s| s.world)
        .filter(|p| horizontal(p) <= PICK_RADIUS_M)
        .collect();
    let mut axis = vec![0.0; band.len()];
    let mut median = [0.0; 3];
    for (i, m) in median.iter_mut().enumerate() {
        axis.iter_mut().zip(&band).for_each(|(a, p)| *a = p[i]);
        let mid = axis.len() / 2;
        let (_, value, _) = axis.select_nth_unstable_by(mid, f64::total_cmp);
        *m = *value;
    }
    Some(BandPick { extreme: top, median: Point3::from(median), band })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn k() -> CameraIntrinsics {
        CameraIntrinsics { fx: 1000.0, fy: 1000.0, cx: 0.0, cy: 0.0 }
    }

    fn grid(z: impl Fn(f64, f64) -> f64) -> Vec<Sample> {
        let mut s = Vec::new();
        for i in -20..=20 {
            for j in -20..=20 {
                let (x, y) = (i as f64 * 0.005, j as f64 * 0.005);
                s.push(Sample { world: Point3::new(x, y, z(x, y)), depth_m: 1.0 });
            }
        }
        s
    }

    #[test]
    fn a_lone_outlier_is_not_the_extreme() {
        let mut s = grid(|x, y| 0.1 - x * x - y * y);
        s.push(Sample { world: Point3::new(0.05, 0.05, 0.5), depth_m: 1.0 });
        let pick = robust_extreme(&mut s, Extreme::Highest, 0.01, &k(), 1).unwrap();
        assert!((pick.median - Point3::new(0.0, 0.0, 0.1)).norm() < 0.01, "{}", pick.median);
        let pick = robust_extreme(&mut s, Extreme::Lowest, 0.0005, &k(), 1).unwrap();
        // The lowest are the four corners of the paraboloid; the band keeps one.
        assert!(pick.band.len() == 1 && (pick.median.z - (0.1 - 0.02)).abs() < 1e-12, "{:?}", pick.band);
    }

    #[test]
    fn scattered_points_have_no_extreme_and_the_radius_follows_the_spacing() {
        let mut s: Vec<Sample> = (0..10).map(|i| Sample { world: Point3::new(i as f64, 0.0, 0.0), depth_m: 1.0 }).collect();
        assert!(robust_extreme(&mut s, Extreme::Highest, 0.01, &k(), 1).is_none());
        assert!(robust_extreme(&mut [], Extreme::Lowest, 0.01, &k(), 1).is_none());
        assert_eq!(support_radius(&k(), 2, 1.0), SUPPORT_RADIUS_M);
        assert!((support_radius(&k(), 10, 1.0) - 0.03).abs() < 1e-12);
        assert_eq!(support_radius(&k(), 1000, 1.0), MAX_SUPPORT_RADIUS_M);
        let zero = CameraIntrinsics { fx: 0.0, ..k() };
        assert_eq!(support_radius(&zero, 2, 1.0), SUPPORT_RADIUS_M);
        assert_eq!(support_radius(&zero, 2, 0.0), SUPPORT_RADIUS_M);
    }
}
