//! What the camera sees: the table as a ray-cast plane, the cloth as z-buffered
//! surfel splats.

use nalgebra::{Point3, Vector3};

use crate::camera::SceneCamera;
use crate::error::SceneError;
use crate::scene::ClothScene;

const TABLE_RGB: [u8; 3] = [196, 182, 158];
const BACKGROUND_RGB: [u8; 3] = [22, 24, 28];
/// Splat radius as a fraction of the particle's spacing: more than half the
/// diagonal to its neighbours, so neighbouring splats overlap and the cloth shows
/// no holes.
const SPLAT: f64 = 0.8;
/// Particles nearer to the camera than this are not drawn (a splat at z -> 0 would
/// cover the whole image).
const NEAR_M: f64 = 0.05;
/// Side of the fabric's checker pattern on the rest grid, metres.
const CHECKER_M: f64 = 0.04;

impl ClothScene {
    /// Renders the camera's view into `rgb` (RGB8, row-major, width * height * 3)
    /// and `depth` (f32 metres along the camera Z axis, NaN where nothing is seen,
    /// as the ZED reports invalid depth). Allocates nothing; every pixel is written.
    pub fn render(&self, camera: &SceneCamera, rgb: &mut [u8], depth: &mut [f32]) -> Result<(), SceneError> {
        camera.validate()?;
        let (w, h) = (camera.width, camera.height);
        let pixels = w.saturating_mul(h);
        for (buffer, actual, expected) in [("rgb", rgb.len(), pixels.saturating_mul(3)), ("depth", depth.len(), pixels)] {
            if actual != expected {
                return Err(SceneError::BufferSize {
                    buffer,
                    actual,
                    expected,
                    width: w,
                    height: h,
                });
            }
        }
        self.draw_table(camera, rgb, depth);
        self.draw_cloth(camera, rgb, depth);
        Ok(())
    }

    fn draw_table(&self, camera: &SceneCamera, rgb: &mut [u8], depth: &mut [f32]) {
        let s = self.settings();
        let (lo, hi, z0) = (s.table_min_m, s.table_max_m, s.table_top_z_m);
        let m = camera.world_from_camera.rotation.to_rotation_matrix().into_inner();
        let o = camera.world_from_camera.translation.vector;
        let (ex, ey, ez) = (m.column(0).into_owned(), m.column(1).into_owned(), m.column(2).into_owned());
        // The world ray of pixel (u, v), scaled to camera Z = 1 so that its
        // parameter at the hit is the depth, is linear in u: one add per pixel.
        let step = ex / camera.fx;
        for v in 0..camera.height {
            let mut d = ez + ey * ((v as f64 - camera.cy) / camera.fy) - ex * (camera.cx / camera.fx);
            let row = v * camera.width;
            for u in 0..camera.width {
                let t = (z0 - o.z) / d.z;
                let (x, y) = (o.x + t * d.x, o.y + t * d.y);
                let k = row + u;
                let on_table = t > 0.0 && t.is_finite() && lo[0] <= x && x <= hi[0] && lo[1] <= y && y <= hi[1];
                depth[k] = if on_table { t as f32 } else { f32::NAN };
                rgb[3 * k..3 * k + 3].copy_from_slice(if on_table { &TABLE_RGB } else { &BACKGROUND_RGB });
                d += step;
            }
        }
    }

    /// Each particle is a disc in the image, but its depth per pixel is that of the
    /// particle's tangent plane (normal from its grid neighbours), not a constant:
    /// the camera sees the pile at a grazing angle, and constant-depth discs would
    /// let the particles in front bury the highest point's depth by a centimetre
    /// or more. The plane depth is clamped to the splat's own extent, which keeps
    /// nearly edge-on splats bounded.
    fn draw_cloth(&self, camera: &SceneCamera, rgb: &mut [u8], depth: &mut [f32]) {
        let camera_from_world = camera.world_from_camera.inverse();
        // From above and the camera side, so both the pile and the hanging cloth are lit.
        let light = Vector3::new(-0.6, 0.1, 0.8).normalize();
        let (w, h) = (camera.width as f64, camera.height as f64);
        for (i, p) in self.points.iter().enumerate() {
            let pc = camera_from_world * p;
            let z = pc.z;
            if z < NEAR_M {
                continue;
            }
            let (normal, spacing) = self.local_surface(i);
            let radius_m = SPLAT * spacing;
            let (uc, vc) = (camera.fx * pc.x / z + camera.cx, camera.fy * pc.y / z + camera.cy);
            let r = (radius_m * camera.fx / z).max(1.0);
            let (u0, u1) = ((uc - r).ceil().max(0.0), (uc + r).floor().min(w - 1.0));
            let (v0, v1) = ((vc - r).ceil().max(0.0), (vc + r).floor().min(h - 1.0));
            if u0 > u1 || v0 > v1 {
                continue;
            }
            let shade = normal.map_or(1.0, |n| 0.45 + 0.55 * n.dot(&light).abs());
            let colour = self.texture(i).map(|c| (c as f64 * shade) as u8);
            let plane = normal.map(|n| {
                let nc = camera_from_world.rotation * n;
                (nc, nc.dot(&pc.coords))
            });
            let (zmin, zmax) = (z - radius_m, z + radius_m);
            for v in v0 as usize..=v1 as usize {
                let dv = v as f64 - vc;
                let yn = (v as f64 - camera.cy) / camera.fy;
                let row = v * camera.width;
                for u in u0 as usize..=u1 as usize {
                    let du = u as f64 - uc;
                    if du * du + dv * dv > r * r {
                        continue;
                    }
                    let t = match plane {
                        Some((n, np)) => {
                            let denom = n.x * (u as f64 - camera.cx) / camera.fx + n.y * yn + n.z;
                            let t = np / denom;
                            if t.is_finite() {
                                t.clamp(zmin, zmax)
                            } else {
                                z
                            }
                        }
                        None => z,
                    } as f32;
                    let k = row + u;
                    if depth[k].is_nan() || t < depth[k] {
                        depth[k] = t;
                        rgb[3 * k..3 * k + 3].copy_from_slice(&colour);
                    }
                }
            }
        }
    }

    /// Unit surface normal at particle `i` from central differences on the grid
    /// (`None` where the neighbours are collinear), and its spacing in the world:
    /// the larger distance to a neighbour along u or v. The world spacing, not the
    /// rest spacing, sizes the splat: in the pile the cloth is squeezed to about
    /// half, and splats twice too large would let the particles in front of the
    /// highest point cover it.
    fn local_surface(&self, i: usize) -> (Option<Vector3<f64>>, f64) {
        let [a, b, c, d] = self.grid.neighbours(i);
        let at = |j: usize| -> &Point3<f64> { &self.points[j] };
        let (along_u, along_v) = (at(b) - at(a), at(d) - at(c));
        // At the border the clamped difference spans one step instead of two.
        let spacing = (along_u.norm() / (b - a) as f64).max(along_v.norm() / ((d - c) / self.grid.cols) as f64);
        let n = along_u.cross(&along_v);
        let len = n.norm();
        ((len > 1e-12).then(|| n / len), spacing)
    }

    /// Checker on the rest grid in the cloth's colour, so the fabric shows its
    /// folds and the perception code sees texture rather than a flat blob.
    fn texture(&self, i: usize) -> [u8; 3] {
        let [u, v] = self.grid.uv(i);
        let dark = ((u / CHECKER_M) as i64 + (v / CHECKER_M) as i64) % 2 == 1;
        let k = if dark { 0.72 } else { 1.0 };
        self.fabric.map(|c| (c as f64 * k) as u8)
    }
}
