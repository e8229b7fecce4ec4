//! The FR3 + Franka Hand collision capsules (franka_description `franka_arm.xacro`,
//! SPEC §4), posed in the world from joint angles.

use fr3_model::dh::{FLANGE_D, FR3_DH, HAND_YAW};
use fr3_model::kinematics::link_frames;
use fr3_model::Joints;
use nalgebra::{Isometry3, IsometryMatrix3, Point3, Rotation3, Translation3, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::math::Vector as PVec;
use parry3d::shape::Capsule;

/// A rigid part of the arm, in kinematic order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArmPart {
    Link0,
    Link1,
    Link2,
    Link3,
    Link4,
    Link5,
    Link6,
    Link7,
    Hand,
}

impl ArmPart {
    /// Position in the chain: link0 = 0 ... hand = 8.
    pub const fn index(self) -> usize {
        self as usize
    }

    pub const fn name(self) -> &'static str {
        ["link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand"][self as usize]
    }

    /// Link0 and link1 never move relative to the table (link1 only spins about its
    /// own capsule axis): checking them against fixed things would only report the
    /// mounting.
    pub const fn is_fixed_to_base(self) -> bool {
        matches!(self, ArmPart::Link0 | ArmPart::Link1)
    }
}

/// A capsule in its part's frame: centre, unit axis, length between the sphere
/// centres, radius (without padding).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkCapsule {
    pub part: ArmPart,
    pub centre: [f64; 3],
    pub axis: [f64; 3],
    pub length: f64,
    pub radius: f64,
}

const X: [f64; 3] = [1.0, 0.0, 0.0];
const Y: [f64; 3] = [0.0, 1.0, 0.0];
const Z: [f64; 3] = [0.0, 0.0, 1.0];

const fn capsule(part: ArmPart, centre: [f64; 3], axis: [f64; 3], radius: f64, length: f64) -> LinkCapsule {
    LinkCapsule { part, centre, axis, length, radius }
}

/// franka_description's capsules (SPEC §4). Link7's are given in link7 rotated by
/// +pi/4 about z, the hand's in the hand frame (flange rotated by the hand yaw).
pub const ARM_CAPSULES: [LinkCapsule; 13] = [
    capsule(ArmPart::Link0, [-0.075, 0.0, 0.06], X, 0.06, 0.03),
    capsule(ArmPart::Link1, [0.0, 0.0, -0.1915], Z, 0.06, 0.283),
    capsule(ArmPart::Link2, [0.0, 0.0, 0.0], Z, 0.06, 0.12),
    capsule(ArmPart::Link3, [0.0, 0.0, -0.145], Z, 0.06, 0.15),
    capsule(ArmPart::Link4, [0.0, 0.0, 0.0], Z, 0.06, 0.12),
    capsule(ArmPart::Link5, [0.0, 0.0, -0.26], Z, 0.06, 0.10),
    capsule(ArmPart::Link5, [0.0, 0.08, -0.13], Z, 0.025, 0.14),
    capsule(ArmPart::Link6, [0.0, 0.0, -0.03], Z, 0.05, 0.08),
    capsule(ArmPart::Link7, [0.0, 0.0, 0.01], Z, 0.04, 0.14),
    capsule(ArmPart::Link7, [0.06, 0.0, 0.082], X, 0.03, 0.01),
    capsule(ArmPart::Hand, [0.0, 0.0, 0.04], Y, 0.04, 0.1),
    capsule(ArmPart::Hand, [0.0, 0.0, 0.10], Y, 0.02, 0.1),
    // The fingers: franka_description's capsules stop at the hand body; this one
    // runs from there to the TCP between the fingertips, so the fingers keep clear too.
    capsule(ArmPart::Hand, [0.0, 0.0, 0.0884], Z, 0.012, 0.03),
];

pub const CAPSULE_COUNT: usize = ARM_CAPSULES.len();

