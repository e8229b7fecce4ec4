//! The model-free grasp policy, in the manner of the ICRA 2024 competition's
//! third-placed entry: segment the hanging cloth in the depth image, find its edge
//! points by local surface variation, and grasp the lowest edge point nearest the
//! camera. It lets the cell run with no model at all and is the paper's
//! comparison point for CeDiRNet.
//!
//! 1. Points: every `pixel_stride`-th pixel of the crop with a valid depth,
//!    back-projected into the world and kept inside the cloth region (the
//!    planner's `[world.cloth]` box); the largest 8-connected part (neighbours
//!    closer than the neighbourhood radius) is the cloth.
//! 2. Per point, the neighbours within `neighbourhood_m`: their covariance's
//!    eigenvalues λ0 ≤ λ1 ≤ λ2 give the surface variation λ0 / (λ0 + λ1 + λ2)
//!    (Pauly et al.), its eigenvector of λ0 the normal (turned to the camera).
//!    Edge points are those of high variation (folds, hems) and those on the
//!    cloth's silhouette, whose neighbourhood the segmentation cuts in half.
//! 3. Ranking: edge points by height in bands of `lowest_band_m` from the lowest,
//!    within a band nearest the camera first, at least `min_separation_m` apart.
//! 4. Pose: the approach (gripper z) is horizontal into the cloth against the
//!    normal's horizontal part, the fingers (x) closing vertically across the
//!    edge; or, with `NeighbourhoodMean`, in the cloth's plane from the edge
//!    towards the neighbourhood's mean, the fingers closing across the cloth.
//!
//! Buffers are sized at construction for the largest crop; a frame allocates nothing.

use std::time::{Duration, Instant};

use grasp_inference::{CropRect, GraspCandidate};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, SymmetricEigen, Translation3, UnitQuaternion, Vector3};

use crate::camera_frame::CameraFrame;
use crate::detector::WorldCandidate;
use crate::grasp_pose::back_project;

/// Grid cells searched around a point for its neighbours, at most, each way.
const MAX_WINDOW_CELLS: isize = 8;
/// Fewer neighbours than this give no surface estimate (the point is not used).
const MIN_NEIGHBOURS: usize = 5;
/// A normal this close to vertical has no horizontal part to approach along.
const MIN_HORIZONTAL: f64 = 0.1;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Approach {
    HorizontalNormal,
    NeighbourhoodMean,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointCloudOptions {
    pub pixel_stride: usize,
    /// Valid depths, metres.
    pub depth_range_m: [f32; 2],
    /// The cloth region in the world, minimum and maximum corners, metres.
    pub region_min_m: [f64; 3],
    pub region_max_m: [f64; 3],
    pub neighbourhood_m: f64,
    pub edge_variation: f64,
    pub lowest_band_m: f64,
    pub min_separation_m: f64,
    pub approach: Approach,
    pub max_candidates: usize,
}

/// Why a frame gave no candidates.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum NoPointCloudGrasp {
    #[error("the frame's depth is a synthetic plane (a replayed sample without depth_map.tiff): the point-cloud policy needs measured depth")]
    SyntheticDepth,
    #[error("{points} points of the crop lie in the cloth region (depth range and [world.cloth] region): no cloth to grasp")]
    NoCloth { points: usize },
    #[error("no edge point with a usable surface estimate among the cloth's {points} points")]
    NoEdge { points: usize },
    #[error("image is {width}x{height}, depth has {depth} values, the crop {crop:?}: they do not fit together")]
    BadFrame { width: usize, height: usize, depth: usize, crop: [usize; 4] },
}

/// One frame's result; borrows the policy until the next frame.
#[derive(Clone, Copy, Debug)]
pub struct PointCloudDetection<'a> {
    pub crop: CropRect,
    /// Best first.
    pub candidates: &'a [WorldCandidate],
    /// Points of the cloth (its largest connected part) and edge points among them.
    pub cloth_points: usize,
    pub edge_points: usize,
    pub elapsed: Duration,
}

#[derive(Clone, Copy, Debug)]
struct EdgePoint {
    cell: usize,
    /// Its neighbourhood's estimate, computed once for the edge test and the pose.
    surface: Surface,
    band: i64,
    camera_distance: f64,
}

pub struct PointCloudGrasp {
    options: PointCloudOptions,
    /// World points of the grid cells (NaN where none), camera-frame depth.
    world: Vec<Point3<f64>>,
    /// Connected-part label per cell (0 = none).
    label: Vec<u32>,
    stack: Vec<usize>,
    edges: Vec<EdgePoint>,
    candidates: Vec<WorldCandidate>,
}

