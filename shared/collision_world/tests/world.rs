//! The collision world against the shipped cell description and hand-built scenes.

use cell_config::CellConfig;
use cell_contract::{ArmId, CameraIntrinsics};
use collision_world::arm_geometry::{self_collision_pairs, ARM_CAPSULES};
use collision_world::{cloth_from_depth, ClothContact, ClothObstacle, CollisionWorld, DepthImage, Obstacle, PosedArm};
use fr3_model::limits::{Q_LOWER, Q_UPPER};
use nalgebra::{Isometry3, Matrix4, Point3};


fn config() -> CellConfig {
    cell_config::load_embedded_default().unwrap().config
}

/// Closest distance between two segments by dense sampling: independent of parry.
fn sampled_segment_distance(a: &parry3d::shape::Capsule, b: &parry3d::shape::Capsule) -> f32 {
    let n = 200;
    let mut best = f32::INFINITY;
    for i in 0..=n {
        let p = a.segment.a + (a.segment.b - a.segment.a) * (i as f32 / n as f32);
        for j in 0..=n {
            let q = b.segment.a + (b.segment.b - b.segment.a) * (j as f32 / n as f32);
            best = best.min((p - q).length());
        }
    }
    best
}

#[test]
fn shipped_start_and_holding_configurations_are_free() {
    let cfg = config();
    let mut world = CollisionWorld::from_config(&cfg);
    for (name, q) in cfg.holding.in_order() {
        world.set_arm_configuration(ArmId::Left, q);
        world.check(ArmId::Left, q, ClothContact::Forbidden).unwrap_or_else(|c| panic!("holding {name}: {c}"));
        world
            .check(ArmId::Right, &cfg.arms.right.q_start, ClothContact::Forbidden)
            .unwrap_or_else(|c| panic!("right q_start with the left arm at {name}: {c}"));
    }
    world.check(ArmId::Right, &cfg.planner.q_desired, ClothContact::Forbidden).unwrap();
}

#[test]
fn arm_bent_down_hits_the_table() {
    let cfg = config();
    let world = CollisionWorld::from_config(&cfg);
    // Shoulder tipped forward, elbow stretched: the hand goes through the table top.
    let q = [0.6, 1.7, 0.0, -0.3, 0.0, 1.5, 0.785];
    let tcp = world.base(ArmId::Right) * fr3_model::tcp_pose(&q);
    assert!(tcp.translation.z < 0.0, "test setup: TCP at {}", tcp.translation.z);
    let c = world.check(ArmId::Right, &q, ClothContact::Forbidden).unwrap_err();
    assert_eq!(c.with, Obstacle::Box("table".into()), "{c} {q:?}");
}

#[test]
fn arms_reaching_for_each_other_collide() {
    let cfg = config();
    let mut world = CollisionWorld::from_config(&cfg);
    // Each arm leans 0.7 m toward the other at 0.4 m height; the bases are 0.9 m apart.
    let reach = [0.0, 0.5, 0.0, -1.2, 0.0, 1.7, 0.785];
    world.set_arm_configuration(ArmId::Left, &reach);
    let c = world.check(ArmId::Right, &reach, ClothContact::Forbidden).unwrap_err();
    assert!(matches!(c.with, Obstacle::OtherArm(_)), "{c}");
    // Back at the holding pose the left arm is out of the way again.
    world.set_arm_configuration(ArmId::Left, &cfg.holding.q_default);
    world.check(ArmId::Right, &cfg.arms.right.q_start, ClothContact::Forbidden).unwrap();
}

#[test]
fn reported_self_contacts_are_real_and_never_between_neighbours() {
    let cfg = config();
    let world = CollisionWorld::from_config(&cfg);
    let mut rng = seeded_rng::SplitMix64::new(11);
    let mut found = 0;
    for _ in 0..20_000 {
        let q = rng.joints(&Q_LOWER, &Q_UPPER);
        let Err(c) = world.check(ArmId::Right, &q, ClothContact::Forbidden) else { continue };
        let Obstacle::SelfPart(other) = c.with else { continue };
        found += 1;
        assert!(other.index().abs_diff(c.part.index()) >= 2, "{c}");
        // Some checked pair of these two parts really overlaps (unpadded radii).
        let posed = PosedArm::new(world.base(ArmId::Right), &q, 0.0);
        let overlap = self_collision_pairs().any(|(i, j)| {
            let parts = (ARM_CAPSULES[i].part, ARM_CAPSULES[j].part);
            (parts == (c.part, other) || parts == (other, c.part))
                && sampled_segment_distance(&posed.capsules[i], &posed.capsules[j])
                    <= posed.capsules[i].radius + posed.capsules[j].radius + 1e-3
        });
        assert!(overlap, "{c} at {q:?}");
        if found >= 20 {
            break;
        }
    }
    assert!(found >= 5, "only {found} self contacts in random configurations");
}

