//! Step ii (SPEC): where the left arm grasps the cloth hanging from the right
//! gripper, its lowest point, approached horizontally.
//!
//! The hanging cloth is the frame's points within `radius_m` (horizontally) of
//! the holding TCP, below the hand ([`HAND_CLEARANCE_M`] under the TCP) and more
//! than `min_height_m` above the table top, so neither the gripper nor the table
//! is taken for cloth. The lowest of them with support (see `cloth_cloud`: a
//! lone flying pixel is not the cloth) starts a band `bottom_band_m` high; the
//! grasp point is the band's component-wise median near that lowest point.
//!
//! The grasp: z = the grasping arm's approach, levelled; x (closing) = world Z ×
//! approach, horizontal and across the approach. The hanging sheet faces the
//! camera, so with the left arm coming along -y the fingers close along world x,
//! across the sheet's thickness; y = z × x is then world +Z (the hand upright).

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::camera_frame::CameraFrame;
use crate::cloth_cloud::{self, Extreme, FrameFault, InvalidOption, MAX_EXTREME_TRIES, MIN_SUPPORT, SUPPORT_RADIUS_M};

/// Points higher than this below the holding TCP are the gripper (fingers and
/// hand), not the cloth hanging from it, metres.
pub const HAND_CLEARANCE_M: f64 = 0.05;
/// An approach whose horizontal part is shorter than this fraction of its length
/// is vertical: levelling it would amplify noise into a direction.
pub const MIN_APPROACH_HORIZONTAL: f64 = 0.1;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HangingLowestOptions {
    /// Horizontal radius around the holding gripper's TCP (x, y) the hanging
    /// cloth is searched in, e.g. 0.35 m; points higher than
    /// [`HAND_CLEARANCE_M`] below the TCP are ignored (the hand itself).
    pub radius_m: f64,
    /// Points lower than this above the table are the table (e.g. 0.03).
    pub min_height_m: f64,
    pub table_top_z_m: f64,
    /// Every n-th pixel in each direction (e.g. 2); 0 is refused by `validate`.
    pub pixel_stride: usize,
    /// The grasp point is the median of the points within this distance above
    /// the lowest (e.g. 0.01).
    pub bottom_band_m: f64,
    /// At least this many cloth points, else "no hanging cloth" (e.g. 50).
    pub min_points: usize,
}

impl Default for HangingLowestOptions {
    fn default() -> Self {
        HangingLowestOptions { radius_m: 0.35, min_height_m: 0.03, table_top_z_m: 0.0, pixel_stride: 2, bottom_band_m: 0.01, min_points: 50 }
    }
}

const OPTIONS: &str = "HangingLowestOptions";

