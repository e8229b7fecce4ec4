//! Steps i-ii's searches ([`trial_sequencer::Action::Locate`]) in one camera frame:
//! the highest point of the cloth on the table ([`grasp_detection::table_pick`]) and
//! the lowest point of the cloth hanging from the right gripper
//! ([`grasp_detection::hanging_lowest`]), with the settings of `[trial.pick]` on
//! `[world]`'s table.

use cell_config::CellConfig;
use grasp_detection::{hanging_lowest, table_pick, CameraFrame, HangingLowestOptions, TablePickOptions};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};
use trial_sequencer::{LocateTarget, LocatedGrasp};

/// The left arm comes down at this angle below the horizontal: level, its wrist
/// would pass near the table or its own base for a low corner (see
/// `motion_planner/tests/arm_move.rs`).
const REGRASP_DOWN_RAD: f64 = std::f64::consts::FRAC_PI_4;

/// `target` in `frame`; `right_tcp`: the right gripper in the world (the cloth hangs from it in step ii).
pub fn locate(target: LocateTarget, frame: &CameraFrame<'_>, sequence: u64, config: &CellConfig, right_tcp: &Point3<f64>) -> Result<LocatedGrasp, String> {
    let pick = &config.trial.pick;
    let table_top_z_m = config
        .world
        .table_top()
        .ok_or_else(|| format!("[world]: steps i-ii need a level [[world.box]] named {:?}", cell_config::TABLE_BOX))?
        .z_m;
    match target {
        LocateTarget::TableHighest => {
            let options = TablePickOptions {
                region_min_m: pick.table_region_min_m,
                region_max_m: pick.table_region_max_m,
                min_height_m: pick.min_height_m,
                table_top_z_m,
                pixel_stride: pick.pixel_stride as usize,
                ..TablePickOptions::default()
            };
            let found = table_pick(frame, &options).map_err(|e| format!("step i, frame {sequence}: {e}"))?;
            let p = found.point_world;
            Ok(LocatedGrasp {
                frame_sequence: sequence,
                world_from_grasp: found.world_from_grasp,
                detail: format!(
                    "highest point ({:.3}, {:.3}, {:.3}), {:.3} m above the table, {} cloth points",
                    p.x, p.y, p.z, found.height_above_table_m, found.cloth_points
                ),
            })
        }
        LocateTarget::HangingLowest => {
            let options = HangingLowestOptions {
                radius_m: pick.hanging_radius_m,
                min_height_m: pick.hanging_min_height_m,
                table_top_z_m,
                pixel_stride: pick.pixel_stride as usize,
                ..HangingLowestOptions::default()
            };
            // The left arm comes from its own side, toward the right gripper.
            let left_base = config.arms.left.base.to_isometry().translation.vector;
            let across = Vector3::new(right_tcp.x - left_base.x, right_tcp.y - left_base.y, 0.0);
            let found = hanging_lowest(frame, right_tcp, &across, &options).map_err(|e| format!("step ii, frame {sequence}: {e}"))?;
            let p = found.point_world;
            Ok(LocatedGrasp {
                frame_sequence: sequence,
                world_from_grasp: tilted_down(&found.world_from_grasp, REGRASP_DOWN_RAD),
                detail: format!(
                    "lowest point ({:.3}, {:.3}, {:.3}), {:.3} m below the right gripper, {} cloth points",
                    p.x, p.y, p.z, found.below_tcp_m, found.cloth_points
                ),
            })
        }
    }
}

/// A grasp with a horizontal approach (z) turned `angle` downward about its
/// (horizontal) closing axis x, which stays as it is.
fn tilted_down(grasp: &Isometry3<f64>, angle: f64) -> Isometry3<f64> {
    let (x, z) = (grasp.rotation * Vector3::x(), grasp.rotation * Vector3::z());
    let z = (z * angle.cos() - Vector3::z() * angle.sin()).normalize();
    let x = (x - z * x.dot(&z)).normalize();
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, z.cross(&x), z]));
    Isometry3::from_parts(grasp.translation, UnitQuaternion::from_rotation_matrix(&r))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tilting_turns_the_approach_down_and_keeps_the_closing_axis() {
        let level = Isometry3::from_parts(
            nalgebra::Translation3::new(0.1, -0.2, 0.3),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
                Vector3::x(),
                Vector3::z(),
                -Vector3::y(),
            ]))),
        );
        let t = tilted_down(&level, std::f64::consts::FRAC_PI_4);
        let z = t.rotation * Vector3::z();
        assert!((z - Vector3::new(0.0, -1.0, -1.0).normalize()).norm() < 1e-12, "{z}");
        assert!((t.rotation * Vector3::x() - Vector3::x()).norm() < 1e-12);
        assert_eq!(t.translation, level.translation);
        assert!((t.rotation.to_rotation_matrix().matrix().determinant() - 1.0).abs() < 1e-12);
    }
}
