//! Step i (SPEC): where the right arm picks the cloth lying on the table, its
//! highest point, grasped from above.
//!
//! The cloth is the frame's points inside a world box and more than
//! `min_height_m` above the table top. The highest of them with support (see
//! `cloth_cloud`: a lone flying pixel is not the cloth) starts a band
//! `top_band_m` deep. The pick point's height is the band's median (half a band
//! below the top, where the fingers close round it). Its horizontal position is
//! the vertex of a quadric fitted to the band (the cap's summit) when the band is
//! a cap, and the band's median otherwise (a ridge, a plateau, too few points).
//! Why not the median throughout: the camera sees the pile obliquely (about 30°
//! down at the cell), so its samples crowd on the slope facing it and thin out
//! on the far slope; their median lies about a centimetre towards the camera on
//! a 0.12 m pile. The fit weighs the far slope by its shape, not by its samples.
//!
//! The grasp comes straight down (grasp z = world -Z). The fingers close across
//! the top's elongation when it has one: the band's points near the top of a
//! fold or ridge spread along it, and closing across pinches the ridge, whereas
//! closing along it would press both fingers onto the cloth. A round top (no
//! clear elongation) gets a fixed closing direction, world +X, so that the
//! wrist's turn is predictable from trial to trial.

use nalgebra::{Isometry3, Matrix2, Matrix3, Matrix6, Point3, Rotation3, Translation3, UnitQuaternion, Vector2, Vector3, Vector6};

use crate::camera_frame::CameraFrame;
use crate::cloth_cloud::{self, Extreme, FrameFault, InvalidOption, MAX_EXTREME_TRIES, MIN_SUPPORT, PICK_RADIUS_M, SUPPORT_RADIUS_M};

/// The top is elongated, and the fingers close across it, when the variance of
/// its band's horizontal positions along the major axis is at least this many
/// times the variance along the minor one (a length ratio of about 1.4).
pub const ELONGATION_RATIO: f64 = 2.0;
/// Fewer band points than this give no direction worth trusting.
const MIN_DIRECTION_POINTS: usize = 5;
/// Fewer band points than this give no quadric worth trusting (it has six
/// coefficients).
const MIN_FIT_POINTS: usize = 12;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TablePickOptions {
    /// World box the pile is searched in (x, y, z bounds), e.g. min
    /// [-0.3, -0.4, 0.0], max [0.3, 0.15, 0.4].
    pub region_min_m: [f64; 3],
    pub region_max_m: [f64; 3],
    /// Points lower than this above the table top (z = `table_top_z_m`) are
    /// table, not cloth (e.g. 0.01).
    pub min_height_m: f64,
    pub table_top_z_m: f64,
    /// Every n-th pixel in each direction (e.g. 2); 0 is refused by `validate`.
    pub pixel_stride: usize,
    /// The band the pick point is found in: the points within this distance below
    /// the highest, e.g. 0.01; its median is the pick point's height.
    pub top_band_m: f64,
    /// At least this many cloth points, else "no cloth on the table" (e.g. 50).
    pub min_points: usize,
}

impl Default for TablePickOptions {
    fn default() -> Self {
        TablePickOptions {
            region_min_m: [-0.3, -0.4, 0.0],
            region_max_m: [0.3, 0.15, 0.4],
            min_height_m: 0.01,
            table_top_z_m: 0.0,
            pixel_stride: 2,
            top_band_m: 0.01,
            min_points: 50,
        }
    }
}

const OPTIONS: &str = "TablePickOptions";
const REGION_MIN: [&str; 3] = ["region_min_m[0]", "region_min_m[1]", "region_min_m[2]"];
const REGION_MAX: [&str; 3] = ["region_max_m[0]", "region_max_m[1]", "region_max_m[2]"];

