//! `[world]` and `[planner]`: the shipped values and precise errors for bad ones.

mod common;
use common::{edited, line_of, only_error, FILE};

#[test]
fn shipped_world_and_planner() {
    let c = cell_config::load_embedded_default().unwrap().config;
    let names: Vec<&str> = c.world.boxes.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["table", "wall_back", "wall_front", "wall_outer_right", "wall_outer_left", "ceiling"]);
    assert_eq!(c.planner.reach_m, 0.855);
    assert_eq!(c.planner.grasp_depth_m, 0.025);
    assert_eq!(c.planner.approach_offsets_m, [0.05, 0.10, 0.15, 0.20, 0.25]);
    assert_eq!(c.planner.sample_period_s(), 0.01);
    assert!(cell_config::fr3_within_limits(&c.planner.q_desired));
}

#[test]
fn cloth_spheres_must_cover_their_voxels() {
    let text = edited("sphere_radius_m = 0.02", "sphere_radius_m = 0.01");
    let e = only_error(&text);
    assert_eq!(e.key, "world.cloth.sphere_radius_m");
    assert_eq!(
        e.to_string(),
        format!(
            "{FILE}:{}: world.cloth.sphere_radius_m = 0.01: expected world.cloth.voxel_m / 2 (0.015)..=0.5 (metres; smaller spheres leave gaps)",
            line_of(&text, "sphere_radius_m = 0.01")
        )
    );
}

#[test]
fn approach_offsets_must_increase() {
    let text = edited("approach_offsets_m = [0.05, 0.10, 0.15, 0.20, 0.25]", "approach_offsets_m = [0.05, 0.10, 0.10, 0.20, 0.25]");
    let e = only_error(&text);
    assert_eq!(e.key, "planner.approach_offsets_m[2]");
    assert!(e.message.contains("expected increasing offsets in (0, 0.5]"), "{}", e.message);
}

#[test]
fn box_names_are_unique_and_sizes_positive() {
    let text = edited("name = \"wall_front\"", "name = \"wall_back\"");
    let e = only_error(&text);
    assert_eq!(e.key, "world.box[2].name");
    assert!(e.message.contains("unique box name"), "{}", e.message);

    let text = edited("size_m = [1.2, 2.0, 0.05]", "size_m = [1.2, 0.0, 0.05]");
    let e = only_error(&text);
    assert_eq!(e.key, "world.box[0].size_m[1]");
    assert!(e.message.contains("expected > 0 and <= 20"), "{}", e.message);
}

#[test]
fn desired_configuration_inside_the_joint_limits_and_unknown_keys_named() {
    let text = edited("q_desired = [1.0, 0.0, 0.0, -1.8, 0.0, 1.8, 0.785]", "q_desired = [1.0, 0.0, 0.0, -1.8, 0.0, 0.2, 0.785]");
    let e = only_error(&text);
    assert_eq!(e.key, "planner.q_desired[5]");
    assert!(e.message.contains("lower limit 0.5445"), "{}", e.message);

    let text = edited("reach_m = 0.855", "reach_m = 0.855\nreach_metres = 1.0");
    let e = only_error(&text);
    assert_eq!(e.key, "planner.reach_metres");
    assert_eq!(e.line, Some(line_of(&text, "reach_metres = 1.0")));
}
