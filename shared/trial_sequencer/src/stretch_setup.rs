//! Step iv's stretch: both grippers move apart along the line between their TCPs,
//! each at most half the distance left to `max_distance_m`. Shared by the trial
//! sequencer and `cell arm stretch`.

use cell_config::CellConfig;
use cell_contract::{ArmId, ArmState, StretchParams};
use nalgebra::{Point3, Vector3};

/// The TCP of `state` in the world.
pub fn world_tcp(config: &CellConfig, arm: ArmId, state: &ArmState) -> Point3<f64> {
    let base = config.arms.by_name(arm.name()).expect("the config has both arms").base.to_isometry();
    let t = state.base_from_tcp.translation();
    base * Point3::new(t[0], t[1], t[2])
}

/// The distance between the two TCPs, metres.
pub fn tcp_distance(config: &CellConfig, left: &ArmState, right: &ArmState) -> f64 {
    (world_tcp(config, ArmId::Left, left) - world_tcp(config, ArmId::Right, right)).norm()
}

/// The stretch command of each arm (left, right) from their states, or why there is none.
pub fn stretch_params(config: &CellConfig, left: &ArmState, right: &ArmState) -> Result<[StretchParams; 2], String> {
    let tcps = [world_tcp(config, ArmId::Left, left), world_tcp(config, ArmId::Right, right)];
    let distance = (tcps[0] - tcps[1]).norm();
    let s = &config.torque_loop.stretch;
    if distance >= s.max_distance_m {
        return Err(format!("grippers already {distance:.3} m apart (torque_loop.stretch.max_distance_m = {} m)", s.max_distance_m));
    }
    let mut params = [StretchParams::default(); 2];
    for (i, arm) in ArmId::ALL.into_iter().enumerate() {
        let away: Vector3<f64> = (tcps[i] - tcps[1 - i]).normalize();
        let base = config.arms.by_name(arm.name()).expect("the config has both arms").base.to_isometry();
        let in_base = base.rotation.inverse() * away;
        params[i] = StretchParams {
            direction_base: [in_base.x, in_base.y, in_base.z],
            speed_m_s: s.speed_m_s,
            force_threshold_n: s.force_threshold_n,
            max_travel_m: (s.max_distance_m - distance) / 2.0,
        };
    }
    Ok(params)
}
