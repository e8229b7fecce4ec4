//! The scene and its camera as the cell description (`rt_config/cell.toml`) sets
//! them: `[sim.scene]`, the table around `trial.pick`'s region, and `[camera]`'s
//! size, intrinsics and pose. The simulated camera and its benchmark share these.

use cell_config::CellConfig;

use crate::{SceneCamera, SceneSettings};

/// The table of the cell description's world: its top at z = 0, at least
/// 1.2 x 2.0 m (the `table` box of `[world]`), and covering step i's region.
pub fn scene_settings(config: &CellConfig) -> SceneSettings {
    let (s, pick) = (&config.sim.scene, &config.trial.pick);
    SceneSettings {
        cloth_size_m: s.cloth_size_m,
        particles: s.particles as usize,
        pile_min_m: s.pile_min_m,
        pile_max_m: s.pile_max_m,
        pile_height_m: s.pile_height_m,
        grasp_radius_m: s.grasp_radius_m,
        table_top_z_m: 0.0,
        table_min_m: [pick.table_region_min_m[0].min(-0.6), pick.table_region_min_m[1].min(-1.0)],
        table_max_m: [pick.table_region_max_m[0].max(0.6), pick.table_region_max_m[1].max(1.0)],
    }
}

pub fn scene_camera(config: &CellConfig) -> SceneCamera {
    let i = &config.camera.intrinsics;
    SceneCamera {
        width: config.camera.width as usize,
        height: config.camera.height as usize,
        fx: i.fx,
        fy: i.fy,
        cx: i.cx,
        cy: i.cy,
        world_from_camera: config.camera.pose_in_world.to_isometry(),
    }
}
