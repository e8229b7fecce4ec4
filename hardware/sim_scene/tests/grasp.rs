mod common;

use common::{closed, open, parked};
use nalgebra::{Point3, Vector3};
use sim_scene::{ClothHold, ClothScene, SceneSettings};

const LEFT_PARK: f64 = 0.45;
const RIGHT_PARK: f64 = -0.45;

fn rest_distance(scene: &ClothScene, i: usize, j: usize) -> f64 {
    let (a, b) = (scene.rest_uv(i), scene.rest_uv(j));
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Checks that the cloth hangs from particle `held` at `tcp`.
fn assert_hangs_from(scene: &ClothScene, held: usize, tcp: Point3<f64>) {
    let points = scene.points();
    assert_eq!(points[held], tcp, "held particle not at the TCP");
    let mut farthest: f64 = 0.0;
    for (i, p) in points.iter().enumerate() {
        assert!(p.z <= tcp.z + 1e-9, "particle {i} at {p} above the TCP {tcp}");
        let r = rest_distance(scene, held, i);
        let d = (p - tcp).norm();
        assert!(d <= r + 1e-3, "particle {i} is {d} m from the TCP, more than its rest distance {r}");
        farthest = farthest.max(r);
    }
    let drop = tcp.z - scene.lowest_point().z;
    assert!(
        (drop - farthest).abs() < 0.005,
        "lowest point {drop} m below the TCP, farthest rest distance {farthest}"
    );
}

/// Right arm closes at the pile's highest point and lifts the cloth to `lift`.
fn pick_and_lift(scene: &mut ClothScene, lift: Point3<f64>) -> usize {
    let top = scene.highest_point();
    scene.update([parked(LEFT_PARK), open(top)]);
    scene.update([parked(LEFT_PARK), closed(top)]);
    assert_eq!(scene.hold(), ClothHold::Right);
    scene.update([parked(LEFT_PARK), closed(lift)]);
    scene.held_particles()[1].unwrap()
}

#[test]
fn closing_far_from_the_cloth_takes_nothing() {
    let mut scene = ClothScene::new(SceneSettings::default(), 3).unwrap();
    let before = scene.points().to_vec();
    let far = scene.highest_point() + Vector3::new(0.0, 0.0, 0.05);
    scene.update([closed(Point3::new(0.3, 0.4, 0.1)), closed(far)]);
    assert_eq!(scene.hold(), ClothHold::OnTable);
    // Still closed when lowered onto the cloth: only a closing gripper takes hold.
    scene.update([parked(LEFT_PARK), closed(scene.highest_point())]);
    assert_eq!(scene.hold(), ClothHold::OnTable);
    assert_eq!(scene.points(), &before[..]);
}

#[test]
fn closing_at_the_highest_point_picks_the_cloth_and_it_hangs_from_the_gripper() {
    let mut scene = ClothScene::new(SceneSettings::default(), 3).unwrap();
    let top = scene.highest_point();
    let top_index = scene.points().iter().position(|p| *p == top).unwrap();
    scene.update([parked(LEFT_PARK), closed(top)]);
    assert_eq!(scene.hold(), ClothHold::Right);
    assert_eq!(scene.held_particles(), [None, Some(top_index)]);
    assert_eq!(scene.points()[top_index], top);

    let lift = Point3::new(0.0, -0.1, 0.95);
    scene.update([parked(LEFT_PARK), closed(lift)]);
    assert_hangs_from(&scene, top_index, lift);
}

#[test]
fn a_gripper_a_little_off_the_cloth_takes_the_nearest_particle() {
    let mut scene = ClothScene::new(SceneSettings::default(), 4).unwrap();
    let tcp = scene.highest_point() + Vector3::new(0.0, 0.0, 0.03);
    scene.update([parked(LEFT_PARK), closed(tcp)]);
    let held = scene.held_particles()[1].expect("within grasp radius");
    let nearest = scene.points().iter().map(|p| (p - tcp).norm()).fold(f64::INFINITY, f64::min);
    assert_eq!((scene.points()[held] - tcp).norm(), nearest);
}

#[test]
fn moving_the_gripper_moves_the_cloth_with_it() {
    let mut scene = ClothScene::new(SceneSettings::default(), 5).unwrap();
    let lift = Point3::new(0.0, -0.1, 0.95);
    pick_and_lift(&mut scene, lift);
    let before = scene.points().to_vec();
    let shift = Vector3::new(0.08, 0.05, 0.02);
    scene.update([parked(LEFT_PARK), closed(lift + shift)]);
    for (a, b) in before.iter().zip(scene.points()) {
        assert!((b - (a + shift)).norm() < 1e-9, "{a} moved to {b}");
    }
}

#[test]
fn regrasp_at_the_lowest_point_hands_the_cloth_to_the_left_arm() {
    let s = SceneSettings::default();
    let mut scene = ClothScene::new(s.clone(), 6).unwrap();
    let lift = Point3::new(0.0, -0.1, 0.95);
    let right_particle = pick_and_lift(&mut scene, lift);
    let pile_before = ClothScene::new(s.clone(), 6).unwrap().points().to_vec();

    // Step ii: the left closes at the lowest point while the right still holds.
    let low = scene.lowest_point();
    let low_index = scene.points().iter().position(|p| *p == low).unwrap();
    scene.update([open(low), closed(lift)]);
    scene.update([closed(low), closed(lift)]);
    assert_eq!(scene.hold(), ClothHold::Both);
    assert_eq!(scene.held_particles(), [Some(low_index), Some(right_particle)]);
    // Still hanging from the right, which took hold first.
    assert_hangs_from(&scene, right_particle, lift);

    scene.update([closed(low), open(lift)]);
    assert_eq!(scene.hold(), ClothHold::Left);
    assert_eq!(scene.points()[low_index], low);
    let left_lift = Point3::new(0.0, 0.1, 0.95);
    scene.update([closed(left_lift), parked(RIGHT_PARK)]);
    assert_hangs_from(&scene, low_index, left_lift);

    scene.update([open(left_lift), parked(RIGHT_PARK)]);
    assert_eq!(scene.hold(), ClothHold::OnTable);
    for p in scene.points() {
        assert!(
            (s.pile_min_m[0]..=s.pile_max_m[0]).contains(&p.x) && (s.pile_min_m[1]..=s.pile_max_m[1]).contains(&p.y) && p.z > 0.0,
            "{p}"
        );
    }
    assert_ne!(scene.points(), &pile_before[..], "the drop must lay a new pile");
}

#[test]
fn drops_are_reproducible() {
    let run = || {
        let mut scene = ClothScene::new(SceneSettings::default(), 9).unwrap();
        let mut piles = Vec::new();
        for _ in 0..3 {
            let lift = Point3::new(0.0, -0.1, 0.9);
            pick_and_lift(&mut scene, lift);
            scene.update([parked(LEFT_PARK), open(lift)]);
            assert_eq!(scene.hold(), ClothHold::OnTable);
            piles.push(scene.points().to_vec());
        }
        piles
    };
    let (a, b) = (run(), run());
    assert_eq!(a, b);
    assert_ne!(a[0], a[1]);
    assert_ne!(a[1], a[2]);
}

#[test]
fn a_drape_not_lifted_clear_lies_on_the_table_instead_of_going_through_it() {
    let mut scene = ClothScene::new(SceneSettings::default(), 10).unwrap();
    pick_and_lift(&mut scene, Point3::new(0.0, -0.1, 0.3));
    assert!(scene.points().iter().all(|p| p.z > 0.0));
}