#[test]
fn padding_grows_every_capsule() {
    let cfg = config();
    let world = CollisionWorld::from_config(&cfg);
    // Lower the right arm's TCP toward the table, 30 cm in front of the cloth's
    // plane, until it first touches at this padding.
    let touch_height = |w: &CollisionWorld| {
        (0..200)
            .map(|k| 0.6 - k as f64 * 0.005)
            .find(|z| {
                let mut o_t_ee = Matrix4::identity();
                o_t_ee.fixed_view_mut::<3, 3>(0, 0).copy_from(&nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0));
                o_t_ee.fixed_view_mut::<3, 1>(0, 3).copy_from(&nalgebra::Vector3::new(0.45, 0.3, *z));
                let q = fr3_model::ik_sweep_closest(&o_t_ee, 0.05, &cfg.arms.right.q_start, &cfg.arms.right.q_start).0.unwrap();
                w.check(ArmId::Right, &q, ClothContact::Forbidden).is_err()
            })
            .unwrap()
    };
    let at_default = touch_height(&world);
    let at_large = touch_height(&world.with_padding(world.padding_m() + 0.05));
    eprintln!("first contact at TCP height {at_default} m (padding {}), {at_large} m (+5 cm)", world.padding_m());
    // The fingertip capsule (radius 0.012 + padding) ends at the TCP: contact when
    // the TCP is within that radius of the table top.
    assert!((at_default - (0.012 + world.padding_m())).abs() <= 0.006, "{at_default}");
    assert!((at_large - at_default - 0.05).abs() <= 0.006, "{at_large} vs {at_default}");
}

fn plane_depth(cfg: &CellConfig, distance_m: f32) -> (Vec<f32>, usize, usize, CameraIntrinsics) {
    let (w, h) = (cfg.camera.width as usize, cfg.camera.height as usize);
    let i = &cfg.camera.intrinsics;
    (vec![distance_m; w * h], w, h, CameraIntrinsics { fx: i.fx, fy: i.fy, cx: i.cx, cy: i.cy })
}

#[test]
fn cloth_from_a_depth_plane_lies_on_the_plane_inside_the_region() {
    let cfg = config();
    let (depth, width, height, intrinsics) = plane_depth(&cfg, 1.3);
    let world_from_camera = cfg.camera.pose_in_world.to_isometry();
    let image = DepthImage { depth_m: &depth, width, height, intrinsics, world_from_camera };
    let cloth = cloth_from_depth(&image, &cfg.world.cloth, &[]);
    assert!(cloth.len() > 50, "{}", cloth.len());
    let camera_from_world = world_from_camera.inverse();
    let c = &cfg.world.cloth;
    for p in &cloth.centres {
        let world = Point3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        let in_camera = camera_from_world * world;
        assert!((in_camera.z - 1.3).abs() < 1e-4, "{in_camera}");
        for k in 0..3 {
            assert!(world[k] >= c.region_min_m[k] - 1e-5 && world[k] <= c.region_max_m[k] + 1e-5);
        }
    }
    // One sphere per voxel.
    let voxel = c.voxel_m as f32;
    let mut keys: Vec<_> = cloth.centres.iter().map(|p| p.map(|v| (v / voxel).floor() as i32)).collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), cloth.len());
}

