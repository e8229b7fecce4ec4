//! The step i and ii locators on depth ray-cast from known scenes through a
//! pinhole camera where the cell's ZED2i stands: the highest point of a pile on
//! the table, the lowest corner of a sheet hanging from a gripper, and the frames
//! they must refuse with the reason.

use std::sync::OnceLock;

use cell_contract::transform_conversion::isometry_to_transform;
use cell_contract::{CameraIntrinsics, Transform};
use grasp_detection::{
    hanging_lowest, table_pick, CameraFrame, FrameGeometry, HangingLowestOptions, NoHangingLowest, NoTablePick, TablePickOptions,
};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

const W: usize = 1280;
const H: usize = 960;
const K: CameraIntrinsics = CameraIntrinsics { fx: 900.0, fy: 900.0, cx: 639.5, cy: 479.5 };
/// The pile's peak and height.
const PEAK: [f64; 3] = [0.05, -0.12, 0.12];
const HOLDING_TCP: [f64; 3] = [0.0, -0.1, 0.9];
/// The hanging sheet's lowest corner.
const CORNER: [f64; 3] = [0.0, -0.3, 0.3];
const FROM_THE_LEFT: Vector3<f64> = Vector3::new(0.0, -1.0, 0.0);

/// At (-1.3, 0.03, 0.93) looking along world +x, 0.45 rad down: both the table
/// pile and the sheet hanging at x = 0 are in view.
fn world_from_camera() -> Isometry3<f64> {
    let look = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[-Vector3::y(), -Vector3::z(), Vector3::x()]));
    let tilt = Rotation3::from_axis_angle(&Vector3::x_axis(), -0.45);
    Isometry3::from_parts(Translation3::new(-1.3, 0.03, 0.93), UnitQuaternion::from_rotation_matrix(&(look * tilt)))
}

fn at(x: f64, y: f64, z: f64) -> Transform {
    isometry_to_transform(&Isometry3::translation(x, y, z))
}

fn frame(depth: &[f32], measured: bool) -> CameraFrame<'_> {
    let geometry = FrameGeometry {
        intrinsics: K,
        world_from_camera: isometry_to_transform(&world_from_camera()),
        world_from_arm_base: [at(0.0, 0.45, 0.0), at(0.0, -0.45, 0.0)],
        world_from_tcp: [at(0.3, 0.4, 0.6), at(HOLDING_TCP[0], HOLDING_TCP[1], HOLDING_TCP[2])],
    };
    CameraFrame::from_parts(&[], depth, W, H, &geometry, measured)
}

type V3 = [f64; 3];

fn along(o: V3, d: V3, t: f64) -> V3 {
    [o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t]
}

/// A pixel's ray in the world (origin, direction); t = depth along the camera
/// axis. Plain arrays: the test is built unoptimised and casts a million rays.
fn ray(u: usize, v: usize) -> (V3, V3) {
    let t = world_from_camera();
    let d = t.rotation * Vector3::new((u as f64 - K.cx) / K.fx, (v as f64 - K.cy) / K.fy, 1.0);
    (t.translation.vector.into(), d.into())
}

/// Depth of every pixel: the nearest hit of `scene` (NaN where it misses).
fn render(scene: impl Fn(V3, V3) -> Option<f64>) -> Vec<f32> {
    let t = world_from_camera();
    let r = t.rotation.to_rotation_matrix().into_inner();
    let o: V3 = t.translation.vector.into();
    let mut depth = vec![f32::NAN; W * H];
    for v in 0..H {
        let b = (v as f64 - K.cy) / K.fy;
        for u in 0..W {
            let a = (u as f64 - K.cx) / K.fx;
            let d = [r[(0, 0)] * a + r[(0, 1)] * b + r[(0, 2)], r[(1, 0)] * a + r[(1, 1)] * b + r[(1, 2)], r[(2, 0)] * a + r[(2, 1)] * b + r[(2, 2)]];
            if let Some(t) = scene(o, d) {
                depth[v * W + u] = t as f32;
            }
        }
    }
    depth
}

/// Each scene is rendered once per test binary.
fn cached(cell: &'static OnceLock<Vec<f32>>, scene: impl Fn(V3, V3) -> Option<f64>) -> Vec<f32> {
    cell.get_or_init(|| render(scene)).clone()
}

