//! Shortcutting: a path from RRT-Connect zig-zags; straight edges that skip
//! waypoints replace the detours wherever they are free.

use collision_world::ClothContact;
use fr3_model::Joints;
use seeded_rng::SplitMix64;

use crate::MotionChecker;

/// Greedy pass (from each kept waypoint, jump to the farthest one in free line of
/// sight), then `attempts` random partial shortcuts.
pub fn shortcut(path: &[Joints], checker: &MotionChecker, attempts: u32, rng: &mut SplitMix64) -> Vec<Joints> {
    if path.len() <= 2 {
        return path.to_vec();
    }
    let mut out = vec![path[0]];
    let mut i = 0;
    while i < path.len() - 1 {
        let mut next = i + 1;
        for j in (i + 2..path.len()).rev() {
            if checker.check_edge(&path[i], &path[j], ClothContact::Forbidden).is_ok() {
                next = j;
                break;
            }
        }
        out.push(path[next]);
        i = next;
    }
    // Random shortcuts between points inside two different edges: they cut the
    // corners that waypoint-to-waypoint jumps cannot.
    for _ in 0..attempts {
        if out.len() <= 2 {
            break;
        }
        let edges = out.len() - 1;
        let e1 = (rng.next_u64() % edges as u64) as usize;
        let e2 = (rng.next_u64() % edges as u64) as usize;
        let (e1, e2) = (e1.min(e2), e1.max(e2));
        // The trajectory stops at every waypoint: only shortcuts that add none.
        if e2 - e1 < 2 {
            continue;
        }
        let lerp = |e: usize, t: f64| -> Joints { std::array::from_fn(|j| out[e][j] + (out[e + 1][j] - out[e][j]) * t) };
        let (p1, p2) = (lerp(e1, rng.unit()), lerp(e2, rng.unit()));
        if checker.check_edge(&p1, &p2, ClothContact::Forbidden).is_ok() {
            out.splice(e1 + 1..=e2, [p1, p2]);
        }
    }
    out
}
