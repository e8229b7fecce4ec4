//! The scene and its camera as the cell description (`rt_config/cell.toml`) sets
//! them: `[sim.scene]`, `[world]`'s table, and `[camera]`'s
//! size, intrinsics and pose. The simulated camera and its benchmark share these.

use cell_config::CellConfig;

use crate::{SceneCamera, SceneSettings};

/// The scene on the cell description's table: the top face of `[world]`'s `table`
/// box (validation checks it is there and level whenever the simulated camera runs).
pub fn scene_settings(config: &CellConfig) -> Result<SceneSettings, String> {
    let s = &config.sim.scene;
    let table = config
        .world
        .table_top()
        .ok_or_else(|| format!("[world]: the scene needs a level [[world.box]] named {:?}", cell_config::TABLE_BOX))?;
    Ok(SceneSettings {
        cloth_size_m: s.cloth_size_m,
        particles: s.particles as usize,
        pile_min_m: s.pile_min_m,
        pile_max_m: s.pile_max_m,
        pile_height_m: s.pile_height_m,
        grasp_radius_m: s.grasp_radius_m,
        table_top_z_m: table.z_m,
        table_min_m: table.min_xy_m,
        table_max_m: table.max_xy_m,
    })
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