fn invalid() -> Point3<f64> {
    Point3::new(f64::NAN, f64::NAN, f64::NAN)
}

impl PointCloudGrasp {
    /// Buffers for frames up to `width` x `height`.
    pub fn new(options: PointCloudOptions, width: usize, height: usize) -> Self {
        let stride = options.pixel_stride.max(1);
        let cells = width.div_ceil(stride) * height.div_ceil(stride);
        PointCloudGrasp {
            options: PointCloudOptions { pixel_stride: stride, ..options },
            world: vec![invalid(); cells],
            label: vec![0; cells],
            stack: Vec::with_capacity(cells),
            edges: Vec::with_capacity(cells),
            candidates: Vec::with_capacity(options.max_candidates),
        }
    }

    pub fn options(&self) -> &PointCloudOptions {
        &self.options
    }

    /// Candidates of `frame` inside its robot-aware crop.
    pub fn detect(&mut self, frame: &CameraFrame<'_>) -> Result<PointCloudDetection<'_>, NoPointCloudGrasp> {
        let crop = frame.crop();
        self.detect_in(frame, crop)
    }

    pub fn detect_in(&mut self, frame: &CameraFrame<'_>, crop: CropRect) -> Result<PointCloudDetection<'_>, NoPointCloudGrasp> {
        let start = Instant::now();
        if !frame.depth_measured {
            return Err(NoPointCloudGrasp::SyntheticDepth);
        }
        let o = self.options;
        let s = o.pixel_stride;
        let (gw, gh) = ((crop.x1.saturating_sub(crop.x0)).div_ceil(s), (crop.y1.saturating_sub(crop.y0)).div_ceil(s));
        if frame.depth.len() != frame.width * frame.height || crop.x1 > frame.width || crop.y1 > frame.height || gw * gh > self.world.len() || gw == 0 || gh == 0 {
            return Err(NoPointCloudGrasp::BadFrame { width: frame.width, height: frame.height, depth: frame.depth.len(), crop: [crop.x0, crop.y0, crop.x1, crop.y1] });
        }
        let cells = gw * gh;
        let pixel_of = |cell: usize| [(crop.x0 + (cell % gw) * s) as f64, (crop.y0 + (cell / gw) * s) as f64];

        // 1. Points in the region.
        let mut in_region = 0;
        for cell in 0..cells {
            let [u, v] = pixel_of(cell);
            let d = frame.depth[v as usize * frame.width + u as usize];
            self.world[cell] = invalid();
            self.label[cell] = 0;
            if !(d.is_finite() && d >= o.depth_range_m[0] && d <= o.depth_range_m[1]) {
                continue;
            }
            let p = frame.world_from_camera * back_project(&frame.intrinsics, [u, v], d as f64);
            if (0..3).all(|i| p[i] >= o.region_min_m[i] && p[i] <= o.region_max_m[i]) {
                self.world[cell] = p;
                in_region += 1;
            }
        }
        if in_region < MIN_NEIGHBOURS {
            return Err(NoPointCloudGrasp::NoCloth { points: in_region });
        }
        let (largest, cloth_points) = self.largest_part(gw, gh);

        // 2. Edge points.
        self.edges.clear();
        let camera = Point3::from(frame.world_from_camera.translation.vector);
        let mut lowest = f64::INFINITY;
        for cell in 0..cells {
            if self.label[cell] != largest {
                continue;
            }
            let Some(surface) = self.surface_at(cell, gw, gh) else { continue };
            if surface.variation >= o.edge_variation || self.on_silhouette(cell, gw, gh, largest) {
                lowest = lowest.min(self.world[cell].z);
                self.edges.push(EdgePoint { cell, surface, band: 0, camera_distance: (self.world[cell] - camera).norm() });
            }
        }
        if self.edges.is_empty() {
            return Err(NoPointCloudGrasp::NoEdge { points: cloth_points });
        }
        let edge_points = self.edges.len();

        // 3. Ranking, with the minimum separation.
        for e in &mut self.edges {
            e.band = ((self.world[e.cell].z - lowest) / o.lowest_band_m).floor() as i64;
        }
        self.edges.sort_unstable_by(|a, b| a.band.cmp(&b.band).then(a.camera_distance.total_cmp(&b.camera_distance)));
        self.candidates.clear();
        for k in 0..self.edges.len() {
            if self.candidates.len() == o.max_candidates {
                break;
            }
            let EdgePoint { cell, surface, .. } = self.edges[k];
            let p = self.world[cell];
            let separated = self.candidates.iter().all(|c| (Point3::from(c.world_from_grasp.translation.vector) - p).norm() >= o.min_separation_m);
            if !separated {
                continue;
            }
            let Some(world_from_grasp) = grasp_pose(p, &surface, camera, o.approach) else { continue };
            let camera_from_grasp = frame.world_from_camera.inverse() * world_from_grasp;
            let (roll, pitch, yaw) = camera_from_grasp.rotation.euler_angles();
            let pixel = pixel_of(cell);
            let rank = self.candidates.len();
            self.candidates.push(WorldCandidate {
                image: GraspCandidate {
                    pixel,
                    // Rank order as a score in (0, 1]: the heuristic has no confidence.
                    confidence: 1.0 / (1.0 + rank as f32),
                    euler: [roll, pitch, yaw],
                    yaw_only: false,
                    model_pixel: [(cell % gw) as f64, (cell / gw) as f64],
                    heat_pixel: [cell % gw, cell / gw],
                },
                depth_m: camera_from_grasp.translation.vector.z,
                depth_measured: true,
                camera_from_grasp,
                world_from_grasp,
            });
        }
        if self.candidates.is_empty() {
            return Err(NoPointCloudGrasp::NoEdge { points: cloth_points });
        }
        Ok(PointCloudDetection { crop, candidates: &self.candidates, cloth_points, edge_points, elapsed: start.elapsed() })
    }

    /// Labels the 8-connected parts of the valid cells; the largest's label and size.
    fn largest_part(&mut self, gw: usize, gh: usize) -> (u32, usize) {
        let connect = self.options.neighbourhood_m;
        let (mut next, mut best, mut best_size) = (0u32, 0u32, 0usize);
        for seed in 0..gw * gh {
            if self.label[seed] != 0 || !self.world[seed].x.is_finite() {
                continue;
            }
            next += 1;
            self.label[seed] = next;
            self.stack.clear();
            self.stack.push(seed);
            let mut size = 0;
            while let Some(cell) = self.stack.pop() {
                size += 1;
                let (x, y) = ((cell % gw) as isize, (cell / gw) as isize);
                for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= gw as isize || ny >= gh as isize {
                        continue;
                    }
                    let n = ny as usize * gw + nx as usize;
                    if self.label[n] == 0 && self.world[n].x.is_finite() && (self.world[n] - self.world[cell]).norm() < connect {
                        self.label[n] = next;
                        self.stack.push(n);
                    }
                }
            }
            if size > best_size {
                (best, best_size) = (next, size);
            }
        }
        (best, best_size)
    }

    /// Whether a 4-neighbour inside the grid is not cloth (the crop's border is not
    /// the cloth's edge).
    fn on_silhouette(&self, cell: usize, gw: usize, gh: usize, part: u32) -> bool {
        let (x, y) = ((cell % gw) as isize, (cell / gw) as isize);
        [(0, -1), (-1, 0), (1, 0), (0, 1)].iter().any(|&(dx, dy)| {
            let (nx, ny) = (x + dx, y + dy);
            nx >= 0 && ny >= 0 && nx < gw as isize && ny < gh as isize && self.label[ny as usize * gw + nx as usize] != part
        })
    }

    /// The neighbourhood's surface estimate at a cloth cell.
    fn surface_at(&self, cell: usize, gw: usize, gh: usize) -> Option<Surface> {
        let o = &self.options;
        let p = self.world[cell];
        let part = self.label[cell];
        let (x, y) = ((cell % gw) as isize, (cell / gw) as isize);
        let mut sum = Vector3::zeros();
        let mut outer = Matrix3::zeros();
        let mut n = 0usize;
        for dy in -MAX_WINDOW_CELLS..=MAX_WINDOW_CELLS {
            for dx in -MAX_WINDOW_CELLS..=MAX_WINDOW_CELLS {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= gw as isize || ny >= gh as isize {
                    continue;
                }
                let c = ny as usize * gw + nx as usize;
                if self.label[c] != part {
                    continue;
                }
                let q = self.world[c].coords;
                if (q - p.coords).norm() <= o.neighbourhood_m {
                    sum += q;
                    outer += q * q.transpose();
                    n += 1;
                }
            }
        }
        if n < MIN_NEIGHBOURS {
            return None;
        }
        let mean = sum / n as f64;
        let covariance = outer / n as f64 - mean * mean.transpose();
        let eigen = SymmetricEigen::new(covariance);
        let (mut i_min, total) = (0, eigen.eigenvalues.sum());
        for i in 1..3 {
            if eigen.eigenvalues[i] < eigen.eigenvalues[i_min] {
                i_min = i;
            }
        }
        let variation = if total > 0.0 { eigen.eigenvalues[i_min].max(0.0) / total } else { 0.0 };
        Some(Surface { mean: Point3::from(mean), normal: eigen.eigenvectors.column(i_min).into_owned(), variation })
    }
}

#[derive(Clone, Copy, Debug)]
struct Surface {
    mean: Point3<f64>,
    /// Unit, sign arbitrary.
    normal: Vector3<f64>,
    variation: f64,
}

/// The grasp at `p`: gripper z = approach, x = closing direction.
fn grasp_pose(p: Point3<f64>, surface: &Surface, camera: Point3<f64>, approach: Approach) -> Option<Isometry3<f64>> {
    // The normal towards the camera: the side the gripper comes from.
    let to_camera = camera - p;
    let normal = if surface.normal.dot(&to_camera) < 0.0 { -surface.normal } else { surface.normal };
    let horizontal = |v: Vector3<f64>| Vector3::new(v.x, v.y, 0.0);
    let frontal = || {
        let h = horizontal(-normal);
        // A nearly horizontal surface: approach along the camera's horizontal view.
        let z = if h.norm() >= MIN_HORIZONTAL { h } else { horizontal(-to_camera) };
        (z.norm() > 1e-9).then(|| (z.normalize(), Vector3::z()))
    };
    let (z, x) = match approach {
        Approach::HorizontalNormal => frontal()?,
        Approach::NeighbourhoodMean => {
            let inward = surface.mean - p;
            let inward = inward - normal * inward.dot(&normal);
            if inward.norm() < 1e-4 {
                frontal()?
            } else {
                (inward.normalize(), normal)
            }
        }
    };
    // x orthogonal to z (exactly so for the frontal approach, whose z is horizontal).
    let x = (x - z * x.dot(&z)).try_normalize(1e-9)?;
    let y = z.cross(&x);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Some(Isometry3::from_parts(Translation3::from(p.coords), UnitQuaternion::from_rotation_matrix(&rotation)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use cell_contract::CameraIntrinsics;

    const W: usize = 320;
    const H: usize = 240;

    fn k() -> CameraIntrinsics {
        CameraIntrinsics { fx: 300.0, fy: 300.0, cx: 160.0, cy: 120.0 }
    }

    /// Camera at (0, 0, 0.8) looking along world +x (image right = world -y, image
    /// down = world -z).
    fn world_from_camera() -> Isometry3<f64> {
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[-Vector3::y(), -Vector3::z(), Vector3::x()]));
        Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.8), UnitQuaternion::from_rotation_matrix(&r))
    }

    fn options(approach: Approach) -> PointCloudOptions {
        PointCloudOptions {
            pixel_stride: 2,
            depth_range_m: [0.2, 5.0],
            region_min_m: [0.5, -0.5, 0.2],
            region_max_m: [1.5, 0.5, 1.2],
            neighbourhood_m: 0.03,
            edge_variation: 0.05,
            lowest_band_m: 0.03,
            min_separation_m: 0.04,
            approach,
            max_candidates: 8,
        }
    }

    /// A flat cloth hanging in the plane x = 1 m, y in [-0.2, 0.2], top z = 1.0, its
    /// lower edge slanted from z = 0.5 at y = -0.2 up to 0.6 at y = 0.2; the wall
    /// behind it at x = 3 m (outside the region).
    fn hanging_sheet_depth() -> Vec<f32> {
        let (k, t) = (k(), world_from_camera());
        let mut depth = vec![0.0f32; W * H];
        for v in 0..H {
            for u in 0..W {
                let ray = t.rotation * Vector3::new((u as f64 - k.cx) / k.fx, (v as f64 - k.cy) / k.fy, 1.0);
                let hit = |x: f64| t.translation.vector + ray * ((x - t.translation.vector.x) / ray.x);
                let p = hit(1.0);
                let bottom = 0.5 + 0.25 * (p.y + 0.2);
                let on_cloth = p.y.abs() <= 0.2 && p.z <= 1.0 && p.z >= bottom;
                // Depth along the camera axis = world x distance.
                depth[v * W + u] = if on_cloth { 1.0 } else { 3.0 };
            }
        }
        depth
    }

    fn frame(depth: &[f32], measured: bool) -> CameraFrame<'_> {
        CameraFrame {
            rgb: &[],
            depth,
            width: W,
            height: H,
            intrinsics: k(),
            world_from_camera: world_from_camera(),
            left_base: Point3::origin(),
            right_base: Point3::origin(),
            left_tcp: Point3::origin(),
            depth_measured: measured,
        }
    }

    #[test]
    fn the_lowest_edge_point_is_grasped_horizontally() {
        let depth = hanging_sheet_depth();
        let mut policy = PointCloudGrasp::new(options(Approach::HorizontalNormal), W, H);
        let d = policy.detect_in(&frame(&depth, true), CropRect::new(0, 0, W, H)).unwrap();
        assert!(d.cloth_points > 1000 && d.edge_points > 50, "{} {}", d.cloth_points, d.edge_points);
        let best = &d.candidates[0];
        let p = best.world_from_grasp.translation.vector;
        // On the cloth's lower edge, within the lowest band (3 cm above the corner
        // at z = 0.5, plus the grid's resolution of about 7 mm), where the edge is
        // nearest the camera: the band's end towards the image centre (y = -0.08).
        let bottom = 0.5 + 0.25 * (p.y + 0.2);
        assert!((p.x - 1.0).abs() < 1e-9 && (p.z - bottom).abs() < 0.01 && p.z < 0.5 + 0.03 + 0.007, "{p}");
        assert!(p.y < -0.07 && p.y > -0.12, "{p}");
        let r = best.world_from_grasp.rotation.to_rotation_matrix();
        // Approach horizontally into the cloth (+x), fingers closing vertically.
        assert!((r.matrix().column(2) - Vector3::x()).norm() < 1e-6, "{r}");
        assert!((r.matrix().column(0) - Vector3::z()).norm() < 1e-6, "{r}");
        // The ranking climbs the slanted edge; candidates stay apart.
        for pair in d.candidates.windows(2) {
            let (a, b) = (pair[0].world_from_grasp.translation.vector, pair[1].world_from_grasp.translation.vector);
            assert!((a - b).norm() >= 0.04 - 1e-9);
        }
        // Its camera-frame pose is the world pose seen from the camera.
        let back = world_from_camera() * best.camera_from_grasp;
        assert!((back.translation.vector - p).norm() < 1e-9);
        assert!((best.depth_m - 1.0).abs() < 1e-9);
    }

    #[test]
    fn the_neighbourhood_mean_approach_comes_in_from_the_edge() {
        let depth = hanging_sheet_depth();
        let mut policy = PointCloudGrasp::new(options(Approach::NeighbourhoodMean), W, H);
        let d = policy.detect_in(&frame(&depth, true), CropRect::new(0, 0, W, H)).unwrap();
        let r = d.candidates[0].world_from_grasp.rotation.to_rotation_matrix();
        let (x, z) = (r.matrix().column(0).into_owned(), r.matrix().column(2).into_owned());
        // In the cloth's plane (no x component), into the cloth across its slanted
        // lower edge (the edge's inward normal (0, -0.25, 1)); the fingers close
        // across the cloth (along x).
        let inward = Vector3::new(0.0, -0.25, 1.0).normalize();
        assert!(z.x.abs() < 1e-6 && (z - inward).norm() < 0.1, "{z}");
        assert!((x.x.abs() - 1.0).abs() < 1e-6, "{x}");
    }

    #[test]
    fn synthetic_depth_and_an_empty_region_are_refused_with_the_reason() {
        let depth = hanging_sheet_depth();
        let mut policy = PointCloudGrasp::new(options(Approach::HorizontalNormal), W, H);
        let e = policy.detect_in(&frame(&depth, false), CropRect::new(0, 0, W, H)).unwrap_err();
        assert_eq!(e, NoPointCloudGrasp::SyntheticDepth);
        let far = vec![3.0f32; W * H];
        let e = policy.detect_in(&frame(&far, true), CropRect::new(0, 0, W, H)).unwrap_err();
        assert_eq!(e, NoPointCloudGrasp::NoCloth { points: 0 });
        assert!(e.to_string().contains("[world.cloth]"));
        let e = policy.detect_in(&frame(&depth[..10], true), CropRect::new(0, 0, W, H)).unwrap_err();
        assert!(matches!(e, NoPointCloudGrasp::BadFrame { depth: 10, .. }), "{e}");
    }
}
