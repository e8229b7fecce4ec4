mod common;

use nalgebra::Point3;
use sim_scene::{ClothHold, ClothScene, SceneSettings};

fn median_z(points: &[Point3<f64>]) -> f64 {
    let mut z: Vec<f64> = points.iter().map(|p| p.z).collect();
    z.sort_by(f64::total_cmp);
    z[z.len() / 2]
}

#[test]
fn pile_lies_in_its_footprint_above_the_table_and_its_peak_stands_out() {
    let s = SceneSettings::default();
    for seed in 0..200 {
        let scene = ClothScene::new(s.clone(), seed).unwrap();
        assert_eq!(scene.hold(), ClothHold::OnTable);
        for p in scene.points() {
            assert!(
                (s.pile_min_m[0]..=s.pile_max_m[0]).contains(&p.x) && (s.pile_min_m[1]..=s.pile_max_m[1]).contains(&p.y),
                "seed {seed}: {p} outside the footprint"
            );
            assert!(p.z > s.table_top_z_m, "seed {seed}: {p} not above the table");
        }
        let top = scene.highest_point();
        let height = top.z - s.table_top_z_m;
        assert!(
            height >= s.pile_height_m[0] && height <= s.pile_height_m[1] + 0.005,
            "seed {seed}: pile height {height}"
        );
        let stand_out = top.z - median_z(scene.points());
        assert!(stand_out >= 0.03, "seed {seed}: highest point only {stand_out} m above the median");
    }
}

#[test]
fn pile_is_deterministic_per_seed_and_differs_between_seeds_and_piles() {
    let s = SceneSettings::default();
    let a = ClothScene::new(s.clone(), 7).unwrap();
    let b = ClothScene::new(s.clone(), 7).unwrap();
    let c = ClothScene::new(s.clone(), 8).unwrap();
    assert_eq!(a.points(), b.points());
    assert_ne!(a.points(), c.points());

    let mut d = ClothScene::new(s, 7).unwrap();
    d.reset(1);
    assert_ne!(a.points(), d.points());
    d.reset(0);
    assert_eq!(a.points(), d.points());
}

#[test]
fn grid_follows_the_longer_side() {
    let s = SceneSettings {
        cloth_size_m: [0.4, 0.5],
        particles: 40,
        pile_max_m: [0.1, 0.05],
        ..Default::default()
    };
    let scene = ClothScene::new(s, 1).unwrap();
    assert_eq!(scene.grid_shape(), [32, 40]);
    assert_eq!(scene.points().len(), 32 * 40);
    assert!((scene.particle_spacing_m() - 0.4 / 31.0).abs() < 1e-12);
}

#[test]
fn invalid_settings_are_refused_by_new() {
    let s = SceneSettings {
        particles: 500,
        ..Default::default()
    };
    let e = ClothScene::new(s, 0).expect_err("refused");
    assert!(e.to_string().contains("particles = 500"), "{e}");
}