/// Part frames in the arm's base frame: link0..link7, then the hand.
fn part_frames(q: &Joints) -> [IsometryMatrix3<f64>; 9] {
    let links = link_frames(q);
    let mut frames = [IsometryMatrix3::identity(); 9];
    frames[1..8].copy_from_slice(&links);
    let quarter = Rotation3::from_axis_angle(&Vector3::z_axis(), core::f64::consts::FRAC_PI_4);
    frames[7] = links[6] * IsometryMatrix3::from_parts(Translation3::identity(), quarter);
    let flange = links[6] * IsometryMatrix3::from_parts(Translation3::new(0.0, 0.0, FLANGE_D), Rotation3::identity());
    frames[8] = flange * IsometryMatrix3::from_parts(Translation3::identity(), Rotation3::from_axis_angle(&Vector3::z_axis(), HAND_YAW));
    frames
}

/// The capsules of one arm at one configuration, in the world frame, with their
/// bounding boxes (the broad phase).
#[derive(Debug, Clone)]
pub struct PosedArm {
    pub capsules: [Capsule; CAPSULE_COUNT],
    pub aabbs: [Aabb; CAPSULE_COUNT],
    /// Bounding box of the whole arm.
    pub aabb: Aabb,
}

fn to_parry(p: &Point3<f64>) -> PVec {
    PVec::new(p.x as f32, p.y as f32, p.z as f32)
}

impl PosedArm {
    /// The arm with base pose `world_from_base` at `q`, every radius grown by `padding_m`.
    pub fn new(world_from_base: &Isometry3<f64>, q: &Joints, padding_m: f64) -> Self {
        let base = IsometryMatrix3::from_parts(world_from_base.translation, world_from_base.rotation.to_rotation_matrix());
        let frames = part_frames(q).map(|f| base * f);
        let capsules = ARM_CAPSULES.map(|c| {
            let frame = &frames[c.part.index()];
            let centre = Point3::from(c.centre);
            let half = Vector3::from(c.axis) * (c.length / 2.0);
            let a = frame * (centre - half);
            let b = frame * (centre + half);
            Capsule::new(to_parry(&a), to_parry(&b), (c.radius + padding_m) as f32)
        });
        let aabbs = capsules.map(|c| {
            let r = PVec::splat(c.radius);
            Aabb::new(c.segment.a.min(c.segment.b) - r, c.segment.a.max(c.segment.b) + r)
        });
        let mut aabb = aabbs[0];
        for b in &aabbs[1..] {
            aabb = Aabb::new(aabb.mins.min(b.mins), aabb.maxs.max(b.maxs));
        }
        Self { capsules, aabbs, aabb }
    }

    pub fn part_of(capsule_index: usize) -> ArmPart {
        ARM_CAPSULES[capsule_index].part
    }

    /// True if the world point lies inside one of the capsules.
    pub fn contains_point(&self, p: PVec) -> bool {
        self.capsules.iter().zip(&self.aabbs).any(|(c, b)| {
            b.contains_local_point(p) && {
                let d = distance_to_segment(p, c.segment.a, c.segment.b);
                d <= c.radius
            }
        })
    }
}

fn distance_to_segment(p: PVec, a: PVec, b: PVec) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

/// Self-collision pairs that are checked: parts at least two apart in the chain,
/// except link1–link3, whose capsules overlap around the shoulder in a quarter of
/// all configurations (link2 joins them; MoveIt's FR3 SRDF disables the pair too).
/// Sampling 5000 random configurations within the limits finds every other pair
/// free in ordinary poses and touching in under 3 % of them, at folded extremes.
pub fn self_collision_pairs() -> impl Iterator<Item = (usize, usize)> {
    (0..CAPSULE_COUNT).flat_map(|i| (i + 1..CAPSULE_COUNT).map(move |j| (i, j))).filter(|&(i, j)| {
        let (a, b) = (ARM_CAPSULES[i].part.index(), ARM_CAPSULES[j].part.index());
        let (lo, hi) = (a.min(b), a.max(b));
        hi - lo >= 2 && (lo, hi) != (1, 3)
    })
}

