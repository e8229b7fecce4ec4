//! Both arms, the fixed boxes, the camera and the cloth; the collision checks the
//! planner runs for every configuration it considers.

use cell_config::CellConfig;
use cell_contract::ArmId;
use fr3_model::Joints;
use nalgebra::Isometry3;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Pose, Vector as PVec};
use parry3d::query::details::closest_points_segment_segment_with_locations_nD;
use parry3d::query::intersection_test;
use parry3d::shape::{Capsule, Cuboid, Shape};

use crate::arm_geometry::{self_collision_pairs, CAPSULE_COUNT};
use crate::{ArmPart, ClothObstacle, PosedArm};

/// Something an arm part can hit.
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    /// Another part of the same arm.
    SelfPart(ArmPart),
    /// A part of the other arm.
    OtherArm(ArmPart),
    /// A fixed box of `[world]`, by name.
    Box(String),
    Camera,
    Cloth,
}

/// The first contact found.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    pub part: ArmPart,
    pub with: Obstacle,
}

impl std::fmt::Display for Collision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let part = self.part.name();
        match &self.with {
            Obstacle::SelfPart(p) => write!(f, "{part} hits its own {}", p.name()),
            Obstacle::OtherArm(p) => write!(f, "{part} hits the other arm's {}", p.name()),
            Obstacle::Box(name) => write!(f, "{part} hits box `{name}`"),
            Obstacle::Camera => write!(f, "{part} hits the camera"),
            Obstacle::Cloth => write!(f, "{part} hits the cloth"),
        }
    }
}

/// Whether the hand may touch the cloth (it must, to grasp it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClothContact {
    /// Every part must keep clear of the cloth.
    Forbidden,
    /// The hand and link7 may be in the cloth: the last centimetres of a grasp.
    HandAllowed,
}

/// An unsupported shape pair counts as a contact: the checker never guesses "free".
fn intersects(pa: &Pose, a: &dyn Shape, pb: &Pose, b: &dyn Shape) -> bool {
    intersection_test(pa, a, pb, b).map_or(true, |r| r.intersecting)
}

/// Two capsules (world coordinates) overlap: their segments' closest points, by
/// parry's closed form, are nearer than the radii. The generic dispatch runs GJK
/// for this pair, several times slower, and arm-arm and self pairs are most checks.
fn capsules_overlap(a: &Capsule, b: &Capsule) -> bool {
    let (la, lb) = closest_points_segment_segment_with_locations_nD((&a.segment.a, &a.segment.b), (&b.segment.a, &b.segment.b));
    let (pa, pb) = (a.segment.point_at(&la), b.segment.point_at(&lb));
    let r = a.radius + b.radius;
    (pa - pb).length_squared() <= r * r
}

#[derive(Debug, Clone)]
struct FixedBox {
    obstacle: Obstacle,
    pose: Pose,
    shape: Cuboid,
    aabb: Aabb,
}

impl FixedBox {
    fn new(obstacle: Obstacle, world_from_box: &Isometry3<f64>, size: [f64; 3]) -> Self {
        let t = world_from_box.translation.vector;
        let q = world_from_box.rotation;
        let pose = Pose::from_parts(
            PVec::new(t.x as f32, t.y as f32, t.z as f32),
            parry3d::math::Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
        );
        let shape = Cuboid::new(PVec::new(size[0] as f32 / 2.0, size[1] as f32 / 2.0, size[2] as f32 / 2.0));
        let aabb = shape.compute_aabb(&pose);
        Self { obstacle, pose, shape, aabb }
    }
}

/// The cell's collision model. The arms are posed with `padding_m` on every radius.
#[derive(Debug, Clone)]
pub struct CollisionWorld {
    padding_m: f64,
    bases: [Isometry3<f64>; 2],
    /// The stored configuration of each arm (what the other arm is checked against).
    arms: [PosedArm; 2],
    q: [Joints; 2],
    boxes: Vec<FixedBox>,
    cloth: ClothObstacle,
}

fn slot(arm: ArmId) -> usize {
    match arm {
        ArmId::Left => 0,
        ArmId::Right => 1,
    }
}

impl CollisionWorld {
    /// The world of a validated config: boxes of `[world]`, the camera, the arms at
    /// their `q_start`, no cloth.
    pub fn from_config(cfg: &CellConfig) -> Self {
        let w = &cfg.world;
        let mut boxes: Vec<FixedBox> =
            w.boxes.iter().map(|b| FixedBox::new(Obstacle::Box(b.name.clone()), &b.pose.to_isometry(), b.size_m)).collect();
        if w.camera_size_m.iter().all(|s| *s > 0.0) {
            boxes.push(FixedBox::new(Obstacle::Camera, &cfg.camera.pose_in_world.to_isometry(), w.camera_size_m));
        }
        let bases = [cfg.arms.left.base.to_isometry(), cfg.arms.right.base.to_isometry()];
        let q = [cfg.arms.left.q_start, cfg.arms.right.q_start];
        let arms = [PosedArm::new(&bases[0], &q[0], w.padding_m), PosedArm::new(&bases[1], &q[1], w.padding_m)];
        Self { padding_m: w.padding_m, bases, arms, q, boxes, cloth: ClothObstacle::empty() }
    }

    pub fn padding_m(&self) -> f64 {
        self.padding_m
    }