#[test]
fn depth_points_on_an_arm_are_not_cloth() {
    let cfg = config();
    let world = CollisionWorld::from_config(&cfg);
    let world_from_camera = cfg.camera.pose_in_world.to_isometry();
    let (_, width, height, intrinsics) = plane_depth(&cfg, 1.0);
    // A depth image that sees only the right arm's TCP (every other pixel empty).
    let mut depth = vec![0.0f32; width * height];
    let tcp = world.base(ArmId::Right) * fr3_model::tcp_pose(&cfg.arms.right.q_start);
    let seen = world_from_camera.inverse() * Point3::from(tcp.translation.vector);
    let (u, v) = ((intrinsics.fx * seen.x / seen.z + intrinsics.cx).round() as usize, (intrinsics.fy * seen.y / seen.z + intrinsics.cy).round() as usize);
    let mut cfg_cloth = cfg.world.cloth.clone();
    cfg_cloth.pixel_stride = 1;
    cfg_cloth.region_min_m = [-1.0, -1.0, 0.0];
    cfg_cloth.region_max_m = [1.0, 1.0, 1.5];
    depth[v * width + u] = seen.z as f32;
    let image = DepthImage { depth_m: &depth, width, height, intrinsics, world_from_camera };
    assert_eq!(cloth_from_depth(&image, &cfg_cloth, &[]).len(), 1);
    assert_eq!(cloth_from_depth(&image, &cfg_cloth, &[world.posed_arm(ArmId::Right)]).len(), 0);
}

#[test]
fn the_hand_may_touch_the_cloth_only_when_allowed() {
    let cfg = config();
    let mut world = CollisionWorld::from_config(&cfg);
    let q = cfg.arms.right.q_start;
    let tcp: Isometry3<f64> = world.base(ArmId::Right) * fr3_model::tcp_pose(&q);
    let t = tcp.translation.vector;
    world.set_cloth(ClothObstacle::from_spheres(vec![[t.x as f32, t.y as f32, t.z as f32]], 0.02));
    let c = world.check(ArmId::Right, &q, ClothContact::Forbidden).unwrap_err();
    assert_eq!((c.part.name(), c.with), ("hand", Obstacle::Cloth));
    world.check(ArmId::Right, &q, ClothContact::HandAllowed).unwrap();
    // A sphere on the elbow is never allowed.
    let elbow = world.base(ArmId::Right) * fr3_model::forward_kinematics(&q).links[3];
    let e = elbow.translation.vector;
    world.set_cloth(ClothObstacle::from_spheres(vec![[e.x as f32, e.y as f32, e.z as f32]], 0.02));
    assert_eq!(world.check(ArmId::Right, &q, ClothContact::HandAllowed).unwrap_err().with, Obstacle::Cloth);
}

#[test]
fn a_decimated_snapshot_of_a_frame_gives_the_same_cloth_as_the_full_image() {
    use cell_contract::{FrameHeader, FrameLayout, FrameView, MessageHeader};
    let cfg = config();
    let (w, h) = (cfg.camera.width, cfg.camera.height);
    let layout = FrameLayout::new(w, h);
    let mut header = FrameHeader::for_layout(layout, MessageHeader::new(9, 0));
    let i = &cfg.camera.intrinsics;
    header.intrinsics = CameraIntrinsics { fx: i.fx, fy: i.fy, cx: i.cx, cy: i.cy };
    // 64-byte aligned payload: RGB zeros, depth a slanted plane.
    let mut storage = vec![0u64; layout.payload_len().div_ceil(8)];
    let payload: &mut [u8] = &mut bytemuck::cast_slice_mut(&mut storage)[..layout.payload_len()];
    let (_, depth) = cell_contract::frame::split_payload_mut(&layout, payload);
    for (k, d) in depth.iter_mut().enumerate() {
        *d = 1.1 + 0.3 * (k % w as usize) as f32 / w as f32;
    }
    let full: Vec<f32> = depth.to_vec();
    let view = FrameView::new(&header, payload).unwrap();
    let world_from_camera = cfg.camera.pose_in_world.to_isometry();
    let snapshot = collision_world::DepthSnapshot::from_frame(&view, world_from_camera, 4);
    assert_eq!(snapshot.frame_sequence, 9);
    let mut strided = cfg.world.cloth.clone();
    strided.pixel_stride = 4;
    let mut every = cfg.world.cloth.clone();
    every.pixel_stride = 1;
    let intrinsics = header.intrinsics;
    let from_full = cloth_from_depth(&DepthImage { depth_m: &full, width: w as usize, height: h as usize, intrinsics, world_from_camera }, &strided, &[]);
    let from_snapshot = cloth_from_depth(&snapshot.image(), &every, &[]);
    assert!(from_full.len() > 50);
    assert_eq!(from_full.len(), from_snapshot.len());
    for (a, b) in from_full.centres.iter().zip(&from_snapshot.centres) {
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() < 1e-5, "{a:?} vs {b:?}");
        }
    }
}