fn table(o: V3, d: V3) -> Option<f64> {
    (d[2] < 0.0).then(|| -o[2] / d[2])
}

/// The table with a smooth pile, height `PEAK[2]` exp(-dx²/2σx² - dy²/2σy²).
fn pile(sigma: [f64; 2]) -> impl Fn(V3, V3) -> Option<f64> {
    move |o, d| {
        let height = |p: V3| PEAK[2] * (-(p[0] - PEAK[0]).powi(2) / (2.0 * sigma[0].powi(2)) - (p[1] - PEAK[1]).powi(2) / (2.0 * sigma[1].powi(2))).exp();
        let t_ground = table(o, d)?;
        // Only the part of the ray below the peak's height can meet the pile; far
        // from it (4 σ) the pile is under 0.1 mm high and the table is the hit.
        let t_top = ((o[2] - PEAK[2]) / -d[2]).max(0.0);
        let (a, b) = (along(o, d, t_top), along(o, d, t_ground));
        let (ab, ac) = ([b[0] - a[0], b[1] - a[1]], [PEAK[0] - a[0], PEAK[1] - a[1]]);
        let s = ((ac[0] * ab[0] + ac[1] * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1])).clamp(0.0, 1.0);
        if (ac[0] - ab[0] * s).hypot(ac[1] - ab[1] * s) > 4.0 * sigma[0].max(sigma[1]) {
            return Some(t_ground);
        }
        let above = |t: f64| {
            let p = along(o, d, t);
            p[2] - height(p)
        };
        let mut t = t_top;
        while t < t_ground {
            let next = (t + 0.003).min(t_ground);
            if above(next) <= 0.0 {
                let (mut lo, mut hi) = (t, next);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if above(mid) > 0.0 {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                return Some(hi);
            }
            t = next;
        }
        Some(t_ground)
    }
}

static ROUND_PILE: OnceLock<Vec<f32>> = OnceLock::new();
static RIDGE: OnceLock<Vec<f32>> = OnceLock::new();
static BARE_TABLE: OnceLock<Vec<f32>> = OnceLock::new();
static SHEET: OnceLock<Vec<f32>> = OnceLock::new();
static SHEET_OVER_TABLE: OnceLock<Vec<f32>> = OnceLock::new();

fn round_pile() -> Vec<f32> {
    cached(&ROUND_PILE, pile([0.08, 0.08]))
}

/// A flat sheet in the plane x = 0, y in [-0.3, 0.1], from z = 0.9 down to its
/// slanted lower edge z = 0.3 + 0.5 (y + 0.3): the lowest corner is `CORNER`.
fn sheet(o: V3, d: V3) -> Option<f64> {
    if d[0] <= 0.0 {
        return None;
    }
    let t = -o[0] / d[0];
    let p = along(o, d, t);
    let bottom = CORNER[2] + 0.5 * (p[1] - CORNER[1]);
    (p[1] >= -0.3 && p[1] <= 0.1 && p[2] <= 0.9 && p[2] >= bottom).then_some(t)
}