impl HangingLowestOptions {
    pub fn validate(&self) -> Result<(), InvalidOption> {
        cloth_cloud::check_positive(OPTIONS, "radius_m", self.radius_m)?;
        cloth_cloud::check_non_negative(OPTIONS, "min_height_m", self.min_height_m)?;
        cloth_cloud::check_finite(OPTIONS, "table_top_z_m", self.table_top_z_m)?;
        cloth_cloud::check_at_least_one(OPTIONS, "pixel_stride", self.pixel_stride)?;
        cloth_cloud::check_positive(OPTIONS, "bottom_band_m", self.bottom_band_m)?;
        cloth_cloud::check_at_least_one(OPTIONS, "min_points", self.min_points)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HangingLowest {
    /// The grasp point (the band's median), world.
    pub point_world: Point3<f64>,
    /// At `point_world`; z = the approach (horizontal), x = closing direction
    /// (horizontal, across the approach), y = z × x = world +Z.
    pub world_from_grasp: Isometry3<f64>,
    /// Points taken as the hanging cloth.
    pub cloth_points: usize,
    /// How far the grasp point is below the holding TCP.
    pub below_tcp_m: f64,
}

/// Why the frame gives no grasp.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NoHangingLowest {
    #[error("{0}")]
    Options(#[from] InvalidOption),
    #[error("bad approach vector ({}, {}, {}): {why}", .approach[0], .approach[1], .approach[2])]
    BadApproach { approach: [f64; 3], why: &'static str },
    #[error("the holding TCP ({}, {}, {}) is not finite", .tcp[0], .tcp[1], .tcp[2])]
    BadTcp { tcp: [f64; 3] },
    #[error("the frame's depth is synthetic (a replayed sample without depth map): the hanging cloth's lowest point needs measured depth")]
    SyntheticDepth,
    #[error("the frame has no usable depth image: {width}x{height} pixels and {depth} depth values (need one value per pixel, at least one pixel)")]
    BadFrame { width: usize, height: usize, depth: usize },
    #[error("no valid depth in the frame: none of the {sampled} sampled pixels has a finite depth > 0")]
    NoValidDepth { sampled: usize },
    #[error(
        "no hanging cloth below the gripper at ({:.3}, {:.3}, {:.3}): {points} points within {radius_m} m, between {min_height_m} m above the table and {HAND_CLEARANCE_M} m below the TCP (need {min_points})",
        .tcp[0], .tcp[1], .tcp[2]
    )]
    NoCloth { tcp: [f64; 3], points: usize, radius_m: f64, min_height_m: f64, min_points: usize },
    #[error("no lowest point of the hanging cloth: none of the {tried} lowest of its {points} points has {MIN_SUPPORT} neighbours within {SUPPORT_RADIUS_M} m or more (scattered depth noise, not a cloth)")]
    Scattered { points: usize, tried: usize },
}

impl From<FrameFault> for NoHangingLowest {
    fn from(f: FrameFault) -> Self {
        match f {
            FrameFault::Synthetic => NoHangingLowest::SyntheticDepth,
            FrameFault::Shape { width, height, depth } => NoHangingLowest::BadFrame { width, height, depth },
            FrameFault::NoValidDepth { sampled } => NoHangingLowest::NoValidDepth { sampled },
        }
    }
}

/// The approach levelled to the horizontal plane, unit.
fn level(approach: &Vector3<f64>) -> Result<Vector3<f64>, NoHangingLowest> {
    let bad = |why| Err(NoHangingLowest::BadApproach { approach: [approach.x, approach.y, approach.z], why });
    if !approach.iter().all(|c| c.is_finite()) {
        return bad("not finite");
    }
    let length = approach.norm();
    if length <= 1e-9 {
        return bad("zero");
    }
    let horizontal = Vector3::new(approach.x, approach.y, 0.0);
    if horizontal.norm() < MIN_APPROACH_HORIZONTAL * length {
        return bad("vertical (its horizontal part is under a tenth of its length)");
    }
    Ok(horizontal.normalize())
}

/// The lowest point of the cloth hanging from the gripper at `holding_tcp`
/// (world) and a horizontal grasp there. `approach`: the horizontal direction the
/// grasping arm moves in (world; levelled and normalised here; e.g. from the left
/// arm (0, -1, 0), i.e. moving toward -y).
pub fn hanging_lowest(frame: &CameraFrame<'_>, holding_tcp: &Point3<f64>, approach: &Vector3<f64>, options: &HangingLowestOptions) -> Result<HangingLowest, NoHangingLowest> {
    options.validate()?;
    let z = level(approach)?;
    let tcp = *holding_tcp;
    if !tcp.coords.iter().all(|c| c.is_finite()) {
        return Err(NoHangingLowest::BadTcp { tcp: [tcp.x, tcp.y, tcp.z] });
    }
    let o = options;
    let (floor, ceiling) = (o.table_top_z_m + o.min_height_m, tcp.z - HAND_CLEARANCE_M);
    let below = |p: &Point3<f64>| p.z >= floor && p.z <= ceiling && (p.x - tcp.x).hypot(p.y - tcp.y) <= o.radius_m;
    let mut samples = cloth_cloud::sample_points(frame, o.pixel_stride, below)?;
    let cloth_points = samples.len();
    if cloth_points < o.min_points {
        return Err(NoHangingLowest::NoCloth { tcp: [tcp.x, tcp.y, tcp.z], points: cloth_points, radius_m: o.radius_m, min_height_m: o.min_height_m, min_points: o.min_points });
    }
    let pick = cloth_cloud::robust_extreme(&mut samples, Extreme::Lowest, o.bottom_band_m, &frame.intrinsics, o.pixel_stride)
        .ok_or(NoHangingLowest::Scattered { points: cloth_points, tried: cloth_points.min(MAX_EXTREME_TRIES) })?;
    // z is horizontal and unit, so Z × z is too, and perpendicular to it.
    let x = Vector3::z().cross(&z);
    let y = z.cross(&x);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let world_from_grasp = Isometry3::from_parts(Translation3::from(pick.median.coords), UnitQuaternion::from_rotation_matrix(&rotation));
    Ok(HangingLowest { point_world: pick.median, world_from_grasp, cloth_points, below_tcp_m: tcp.z - pick.median.z })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_approach_is_levelled_or_refused_with_the_reason() {
        assert!((level(&Vector3::new(0.0, -2.0, 0.5)).unwrap() - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
        let e = level(&Vector3::zeros()).unwrap_err();
        assert_eq!(e.to_string(), "bad approach vector (0, 0, 0): zero");
        assert!(level(&Vector3::new(0.01, 0.0, -1.0)).unwrap_err().to_string().contains("vertical"));
        assert!(level(&Vector3::new(f64::NAN, 1.0, 0.0)).unwrap_err().to_string().contains("not finite"));
        assert!(level(&Vector3::new(f64::INFINITY, 1.0, 0.0)).is_err());
    }

    #[test]
    fn options_name_the_field_the_value_and_the_range() {
        assert_eq!(HangingLowestOptions::default().validate(), Ok(()));
        let e = HangingLowestOptions { radius_m: 0.0, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.to_string(), "HangingLowestOptions.radius_m = 0: expected a finite number > 0");
        let e = HangingLowestOptions { pixel_stride: 0, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.field, "pixel_stride");
        assert!(HangingLowestOptions { bottom_band_m: -1.0, ..Default::default() }.validate().is_err());
        assert!(HangingLowestOptions { min_points: 0, ..Default::default() }.validate().is_err());
    }
}
