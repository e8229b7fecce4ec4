//! `scene_timing`: what the simulated camera (`camera.source = "sim"`) and steps
//! i-ii's searches cost per 2K frame, against copying a replayed frame's pixels
//! into the loaned sample (what the replay camera does per frame), measured in the
//! same run as the baseline.
//!
//!     cargo run --release -p cell_benches --bin scene_timing [-- --quick] [-- --json]
//!
//! Rendered: the shipped cell's pile on the table, and the cloth hanging from the
//! right gripper after a pick at the pile's highest point; searched: the highest
//! point in the first, the lowest in the second (`trial.pick`'s settings).

use std::hint::black_box;
use std::time::Instant;

use cell_benches::machine::{utc_now, Machine};
use cell_benches::stats::Summary;
use grasp_detection::{hanging_lowest, table_pick, CameraFrame, FrameGeometry, HangingLowestOptions, TablePickOptions};
use nalgebra::{Point3, Vector3};
use serde_json::json;
use sim_scene::{scene_camera, scene_settings, ClothScene, Gripper};

fn time_ns(rounds: usize, mut f: impl FnMut()) -> Vec<u64> {
    f();
    (0..rounds)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_nanos() as u64
        })
        .collect()
}

fn median_us(samples: &[u64]) -> f64 {
    Summary::from_ns(samples).map_or(f64::NAN, |s| s.median_us)
}

fn main() -> anyhow::Result<()> {
    let quick = std::env::args().any(|a| a == "--quick");
    let rounds = if quick { 3 } else { 30 };
    let cfg = cell_config::load_embedded_default().map_err(|e| anyhow::anyhow!("{e}"))?.config;
    let (camera, i) = (scene_camera(&cfg), &cfg.camera.intrinsics);
    let (width, height) = (camera.width, camera.height);
    let mut scene = ClothScene::new(scene_settings(&cfg).map_err(anyhow::Error::msg)?, cfg.sim.seed).map_err(|e| anyhow::anyhow!("{e}"))?;
    let (mut rgb, mut depth) = (vec![0u8; width * height * 3], vec![0f32; width * height]);
    let (replayed_rgb, replayed_depth) = (vec![7u8; width * height * 3], vec![1.5f32; width * height]);

    let copy = time_ns(rounds, || {
        rgb.copy_from_slice(black_box(&replayed_rgb));
        depth.copy_from_slice(black_box(&replayed_depth));
    });
    let render_pile = time_ns(rounds, || scene.render(&camera, &mut rgb, &mut depth).expect("buffers of the camera's size"));
    let geometry = FrameGeometry {
        intrinsics: cell_contract::CameraIntrinsics { fx: i.fx, fy: i.fy, cx: i.cx, cy: i.cy },
        world_from_camera: cell_contract::transform_conversion::isometry_to_transform(&camera.world_from_camera),
        world_from_arm_base: [&cfg.arms.left.base, &cfg.arms.right.base].map(|b| cell_contract::transform_conversion::isometry_to_transform(&b.to_isometry())),
        world_from_tcp: [cell_contract::Transform::IDENTITY; 2],
    };
    let pick = &cfg.trial.pick;
    let table = TablePickOptions {
        region_min_m: pick.table_region_min_m,
        region_max_m: pick.table_region_max_m,
        min_height_m: pick.min_height_m,
        pixel_stride: pick.pixel_stride as usize,
        ..TablePickOptions::default()
    };
    let mut found = None;
    let search_table = time_ns(rounds, || found = Some(table_pick(&CameraFrame::from_parts(&rgb, &depth, width, height, &geometry, true), &table)));
    let top = found.expect("searched").map_err(|e| anyhow::anyhow!("no pick in the rendered pile: {e}"))?.point_world;

    // Picked at the top and lifted where trial.pick.q_lift_right holds the gripper.
    let open = Gripper { tcp_world: Point3::new(0.0, 0.45, 1.0), closed: false };
    scene.update([open, Gripper { tcp_world: top, closed: true }]);
    let lifted = Point3::new(0.0, -0.15, 0.75);
    scene.update([open, Gripper { tcp_world: lifted, closed: true }]);
    let render_hanging = time_ns(rounds, || scene.render(&camera, &mut rgb, &mut depth).expect("buffers of the camera's size"));
    let hanging = HangingLowestOptions { radius_m: pick.hanging_radius_m, pixel_stride: pick.pixel_stride as usize, ..HangingLowestOptions::default() };
    let search_hanging = time_ns(rounds, || {
        black_box(hanging_lowest(&CameraFrame::from_parts(&rgb, &depth, width, height, &geometry, true), &lifted, &Vector3::new(0.0, -1.0, 0.0), &hanging)).ok();
    });

    let base = median_us(&copy);
    let report = json!({
        "command": if quick { "scene_timing --quick" } else { "scene_timing" },
        "date_utc": utc_now(),
        "machine": Machine::detect(),
        "frame": format!("{width}x{height}"),
        "rounds": rounds,
        "copy_frame_us": Summary::from_ns(&copy),
        "render_pile_us": Summary::from_ns(&render_pile),
        "render_hanging_us": Summary::from_ns(&render_hanging),
        "table_pick_us": Summary::from_ns(&search_table),
        "hanging_lowest_us": Summary::from_ns(&search_hanging),
        "render_pile_over_copy": median_us(&render_pile) / base,
        "render_hanging_over_copy": median_us(&render_hanging) / base,
    });
    println!(
        "2K frame: copy {base:.0} us; render pile {:.1} ms = {:.1} x copy, hanging {:.1} ms = {:.1} x copy; search highest {:.1} ms, lowest {:.1} ms",
        median_us(&render_pile) / 1000.0,
        median_us(&render_pile) / base,
        median_us(&render_hanging) / 1000.0,
        median_us(&render_hanging) / base,
        median_us(&search_table) / 1000.0,
        median_us(&search_hanging) / 1000.0
    );
    println!("{report}");
    Ok(())
}
