//! `[trial.pick]` and `[sim.scene]`: steps i-ii need a camera that sees the table,
//! and the simulated cloth must lie where step i looks for it.

mod common;

use common::{edited, errors_of, line_of, only_error};

#[test]
fn steps_i_ii_need_a_camera_that_sees_the_table() {
    let text = edited("\nsource = \"sim\"", "\nsource = \"replay\"");
    let e = only_error(&text);
    assert_eq!(e.key, "trial.pick.enabled");
    assert!(e.message.contains("needs a camera that sees the table: camera.source = \"sim\""), "{}", e.message);
    // Without steps i-ii the replay alone is fine.
    let text = text.replacen("[trial.pick]\n", "[trial.pick]\nenabled = false\n", 1).replacen("# 2024 samples begin; use it with camera.source = \"replay\". true needs a camera\n# that sees the table (camera.source = \"sim\" for now).\nenabled = true\n", "", 1);
    assert!(cell_config::parse_str(&text, common::FILE, std::path::Path::new("/cell/rt_config")).is_ok());
}

#[test]
fn the_simulated_camera_needs_steps_i_ii() {
    let text = edited("[trial.pick]\n", "[trial.pick]\nenabled = false\n").replacen("that sees the table (camera.source = \"sim\" for now).\nenabled = true\n", "that sees the table (camera.source = \"sim\" for now).\n", 1);
    let e = only_error(&text);
    assert_eq!(e.key, "camera.source");
    assert!(e.message.contains("it needs trial.pick.enabled = true"), "{}", e.message);
}

#[test]
fn the_simulated_pile_must_lie_in_the_table_region() {
    let text = edited("pile_max_m = [0.15, 0.12]", "pile_max_m = [0.15, 0.3]");
    let e = only_error(&text);
    assert_eq!(e.key, "sim.scene.pile_max_m[1]");
    assert!(e.message.contains("lies outside trial.pick.table_region_min_m[1]..table_region_max_m[1] = -0.4..0.15"), "{}", e.message);
}

#[test]
fn pick_and_scene_values_are_checked() {
    let text = edited("hanging_radius_m = 0.35", "hanging_radius_m = 3.5");
    let e = only_error(&text);
    assert_eq!(e.key, "trial.pick.hanging_radius_m");
    assert_eq!(e.line, Some(line_of(&text, "hanging_radius_m = 3.5")));
    let text = edited("q_lift_right = [-0.001, -0.298", "q_lift_right = [-0.001, -2.298");
    let e = only_error(&text);
    assert_eq!(e.key, "trial.pick.q_lift_right[1]");
    let text = edited("pile_height_m = [0.09, 0.14]", "pile_height_m = [0.14, 0.09]");
    assert_eq!(only_error(&text).key, "sim.scene.pile_height_m");
    let text = edited("particles = 40", "particles = 4");
    assert_eq!(only_error(&text).key, "sim.scene.particles");
    let text = edited("table_region_max_m = [0.30, 0.15, 0.40]", "table_region_max_m = [-0.5, 0.15, 0.40]");
    let errs = errors_of(&text);
    assert!(errs.iter().any(|e| e.key == "trial.pick.table_region_max_m[0]"), "{errs}");
}

#[test]
fn steps_i_ii_search_on_the_table_box_of_the_world() {
    let shipped = cell_config::parse_str(cell_config::EMBEDDED_DEFAULT, common::FILE, std::path::Path::new("/cell/rt_config")).unwrap();
    let top = shipped.config.world.table_top().unwrap();
    assert!((top.z_m - 0.0).abs() < 1e-12, "{top:?}");
    assert!((top.min_xy_m[0] + 0.6).abs() < 1e-12 && (top.max_xy_m[1] - 1.0).abs() < 1e-12, "{top:?}");
    // Turned a quarter about z, the footprint's x and y extents swap.
    let mut turned = shipped.config.world.clone();
    turned.boxes[0].pose.euler_xyz[2] = std::f64::consts::FRAC_PI_2;
    let t = turned.table_top().unwrap();
    assert!((t.max_xy_m[0] - 1.0).abs() < 1e-9 && (t.max_xy_m[1] - 0.6).abs() < 1e-9, "{t:?}");
    // Raised, tilted, renamed, or too small for step i's region.
    let raised = edited("pose.position = [0.0, 0.0, -0.025]", "pose.position = [0.0, 0.0, 0.075]");
    let top = cell_config::parse_str(&raised, common::FILE, std::path::Path::new("/cell/rt_config")).unwrap().config.world.table_top().unwrap();
    assert!((top.z_m - 0.1).abs() < 1e-12, "{top:?}");
    let e = only_error(&edited("name = \"table\"\npose.position = [0.0, 0.0, -0.025]\npose.euler_xyz = [0.0, 0.0, 0.0]", "name = \"table\"\npose.position = [0.0, 0.0, -0.025]\npose.euler_xyz = [0.1, 0.0, 0.0]"));
    assert_eq!(e.key, "world.box[0].pose.euler_xyz");
    assert!(e.message.contains("must be level"), "{}", e.message);
    let e = only_error(&edited("name = \"table\"", "name = \"bench\""));
    assert_eq!(e.key, "world.box");
    assert!(e.message.contains("needs a [[world.box]] named \"table\""), "{}", e.message);
    let e = only_error(&edited("size_m = [1.2, 2.0, 0.05]", "size_m = [1.2, 0.6, 0.05]"));
    assert_eq!(e.key, "trial.pick.table_region_max_m[1]");
    assert!(e.message.contains("reaches beyond the \"table\" box's top (-0.3..0.3)"), "{}", e.message);
}
