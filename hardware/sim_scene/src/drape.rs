//! The cloth hanging from one gripper.

use std::f64::consts::TAU;

use nalgebra::{Point3, Vector3};

use crate::grid::RestGrid;

/// How far the cloth fans out sideways: a particle's lateral offset is at most this
/// fraction of its distance from the held particle (about 20 degrees), roughly what
/// a towel held by a corner shows the camera.
pub(crate) const FAN: f64 = 0.35;
/// Amplitude of the ripple along world x, metres: a real hanging cloth is never a
/// plane, and a perfect plane would make depth-based perception too easy.
const RIPPLE_M: f64 = 0.01;
/// The ripple grows from zero at the held particle to full amplitude at this rest
/// distance, so that no particle is farther from the gripper than the cloth allows.
const RIPPLE_RAMP_M: f64 = 0.05;

/// Hangs the cloth from particle `held`, placed at `tcp`. Every particle keeps its
/// rest distance r to the held particle exactly (the cloth is inextensible and
/// taut under gravity): its offset is a ripple in x, a lateral offset in y that
/// fans out with the particle's in-cloth direction, and the rest of r straight
/// down. The direction to the rest grid's farthest corner hangs plumb, so that
/// corner is the lowest point. Particles that would end up below `floor_z` lie on
/// it instead (the part of the cloth still on the table).
pub(crate) fn hang(grid: &RestGrid, held: usize, tcp: Point3<f64>, floor_z: f64, out: &mut [Point3<f64>]) {
    let g = grid.uv(held);
    let far = farthest_corner(grid, g);
    let phi0 = (far[1] - g[1]).atan2(far[0] - g[0]);
    for (i, p) in out.iter_mut().enumerate() {
        let uv = grid.uv(i);
        let d = [uv[0] - g[0], uv[1] - g[1]];
        let r = d[0].hypot(d[1]);
        let lateral = r * FAN * (d[1].atan2(d[0]) - phi0).sin();
        let ripple = RIPPLE_M * (r / RIPPLE_RAMP_M).min(1.0) * (TAU * uv[0] / 0.21 + 0.4).sin() * (TAU * uv[1] / 0.17).cos();
        // FAN^2 + (RIPPLE_M / RIPPLE_RAMP_M)^2 < 1 keeps the radicand >= 0; max() only absorbs rounding.
        let drop = (r * r - lateral * lateral - ripple * ripple).max(0.0).sqrt();
        *p = tcp + Vector3::new(ripple, lateral, -drop);
        if i != held {
            p.z = p.z.max(floor_z);
        }
    }
}

/// The rest grid corner farthest from `g`; on a flat rectangle the geodesic is the
/// straight line, so the farthest particle is always a corner.
fn farthest_corner(grid: &RestGrid, g: [f64; 2]) -> [f64; 2] {
    let [w, h] = grid.size;
    let corners = [[0.0, 0.0], [w, 0.0], [0.0, h], [w, h]];
    let dist2 = |c: &[f64; 2]| (c[0] - g[0]).powi(2) + (c[1] - g[1]).powi(2);
    corners.into_iter().fold(corners[0], |best, c| if dist2(&c) > dist2(&best) { c } else { best })
}