impl TablePickOptions {
    pub fn validate(&self) -> Result<(), InvalidOption> {
        for i in 0..3 {
            cloth_cloud::check_finite(OPTIONS, REGION_MIN[i], self.region_min_m[i])?;
            cloth_cloud::check_finite(OPTIONS, REGION_MAX[i], self.region_max_m[i])?;
            if self.region_max_m[i] <= self.region_min_m[i] {
                return Err(InvalidOption {
                    options: OPTIONS,
                    field: REGION_MAX[i],
                    value: self.region_max_m[i].to_string(),
                    expected: "greater than the same axis of region_min_m",
                });
            }
        }
        cloth_cloud::check_non_negative(OPTIONS, "min_height_m", self.min_height_m)?;
        cloth_cloud::check_finite(OPTIONS, "table_top_z_m", self.table_top_z_m)?;
        cloth_cloud::check_at_least_one(OPTIONS, "pixel_stride", self.pixel_stride)?;
        cloth_cloud::check_positive(OPTIONS, "top_band_m", self.top_band_m)?;
        cloth_cloud::check_at_least_one(OPTIONS, "min_points", self.min_points)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TablePick {
    /// The pick point, world: the cap's summit at the band's median height.
    pub point_world: Point3<f64>,
    /// At `point_world`; z = world -Z (approach from above), x = closing
    /// direction, horizontal.
    pub world_from_grasp: Isometry3<f64>,
    /// Points taken as cloth (inside the region, above `min_height_m`).
    pub cloth_points: usize,
    pub height_above_table_m: f64,
}

/// Why the frame gives no pick.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NoTablePick {
    #[error("{0}")]
    Options(#[from] InvalidOption),
    #[error("the frame's depth is synthetic (a replayed sample without depth map): the table pick needs measured depth")]
    SyntheticDepth,
    #[error("the frame has no usable depth image: {width}x{height} pixels and {depth} depth values (need one value per pixel, at least one pixel)")]
    BadFrame { width: usize, height: usize, depth: usize },
    #[error("no valid depth in the frame: none of the {sampled} sampled pixels has a finite depth > 0")]
    NoValidDepth { sampled: usize },
    #[error("no cloth on the table: {points} points inside the region higher than {min_height_m} m above the table (need {min_points})")]
    NoCloth { points: usize, min_height_m: f64, min_points: usize },
    #[error("no cloth top on the table: none of the {tried} highest of the {points} points inside the region has {MIN_SUPPORT} neighbours within {SUPPORT_RADIUS_M} m or more (scattered depth noise, not a pile)")]
    Scattered { points: usize, tried: usize },
}

impl From<FrameFault> for NoTablePick {
    fn from(f: FrameFault) -> Self {
        match f {
            FrameFault::Synthetic => NoTablePick::SyntheticDepth,
            FrameFault::Shape { width, height, depth } => NoTablePick::BadFrame { width, height, depth },
            FrameFault::NoValidDepth { sampled } => NoTablePick::NoValidDepth { sampled },
        }
    }
}

/// The highest point of the cloth on the table and a top-down grasp there.
pub fn table_pick(frame: &CameraFrame<'_>, options: &TablePickOptions) -> Result<TablePick, NoTablePick> {
    options.validate()?;
    let o = options;
    let floor = o.table_top_z_m + o.min_height_m;
    let inside = |p: &Point3<f64>| (0..3).all(|i| p[i] >= o.region_min_m[i] && p[i] <= o.region_max_m[i]) && p.z >= floor;
    let mut samples = cloth_cloud::sample_points(frame, o.pixel_stride, inside)?;
    let cloth_points = samples.len();
    if cloth_points < o.min_points {
        return Err(NoTablePick::NoCloth { points: cloth_points, min_height_m: o.min_height_m, min_points: o.min_points });
    }
    let pick = cloth_cloud::robust_extreme(&mut samples, Extreme::Highest, o.top_band_m, &frame.intrinsics, o.pixel_stride)
        .ok_or(NoTablePick::Scattered { points: cloth_points, tried: cloth_points.min(MAX_EXTREME_TRIES) })?;
    let (px, py) = cap_vertex(&pick.band, &pick.extreme, o.top_band_m).unwrap_or((pick.median.x, pick.median.y));
    let point = Point3::new(px, py, pick.median.z);
    let x = closing_direction(&pick.band);
    let z = -Vector3::z();
    let y = z.cross(&x);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let world_from_grasp = Isometry3::from_parts(Translation3::from(point.coords), UnitQuaternion::from_rotation_matrix(&rotation));
    Ok(TablePick { point_world: point, world_from_grasp, cloth_points, height_above_table_m: point.z - o.table_top_z_m })
}

/// The summit (x, y) of z = c0 + c1 X + c2 Y + c3 X² + c4 XY + c5 Y² fitted to
/// the band (least squares, X and Y from the top point for conditioning). `None`
/// unless the fit is a cap curved every way (falling at least a quarter of
/// `band_m` over [`PICK_RADIUS_M`] in every direction: a flatter axis leaves the
/// summit to noise) whose summit lies on the band, within [`PICK_RADIUS_M`] of the
/// top and [`SUPPORT_RADIUS_M`] of a band point.
fn cap_vertex(band: &[Point3<f64>], top: &Point3<f64>, band_m: f64) -> Option<(f64, f64)> {
    if band.len() < MIN_FIT_POINTS {
        return None;
    }
    let mut normal = Matrix6::zeros();
    let mut rhs = Vector6::zeros();
    for p in band {
        let (x, y) = (p.x - top.x, p.y - top.y);
        let row = Vector6::new(1.0, x, y, x * x, x * y, y * y);
        normal += row * row.transpose();
        rhs += row * p.z;
    }
    let c = normal.cholesky()?.solve(&rhs);
    let hessian = Matrix2::new(2.0 * c[3], c[4], c[4], 2.0 * c[5]);
    // The flattest direction's curvature: the larger eigenvalue.
    let flattest = (c[3] + c[5]) + ((c[3] - c[5]).powi(2) + c[4] * c[4]).sqrt();
    if flattest.is_nan() || flattest > -band_m / (2.0 * PICK_RADIUS_M * PICK_RADIUS_M) {
        return None;
    }
    let summit = hessian.lu().solve(&-Vector2::new(c[1], c[2]))?;
    let on_band = band.iter().any(|p| (p.x - top.x - summit.x).hypot(p.y - top.y - summit.y) <= SUPPORT_RADIUS_M);
    (summit.iter().all(|v| v.is_finite()) && summit.norm() <= PICK_RADIUS_M && on_band).then(|| (top.x + summit.x, top.y + summit.y))
}

/// Unit, horizontal: across the band's elongation, else world +X; of the two
/// signs the one nearer +X (the two fingers are alike, and the wrist turns less).
fn closing_direction(band: &[Point3<f64>]) -> Vector3<f64> {
    let fixed = Vector3::x();
    if band.len() < MIN_DIRECTION_POINTS {
        return fixed;
    }
    let n = band.len() as f64;
    let (mx, my) = (band.iter().map(|p| p.x).sum::<f64>() / n, band.iter().map(|p| p.y).sum::<f64>() / n);
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in band {
        let (dx, dy) = (p.x - mx, p.y - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    let (mean, spread) = ((sxx + syy) / 2.0, ((sxx - syy).powi(2) / 4.0 + sxy * sxy).sqrt());
    let (major, minor) = (mean + spread, mean - spread);
    if !(major > 0.0 && major >= ELONGATION_RATIO * minor.max(0.0)) {
        return fixed;
    }
    let across = 0.5 * (2.0 * sxy).atan2(sxx - syy) + std::f64::consts::FRAC_PI_2;
    let x = Vector3::new(across.cos(), across.sin(), 0.0);
    if x.x < 0.0 || (x.x == 0.0 && x.y < 0.0) {
        -x
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closing_goes_across_an_elongated_top_and_defaults_to_x() {
        // A ridge along world y: close along x.
        let ridge: Vec<Point3<f64>> = (0..40).map(|i| Point3::new(0.002 * (i % 4) as f64, 0.004 * i as f64, 0.1)).collect();
        let x = closing_direction(&ridge);
        assert!((x - Vector3::x()).norm() < 0.05 && x.z == 0.0, "{x}");
        // Along world x: close along y (either sign: the fingers are alike).
        let ridge: Vec<Point3<f64>> = ridge.iter().map(|p| Point3::new(p.y, p.x, p.z)).collect();
        let x = closing_direction(&ridge);
        assert!((x.y.abs() - 1.0).abs() < 1e-3 && x.x >= 0.0, "{x}");
        // Diagonal (along (1, 1)): across is (1, -1) / sqrt 2, the sign with +x.
        let diagonal: Vec<Point3<f64>> = (0..40).map(|i| Point3::new(0.004 * i as f64 + 0.001 * (i % 2) as f64, 0.004 * i as f64, 0.1)).collect();
        let x = closing_direction(&diagonal);
        assert!((x - Vector3::new(1.0, -1.0, 0.0).normalize()).norm() < 0.05, "{x}");
        // A round top, and too few points: world x.
        let round: Vec<Point3<f64>> = (0..36).map(|i| (i as f64 * 10f64.to_radians()).sin_cos()).map(|(s, c)| Point3::new(0.02 * c, 0.02 * s, 0.1)).collect();
        assert_eq!(closing_direction(&round), Vector3::x());
        assert_eq!(closing_direction(&ridge[..4]), Vector3::x());
    }

    #[test]
    fn the_summit_of_a_cap_is_found_however_it_is_sampled() {
        // A paraboloid cap at (0.01, -0.02), sampled densely on one side only.
        let z = |x: f64, y: f64| 0.1 - 4.0 * ((x - 0.01).powi(2) + (y + 0.02).powi(2));
        let mut band = Vec::new();
        for i in -10..=10 {
            for j in -10..=10 {
                let (x, y) = (0.01 + 0.004 * i as f64, -0.02 + 0.004 * j as f64);
                let n = if i < 0 { 4 } else { 1 };
                band.extend((0..n).map(|_| Point3::new(x, y, z(x, y))));
            }
        }
        let (x, y) = cap_vertex(&band, &Point3::new(0.0, 0.0, 0.1), 0.01).unwrap();
        assert!((x - 0.01).abs() < 1e-9 && (y + 0.02).abs() < 1e-9, "{x} {y}");
        // A bowl, a plane and a saddle have no summit; nor have a few points.
        let bowl: Vec<Point3<f64>> = band.iter().map(|p| Point3::new(p.x, p.y, -p.z)).collect();
        assert_eq!(cap_vertex(&bowl, &Point3::origin(), 0.01), None);
        let plane: Vec<Point3<f64>> = band.iter().map(|p| Point3::new(p.x, p.y, 0.1)).collect();
        assert_eq!(cap_vertex(&plane, &Point3::origin(), 0.01), None);
        let saddle: Vec<Point3<f64>> = band.iter().map(|p| Point3::new(p.x, p.y, p.x * p.x - p.y * p.y)).collect();
        assert_eq!(cap_vertex(&saddle, &Point3::origin(), 0.01), None);
        assert_eq!(cap_vertex(&band[..MIN_FIT_POINTS - 1], &Point3::origin(), 0.01), None);
        // A ridge, curved across but too flat along: none.
        let ridge: Vec<Point3<f64>> = band.iter().map(|p| Point3::new(p.x, p.y, 0.1 - 4.0 * p.x * p.x - 0.5 * p.y * p.y)).collect();
        assert_eq!(cap_vertex(&ridge, &Point3::origin(), 0.01), None);
        let curved: Vec<Point3<f64>> = band.iter().map(|p| Point3::new(p.x, p.y, 0.1 - 4.0 * p.x * p.x - 1.5 * p.y * p.y)).collect();
        assert!(cap_vertex(&curved, &Point3::origin(), 0.01).is_some());
        // A summit off the band (the band is one slope of a far cap): none.
        let slope: Vec<Point3<f64>> = band.iter().filter(|p| p.x > 0.03).copied().collect();
        assert_eq!(cap_vertex(&slope, &Point3::new(0.05, -0.02, 0.1), 0.01), None);
    }

    #[test]
    fn options_name_the_field_the_value_and_the_range() {
        assert_eq!(TablePickOptions::default().validate(), Ok(()));
        let e = TablePickOptions { pixel_stride: 0, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.to_string(), "TablePickOptions.pixel_stride = 0: expected an integer >= 1");
        let e = TablePickOptions { region_max_m: [0.3, -0.5, 0.4], ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.to_string(), "TablePickOptions.region_max_m[1] = -0.5: expected greater than the same axis of region_min_m");
        let e = TablePickOptions { top_band_m: f64::NAN, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.to_string(), "TablePickOptions.top_band_m = NaN: expected a finite number > 0");
        let e = TablePickOptions { min_height_m: -0.01, ..Default::default() }.validate().unwrap_err();
        assert!(e.to_string().contains("min_height_m = -0.01"), "{e}");
        assert!(TablePickOptions { min_points: 0, ..Default::default() }.validate().is_err());
        assert!(TablePickOptions { table_top_z_m: f64::INFINITY, ..Default::default() }.validate().is_err());
    }
}
