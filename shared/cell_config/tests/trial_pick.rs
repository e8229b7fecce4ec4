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