fn sheet_over_table(o: V3, d: V3) -> Option<f64> {
    match (sheet(o, d), table(o, d)) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

fn hanging_sheet() -> Vec<f32> {
    cached(&SHEET, sheet)
}

fn hanging_sheet_over_table() -> Vec<f32> {
    cached(&SHEET_OVER_TABLE, sheet_over_table)
}

/// Puts one flying pixel where its ray crosses the height of `target` (the
/// sampled pixel nearest to `target`'s image), as stereo depth does at edges.
/// Returns the world point it makes.
fn plant_flying_pixel(depth: &mut [f32], target: Point3<f64>, stride: usize) -> Point3<f64> {
    let c = world_from_camera().inverse() * target;
    let snap = |x: f64| ((x / stride as f64).round() as usize) * stride;
    let (u, v) = (snap(K.fx * c.x / c.z + K.cx), snap(K.fy * c.y / c.z + K.cy));
    let (o, d) = ray(u, v);
    let t = (target.z - o[2]) / d[2];
    depth[v * W + u] = t as f32;
    along(o, d, t).into()
}

fn columns(pose: &Isometry3<f64>) -> [Vector3<f64>; 3] {
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    assert!((m.determinant() - 1.0).abs() < 1e-9 && (m.transpose() * m - Matrix3::identity()).abs().max() < 1e-9, "not a rotation: {m}");
    [m.column(0).into_owned(), m.column(1).into_owned(), m.column(2).into_owned()]
}

fn tcp() -> Point3<f64> {
    Point3::from(HOLDING_TCP)
}

#[test]
fn the_pile_is_picked_at_its_peak_from_straight_above() {
    let depth = round_pile();
    let pick = table_pick(&frame(&depth, true), &TablePickOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let peak = Point3::from(PEAK);
    assert!((pick.point_world - peak).norm() < 0.01, "{} vs {peak}", pick.point_world);
    assert!(pick.cloth_points > 1000, "{}", pick.cloth_points);
    assert!((pick.height_above_table_m - pick.point_world.z).abs() < 1e-12);
    assert_eq!(pick.world_from_grasp.translation.vector, pick.point_world.coords);
    let [x, y, z] = columns(&pick.world_from_grasp);
    assert!((z - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-9, "approach {z}");
    assert!(x.z.abs() < 1e-9 && (x.norm() - 1.0).abs() < 1e-9, "closing {x}");
    assert!((x.cross(&y) - z).norm() < 1e-9);
    // A round top has no direction of its own: the documented fixed one.
    assert!((x - Vector3::x()).norm() < 1e-9, "closing {x}");
}

#[test]
fn the_fingers_close_across_a_ridge() {
    // Long along world x, narrow along y.
    let depth = cached(&RIDGE, pile([0.25, 0.05]));
    let pick = table_pick(&frame(&depth, true), &TablePickOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert!((pick.point_world.xy() - Point3::from(PEAK).xy()).norm() < 0.05 && (pick.point_world.z - PEAK[2]).abs() < 0.01, "{}", pick.point_world);
    let [x, _, z] = columns(&pick.world_from_grasp);
    assert!((z + Vector3::z()).norm() < 1e-9);
    assert!(x.z.abs() < 1e-9 && x.y.abs() > 0.95, "closing {x}");
}

#[test]
fn a_single_flying_pixel_high_above_the_table_does_not_win() {
    let mut depth = round_pile();
    let clean = table_pick(&frame(&depth, true), &TablePickOptions::default()).unwrap().cloth_points;
    let fly = plant_flying_pixel(&mut depth, Point3::new(-0.2, 0.1, 0.35), 2);
    assert!(fly.x > -0.3 && fly.x < 0.3 && fly.y > -0.4 && fly.y < 0.15 && (fly.z - 0.35).abs() < 1e-9, "{fly}");
    let pick = table_pick(&frame(&depth, true), &TablePickOptions::default()).unwrap();
    // It is in the region and counted, so it is the highest point; it is not picked.
    assert_eq!(pick.cloth_points, clean + 1);
    assert!((pick.point_world - Point3::from(PEAK)).norm() < 0.01, "{}", pick.point_world);
}

#[test]
fn a_bare_table_and_too_few_points_are_no_cloth_with_the_numbers() {
    let depth = cached(&BARE_TABLE, table);
    let e = table_pick(&frame(&depth, true), &TablePickOptions::default()).unwrap_err();
    assert_eq!(e, NoTablePick::NoCloth { points: 0, min_height_m: 0.01, min_points: 50 });
    assert_eq!(e.to_string(), "no cloth on the table: 0 points inside the region higher than 0.01 m above the table (need 50)");
    let depth = round_pile();
    let e = table_pick(&frame(&depth, true), &TablePickOptions { min_points: 10_000_000, ..Default::default() }).unwrap_err();
    let NoTablePick::NoCloth { points, .. } = e else { panic!("{e}") };
    assert!(points > 1000 && e.to_string().contains(&format!("{points} points")) && e.to_string().contains("(need 10000000)"), "{e}");
}

#[test]
fn the_hanging_sheet_is_grasped_at_its_lowest_corner_along_the_approach() {
    let depth = hanging_sheet();
    let found = hanging_lowest(&frame(&depth, true), &tcp(), &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let corner = Point3::from(CORNER);
    assert!((found.point_world - corner).norm() < 0.015, "{} vs {corner}", found.point_world);
    assert!((found.below_tcp_m - (HOLDING_TCP[2] - found.point_world.z)).abs() < 1e-12);
    assert!(found.cloth_points > 1000, "{}", found.cloth_points);
    assert_eq!(found.world_from_grasp.translation.vector, found.point_world.coords);
    let [x, y, z] = columns(&found.world_from_grasp);
    assert!((z - FROM_THE_LEFT).norm() < 1e-9, "approach {z}");
    assert!((x.x.abs() - 1.0).abs() < 1e-9, "closing {x}");
    assert!((x.cross(&y) - z).norm() < 1e-9 && (y - Vector3::z()).norm() < 1e-9, "{y}");
    // A tilted, unnormalised approach is levelled to the same grasp.
    let tilted = hanging_lowest(&frame(&depth, true), &tcp(), &Vector3::new(0.0, -2.0, 0.4), &HangingLowestOptions::default()).unwrap();
    assert!(tilted.world_from_grasp.rotation.angle_to(&found.world_from_grasp.rotation) < 1e-9);
}

#[test]
fn the_table_below_the_sheet_is_not_its_lowest_point() {
    let sheet_only = hanging_sheet();
    let with_table = hanging_sheet_over_table();
    let alone = hanging_lowest(&frame(&sheet_only, true), &tcp(), &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap();
    let found = hanging_lowest(&frame(&with_table, true), &tcp(), &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap();
    assert_eq!(found, alone);
    assert!((found.point_world - Point3::from(CORNER)).norm() < 0.015, "{}", found.point_world);
    // The table is in the search radius: without the height limit it would win.
    let no_limit = hanging_lowest(&frame(&with_table, true), &tcp(), &FROM_THE_LEFT, &HangingLowestOptions { min_height_m: 0.0, ..Default::default() }).unwrap();
    assert!(no_limit.point_world.z < 0.01, "{}", no_limit.point_world);
}

#[test]
fn a_flying_pixel_under_the_sheet_is_not_its_lowest_point() {
    let mut depth = hanging_sheet();
    let fly = plant_flying_pixel(&mut depth, Point3::new(0.05, -0.15, 0.12), 2);
    assert!((fly - Point3::new(HOLDING_TCP[0], HOLDING_TCP[1], fly.z)).norm() < 0.35, "{fly}");
    let found = hanging_lowest(&frame(&depth, true), &tcp(), &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap();
    let clean = hanging_lowest(&frame(&hanging_sheet(), true), &tcp(), &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap();
    assert_eq!(found.cloth_points, clean.cloth_points + 1);
    assert!((found.point_world - Point3::from(CORNER)).norm() < 0.015, "{}", found.point_world);
}

#[test]
fn no_cloth_below_the_gripper_is_an_error_with_the_numbers() {
    let depth = hanging_sheet_over_table();
    let away = Point3::new(0.0, 0.6, 0.9);
    let e = hanging_lowest(&frame(&depth, true), &away, &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap_err();
    assert!(matches!(e, NoHangingLowest::NoCloth { points: 0, .. }), "{e}");
    assert!(e.to_string().starts_with("no hanging cloth below the gripper at (0.000, 0.600, 0.900): 0 points within 0.35 m"), "{e}");
    assert!(e.to_string().ends_with("(need 50)"), "{e}");
}

#[test]
fn synthetic_or_missing_depth_and_bad_inputs_are_refused_with_the_reason() {
    let depth = hanging_sheet_over_table();
    // Synthetic depth, whatever it shows.
    let e = table_pick(&frame(&depth, false), &TablePickOptions::default()).unwrap_err();
    assert_eq!(e, NoTablePick::SyntheticDepth);
    assert!(e.to_string().contains("synthetic (a replayed sample without depth map)"), "{e}");
    let e = hanging_lowest(&frame(&depth, false), &tcp(), &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap_err();
    assert_eq!(e, NoHangingLowest::SyntheticDepth);
    // No valid depth at all.
    let nan = vec![f32::NAN; W * H];
    let e = table_pick(&frame(&nan, true), &TablePickOptions::default()).unwrap_err();
    assert_eq!(e, NoTablePick::NoValidDepth { sampled: W * H / 4 });
    assert!(e.to_string().starts_with("no valid depth in the frame"), "{e}");
    let e = hanging_lowest(&frame(&nan, true), &tcp(), &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap_err();
    assert!(matches!(e, NoHangingLowest::NoValidDepth { .. }), "{e}");
    // Bad approach vectors.
    let e = hanging_lowest(&frame(&depth, true), &tcp(), &Vector3::zeros(), &HangingLowestOptions::default()).unwrap_err();
    assert_eq!(e.to_string(), "bad approach vector (0, 0, 0): zero");
    let e = hanging_lowest(&frame(&depth, true), &tcp(), &Vector3::new(0.0, 0.0, -1.0), &HangingLowestOptions::default()).unwrap_err();
    assert!(matches!(e, NoHangingLowest::BadApproach { .. }) && e.to_string().contains("vertical"), "{e}");
    let e = hanging_lowest(&frame(&depth, true), &tcp(), &Vector3::new(f64::NAN, -1.0, 0.0), &HangingLowestOptions::default()).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
    let e = hanging_lowest(&frame(&depth, true), &Point3::new(0.0, f64::NAN, 0.9), &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap_err();
    assert!(matches!(e, NoHangingLowest::BadTcp { .. }), "{e}");
    // Zero stride is an option error, not a hang or a panic.
    let e = table_pick(&frame(&depth, true), &TablePickOptions { pixel_stride: 0, ..Default::default() }).unwrap_err();
    assert_eq!(e.to_string(), "TablePickOptions.pixel_stride = 0: expected an integer >= 1");
    let e = hanging_lowest(&frame(&depth, true), &tcp(), &FROM_THE_LEFT, &HangingLowestOptions { pixel_stride: 0, ..Default::default() }).unwrap_err();
    assert!(matches!(e, NoHangingLowest::Options(_)), "{e}");
    // Empty frames and depth that does not fit the image.
    let empty = CameraFrame { width: 0, height: 0, depth: &[], ..frame(&depth, true) };
    assert_eq!(table_pick(&empty, &TablePickOptions::default()).unwrap_err(), NoTablePick::BadFrame { width: 0, height: 0, depth: 0 });
    assert!(matches!(hanging_lowest(&empty, &tcp(), &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap_err(), NoHangingLowest::BadFrame { .. }));
    let short = CameraFrame { depth: &depth[..W * H - 1], ..frame(&depth, true) };
    let e = table_pick(&short, &TablePickOptions::default()).unwrap_err();
    assert!(e.to_string().contains(&format!("{W}x{H} pixels and {} depth values", W * H - 1)), "{e}");
    let huge = CameraFrame { width: usize::MAX, height: 2, ..frame(&depth, true) };
    assert!(matches!(table_pick(&huge, &TablePickOptions::default()).unwrap_err(), NoTablePick::BadFrame { .. }));
}

#[test]
fn scattered_flying_pixels_are_no_cloth_top_nor_lowest_point() {
    // 64 points 6 cm apart, each alone: enough points, but none with neighbours.
    let mut depth = vec![f32::NAN; W * H];
    for i in 0..8 {
        for j in 0..8 {
            plant_flying_pixel(&mut depth, Point3::new(-0.2 + 0.06 * i as f64, -0.35 + 0.06 * j as f64, 0.2), 2);
        }
    }
    let e = table_pick(&frame(&depth, true), &TablePickOptions::default()).unwrap_err();
    assert_eq!(e, NoTablePick::Scattered { points: 64, tried: 64 });
    assert!(e.to_string().starts_with("no cloth top on the table: none of the 64 highest of the 64 points"), "{e}");
    let mut depth = vec![f32::NAN; W * H];
    for i in 0..8 {
        for j in 0..8 {
            plant_flying_pixel(&mut depth, Point3::new(0.0, -0.3 + 0.06 * i as f64, 0.2 + 0.06 * j as f64), 2);
        }
    }
    let e = hanging_lowest(&frame(&depth, true), &tcp(), &FROM_THE_LEFT, &HangingLowestOptions::default()).unwrap_err();
    let NoHangingLowest::Scattered { points, tried } = e else { panic!("{e}") };
    assert!(points >= 50 && tried == points, "{e}");
}
