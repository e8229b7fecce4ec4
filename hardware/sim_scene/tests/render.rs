mod common;

use std::time::Instant;

use common::{closed, parked, zed};
use nalgebra::{Point3, Vector3};
use sim_scene::{ClothScene, SceneCamera, SceneError, SceneSettings};

struct Frame {
    rgb: Vec<u8>,
    depth: Vec<f32>,
}

fn render(scene: &ClothScene, cam: &SceneCamera) -> Frame {
    let mut f = Frame {
        rgb: vec![0; cam.width * cam.height * 3],
        depth: vec![0.0; cam.width * cam.height],
    };
    scene.render(cam, &mut f.rgb, &mut f.depth).unwrap();
    f
}

fn pixel(cam: &SceneCamera, p: &Point3<f64>) -> (usize, usize, f64) {
    let [u, v, z] = cam.project(p).expect("in front of the camera");
    let (u, v) = (u.round(), v.round());
    assert!(
        u >= 0.0 && v >= 0.0 && (u as usize) < cam.width && (v as usize) < cam.height,
        "{p} projects outside the image"
    );
    (u as usize, v as usize, z)
}

/// Camera-Z of the table-plane hit of pixel (u, v), computed apart from the renderer.
fn table_depth(cam: &SceneCamera, u: usize, v: usize) -> f64 {
    let ray = cam.world_from_camera.rotation * Vector3::new((u as f64 - cam.cx) / cam.fx, (v as f64 - cam.cy) / cam.fy, 1.0);
    let o = cam.world_from_camera.translation.vector;
    -o.z / ray.z
}

#[test]
fn depth_at_the_highest_point_is_its_camera_z() {
    let cam = zed(0.5);
    for seed in 0..20 {
        let scene = ClothScene::new(SceneSettings::default(), seed).unwrap();
        let f = render(&scene, &cam);
        let (u, v, z) = pixel(&cam, &scene.highest_point());
        let d = f.depth[v * cam.width + u] as f64;
        assert!((d - z).abs() < 0.01, "seed {seed}: depth {d} at the highest point's pixel, its camera Z {z}");
        assert_ne!(
            &f.rgb[3 * (v * cam.width + u)..][..3],
            &[196, 182, 158],
            "seed {seed}: table colour on the cloth"
        );
    }
}

#[test]
fn hanging_cloth_is_seen_at_its_depth_in_front_of_the_background() {
    let cam = zed(0.5);
    let mut scene = ClothScene::new(SceneSettings::default(), 2).unwrap();
    let top = scene.highest_point();
    scene.update([parked(0.45), closed(top)]);
    let tcp = Point3::new(0.0, -0.05, 0.9);
    scene.update([parked(0.45), closed(tcp)]);
    let f = render(&scene, &cam);
    // A point halfway down the cloth, below the gripper.
    let mid = scene
        .points()
        .iter()
        .min_by(|a, b| (*a - (tcp - Vector3::z() * 0.3)).norm().total_cmp(&(*b - (tcp - Vector3::z() * 0.3)).norm()))
        .unwrap();
    let (u, v, z) = pixel(&cam, mid);
    let d = f.depth[v * cam.width + u] as f64;
    assert!((d - z).abs() < 0.01, "depth {d}, camera Z {z}");
}

#[test]
fn table_pixels_have_the_ray_plane_depth_and_beyond_the_table_is_nan() {
    let cam = zed(0.5);
    let scene = ClothScene::new(SceneSettings::default(), 1).unwrap();
    let f = render(&scene, &cam);
    let (u, v, _) = pixel(&cam, &Point3::new(0.4, 0.6, 0.0));
    let d = f.depth[v * cam.width + u] as f64;
    let expected = table_depth(&cam, u, v);
    assert!((d - expected).abs() < 1e-4, "table depth {d}, ray-plane {expected}");
    assert_eq!(&f.rgb[3 * (v * cam.width + u)..][..3], &[196, 182, 158]);

    // The top row looks above the horizon; a point past the table's far edge.
    for u in [0, cam.width / 2, cam.width - 1] {
        assert!(f.depth[u].is_nan(), "top row pixel {u}: {}", f.depth[u]);
    }
    let (u, v, _) = pixel(&cam, &Point3::new(0.9, 0.0, 0.0));
    assert!(f.depth[v * cam.width + u].is_nan());
    assert_eq!(&f.rgb[3 * (v * cam.width + u)..][..3], &[22, 24, 28]);
}

#[test]
fn wrong_buffer_sizes_are_errors_naming_both_sizes() {
    let cam = zed(0.1);
    let scene = ClothScene::new(SceneSettings::default(), 1).unwrap();
    let n = cam.width * cam.height;
    let mut rgb = vec![0u8; n * 3];
    let mut depth = vec![0f32; n];
    let e = scene.render(&cam, &mut rgb[..n * 3 - 1], &mut depth).unwrap_err();
    assert_eq!(
        e,
        SceneError::BufferSize {
            buffer: "rgb",
            actual: n * 3 - 1,
            expected: n * 3,
            width: cam.width,
            height: cam.height
        }
    );
    let e = scene.render(&cam, &mut rgb, &mut depth[..n - 5]).unwrap_err();
    let m = e.to_string();
    assert!(m.contains(&format!("{}", n - 5)) && m.contains(&format!("{n}")) && m.contains("depth"), "{m}");
    let bad = SceneCamera { fx: 0.0, ..cam };
    assert!(scene.render(&bad, &mut rgb, &mut depth).unwrap_err().to_string().contains("fx = 0"));
}

#[test]
fn rendering_twice_gives_identical_output() {
    let cam = zed(0.25);
    let scene = ClothScene::new(SceneSettings::default(), 11).unwrap();
    let a = render(&scene, &cam);
    let mut b = Frame {
        rgb: vec![7; a.rgb.len()],
        depth: vec![3.0; a.depth.len()],
    };
    scene.render(&cam, &mut b.rgb, &mut b.depth).unwrap();
    assert_eq!(a.rgb, b.rgb);
    let bits = |d: &[f32]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.depth), bits(&b.depth));
}

/// Full ZED resolution; run with
/// `cargo test --release -p sim_scene --test render -- --ignored --nocapture`.
#[test]
#[ignore]
fn render_timing_full_resolution() {
    let cam = zed(1.0);
    let mut scene = ClothScene::new(SceneSettings::default(), 1).unwrap();
    let mut f = render(&scene, &cam);
    let runs = 20;
    let t = Instant::now();
    for _ in 0..runs {
        scene.render(&cam, &mut f.rgb, &mut f.depth).unwrap();
    }
    let pile_ms = t.elapsed().as_secs_f64() * 1e3 / runs as f64;
    let top = scene.highest_point();
    scene.update([parked(0.45), closed(top)]);
    scene.update([parked(0.45), closed(Point3::new(0.0, -0.05, 0.9))]);
    let t = Instant::now();
    for _ in 0..runs {
        scene.render(&cam, &mut f.rgb, &mut f.depth).unwrap();
    }
    let hang_ms = t.elapsed().as_secs_f64() * 1e3 / runs as f64;
    println!(
        "render {} x {}: pile {pile_ms:.1} ms, hanging {hang_ms:.1} ms (mean of {runs})",
        cam.width, cam.height
    );
}
