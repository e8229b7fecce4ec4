//! The crumpled cloth on the table.

use nalgebra::Point3;
use seeded_rng::SplitMix64;

use crate::grid::RestGrid;
use crate::settings::SceneSettings;

/// How far a particle lying flat on the table sits above it, metres: the cloth's
/// thickness, so that its splats are not z-fighting with the table.
pub(crate) const THICKNESS_M: f64 = 0.004;

/// Most bumps in one pile's heightfield.
const MAX_BUMPS: usize = 5;

#[derive(Clone, Copy, Default)]
struct Bump {
    centre: [f64; 2],
    sigma: f64,
    amplitude: f64,
}

/// Lays the cloth into the footprint as pile `pile_seed`: the rest grid squeezed
/// into the footprint (randomly flipped, so another corner comes out where), raised
/// by a heightfield of Gaussian bumps whose maximum over the particles is the drawn
/// pile height. One bump is the main one, the tallest and among the narrowest, so that
/// the highest point stands clear of the pile around it, as on a real crumpled
/// cloth where a fold sticks up.
pub(crate) fn lay_pile(grid: &RestGrid, s: &SceneSettings, pile_seed: u64, out: &mut [Point3<f64>]) {
    let mut rng = SplitMix64::new(pile_seed);
    let (lo, hi) = (s.pile_min_m, s.pile_max_m);
    let extent = [hi[0] - lo[0], hi[1] - lo[1]];
    let side = 0.5 * (extent[0] + extent[1]);
    let flip = [rng.unit() < 0.5, rng.unit() < 0.5];
    let height = rng.uniform(s.pile_height_m[0], s.pile_height_m[1]);

    let mut bumps = [Bump::default(); MAX_BUMPS];
    let count = 3 + (rng.next_u64() % (MAX_BUMPS as u64 - 2)) as usize;
    for (k, b) in bumps.iter_mut().take(count).enumerate() {
        // The main bump keeps away from the border so the peak is not cut off there.
        let inset = if k == 0 { 0.25 } else { 0.1 };
        b.centre = [0, 1].map(|a| lo[a] + extent[a] * rng.uniform(inset, 1.0 - inset));
        b.sigma = side * if k == 0 { rng.uniform(0.13, 0.18) } else { rng.uniform(0.12, 0.22) };
        b.amplitude = if k == 0 { 1.0 } else { rng.uniform(0.2, 0.5) };
    }
    let bumps = &bumps[..count];

    let mut peak = f64::MIN;
    for (i, p) in out.iter_mut().enumerate() {
        let uv = grid.uv(i);
        let f = [0, 1].map(|a| {
            let t = uv[a] / grid.size[a];
            if flip[a] {
                1.0 - t
            } else {
                t
            }
        });
        let xy = [lo[0] + extent[0] * f[0], lo[1] + extent[1] * f[1]];
        let h: f64 = bumps
            .iter()
            .map(|b| {
                let d2 = (xy[0] - b.centre[0]).powi(2) + (xy[1] - b.centre[1]).powi(2);
                b.amplitude * (-d2 / (2.0 * b.sigma * b.sigma)).exp()
            })
            .sum();
        peak = peak.max(h);
        *p = Point3::new(xy[0], xy[1], h);
    }
    let scale = height / peak;
    for p in out.iter_mut() {
        p.z = s.table_top_z_m + THICKNESS_M + p.z * scale;
    }
}

/// Seed of pile `k` after `drops` falls, so that every trial and every drop within
/// it gets its own pile, reproducibly.
pub(crate) fn pile_seed(seed: u64, k: u64, drops: u64) -> u64 {
    let mut r = SplitMix64::new(seed ^ k.wrapping_mul(0xA24B_AED4_963E_E407) ^ drops.wrapping_mul(0x9FB2_1C65_1E98_DF25));
    r.next_u64()
}