    /// The same world with every arm radius grown by `padding_m` instead.
    pub fn with_padding(&self, padding_m: f64) -> Self {
        let mut w = self.clone();
        w.padding_m = padding_m;
        w.arms = [PosedArm::new(&w.bases[0], &w.q[0], padding_m), PosedArm::new(&w.bases[1], &w.q[1], padding_m)];
        w
    }

    pub fn base(&self, arm: ArmId) -> &Isometry3<f64> {
        &self.bases[slot(arm)]
    }

    /// Sets where `arm` stands (the obstacle the other arm is checked against).
    pub fn set_arm_configuration(&mut self, arm: ArmId, q: &Joints) {
        let i = slot(arm);
        self.q[i] = *q;
        self.arms[i] = PosedArm::new(&self.bases[i], q, self.padding_m);
    }

    /// This world with both arms where they were measured.
    pub fn with_arms_at(&self, left: &Joints, right: &Joints) -> Self {
        let mut world = self.clone();
        world.set_arm_configuration(ArmId::Left, left);
        world.set_arm_configuration(ArmId::Right, right);
        world
    }

    pub fn arm_configuration(&self, arm: ArmId) -> &Joints {
        &self.q[slot(arm)]
    }

    pub fn posed_arm(&self, arm: ArmId) -> &PosedArm {
        &self.arms[slot(arm)]
    }

    pub fn set_cloth(&mut self, cloth: ClothObstacle) {
        self.cloth = cloth;
    }

    pub fn cloth(&self) -> &ClothObstacle {
        &self.cloth
    }

    /// Checks `arm` at `q` against itself, the other arm (at its stored
    /// configuration), the fixed boxes, the camera and the cloth. Returns the first
    /// contact.
    pub fn check(&self, arm: ArmId, q: &Joints, cloth: ClothContact) -> Result<(), Collision> {
        let posed = PosedArm::new(&self.bases[slot(arm)], q, self.padding_m);
        self.check_posed(arm, &posed, cloth)
    }

    /// [`Self::check`] for an arm already posed (with this world's padding).
    pub fn check_posed(&self, arm: ArmId, posed: &PosedArm, cloth: ClothContact) -> Result<(), Collision> {
        let other = &self.arms[1 - slot(arm)];
        let identity = Pose::IDENTITY;

        // Self-contact uses the capsules as franka_description gives them: they already
        // enclose the links, and the padding on both would make a folded wrist touch
        // itself in a quarter of all poses.
        let unpadded = |c: &Capsule| Capsule { segment: c.segment, radius: c.radius - self.padding_m as f32 };
        for (i, j) in self_collision_pairs() {
            if posed.aabbs[i].intersects(&posed.aabbs[j]) && capsules_overlap(&unpadded(&posed.capsules[i]), &unpadded(&posed.capsules[j])) {
                return Err(Collision { part: PosedArm::part_of(i), with: Obstacle::SelfPart(PosedArm::part_of(j)) });
            }
        }
        for i in 0..CAPSULE_COUNT {
            let part = PosedArm::part_of(i);
            let (capsule, aabb) = (&posed.capsules[i], &posed.aabbs[i]);
            if aabb.intersects(&other.aabb) {
                for j in 0..CAPSULE_COUNT {
                    if aabb.intersects(&other.aabbs[j]) && capsules_overlap(capsule, &other.capsules[j]) {
                        return Err(Collision { part, with: Obstacle::OtherArm(PosedArm::part_of(j)) });
                    }
                }
            }
            if part.is_fixed_to_base() {
                continue;
            }
            for b in &self.boxes {
                if aabb.intersects(&b.aabb) && intersects(&identity, capsule, &b.pose, &b.shape) {
                    return Err(Collision { part, with: b.obstacle.clone() });
                }
            }
            let hand_allowed = cloth == ClothContact::HandAllowed && matches!(part, ArmPart::Hand | ArmPart::Link7);
            if let (Some(compound), false) = (&self.cloth.compound, hand_allowed) {
                if intersects(&identity, capsule, &identity, compound) {
                    return Err(Collision { part, with: Obstacle::Cloth });
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_capsule_overlap_agrees_with_parry_gjk() {
        let mut rng = seeded_rng::SplitMix64::new(4);
        let mut point = || PVec::new(rng.uniform(-0.3, 0.3) as f32, rng.uniform(-0.3, 0.3) as f32, rng.uniform(-0.3, 0.3) as f32);
        let (mut overlapping, mut disagreements) = (0, 0);
        for k in 0..20_000 {
            let a = Capsule::new(point(), point(), 0.02 + (k % 7) as f32 * 0.01);
            let b = Capsule::new(point(), point(), 0.03);
            let gjk = intersects(&Pose::IDENTITY, &a, &Pose::IDENTITY, &b);
            let closed = capsules_overlap(&a, &b);
            overlapping += usize::from(closed);
            if gjk != closed {
                // Only at grazing contact, within GJK's f32 tolerance (a few tenths of a millimetre; the padding is centimetres).
                let (la, lb) = closest_points_segment_segment_with_locations_nD((&a.segment.a, &a.segment.b), (&b.segment.a, &b.segment.b));
                let gap = (a.segment.point_at(&la) - b.segment.point_at(&lb)).length() - a.radius - b.radius;
                assert!(gap.abs() < 5e-4, "disagreement {gap} m from contact");
                disagreements += 1;
            }
        }
        assert!(overlapping > 2000 && disagreements < 10, "{overlapping} overlapping, {disagreements} grazing disagreements");
    }
}