/// For joint `j` (0-based), an upper bound on the distance from the joint's axis to
/// any point of the arm's capsules beyond it (padding `padding_m` included). A joint
/// step of `dq` then moves no capsule point by more than `dq * bound`.
pub fn lever_arm_bounds(padding_m: f64) -> [f64; 7] {
    // Distance between consecutive frame origins: constant whatever the joints.
    let hop = |k: usize| (FR3_DH[k].a.powi(2) + FR3_DH[k].d.powi(2)).sqrt();
    let mut bounds = [0.0; 7];
    for (j, bound) in bounds.iter_mut().enumerate() {
        // Frame j+1 (1-based) is the frame that joint j rotates.
        for c in ARM_CAPSULES.iter() {
            let part = c.part.index();
            if part < j + 1 {
                continue;
            }
            // Chain from frame j+1's origin to the capsule's own frame origin.
            let mut chain = 0.0;
            let last_link = part.min(7);
            for k in (j + 1)..last_link {
                chain += hop(k);
            }
            if c.part == ArmPart::Hand {
                chain += FLANGE_D;
            }
            let centre = Vector3::from(c.centre);
            let half = Vector3::from(c.axis) * (c.length / 2.0);
            let reach = (centre + half).norm().max((centre - half).norm());
            *bound = f64::max(*bound, chain + reach + c.radius + padding_m);
        }
    }
    bounds
}

#[cfg(test)]
mod tests {
    use super::*;

    const READY: Joints = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

    #[test]
    fn the_fingertip_capsule_ends_at_the_tcp() {
        let arm = PosedArm::new(&Isometry3::identity(), &READY, 0.0);
        let tcp = fr3_model::tcp_pose(&READY).translation.vector;
        let finger = arm.capsules[12].segment;
        let gap = |p: PVec| ((p.x as f64 - tcp.x).powi(2) + (p.y as f64 - tcp.y).powi(2) + (p.z as f64 - tcp.z).powi(2)).sqrt();
        assert!(gap(finger.b) < 1e-6, "{}", gap(finger.b));
        assert!((gap(finger.a) - 0.03).abs() < 1e-6);
    }

    #[test]
    fn link1_capsule_reaches_from_the_base_to_the_shoulder() {
        let arm = PosedArm::new(&Isometry3::identity(), &READY, 0.0);
        let s = arm.capsules[1].segment;
        let (lo, hi) = (s.a.z.min(s.b.z), s.a.z.max(s.b.z));
        assert!((lo - 0.0).abs() < 1e-6 && (hi - 0.283).abs() < 1e-6, "{lo} {hi}");
    }

    #[test]
    fn lever_arm_bounds_cover_sampled_motions() {
        let bounds = lever_arm_bounds(0.0);
        // The bound decreases along the chain and the first is about the arm's length.
        for j in 1..7 {
            assert!(bounds[j] <= bounds[j - 1]);
        }
        assert!(bounds[0] > 1.0 && bounds[0] < 1.6, "{bounds:?}");
        // A joint moved by a small step moves no capsule end further than the bound.
        let mut rng = seeded_rng::SplitMix64::new(3);
        for _ in 0..200 {
            let q = rng.joints(&fr3_model::limits::Q_LOWER, &fr3_model::limits::Q_UPPER);
            for j in 0..7 {
                let mut q2 = q;
                q2[j] += 1e-3;
                let a = PosedArm::new(&Isometry3::identity(), &q, 0.0);
                let b = PosedArm::new(&Isometry3::identity(), &q2, 0.0);
                for (ca, cb) in a.capsules.iter().zip(&b.capsules) {
                    for (pa, pb) in [(ca.segment.a, cb.segment.a), (ca.segment.b, cb.segment.b)] {
                        let moved = (pa - pb).length() as f64;
                        // Surface points move at most as far as the end point plus radius times angle.
                        assert!(moved <= bounds[j] * 1e-3 + 1e-6, "joint {j}: {moved} > {}", bounds[j] * 1e-3);
                    }
                }
            }
        }
    }
}
