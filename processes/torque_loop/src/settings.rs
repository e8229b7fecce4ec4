//! rt_config → the torque loop's parts: controller gains and limits, real-time
//! request, simulated arm and cloth.

use arm_control::{ControllerConfig, ForceEstimatorConfig, JointImpedance, StretchConfig};
use arm_safety::{TrackingGuard, TrajectoryCheck};
use cell_config::{ArmBackend as ArmBackendKind, CellConfig};
use cell_contract::ArmId;
use cell_process::realtime::RealtimeRequest;
use fr3_hardware::sim::SimFr3Config;
use fr3_hardware::Pacing;

use crate::rt_loop::ClothLink;

pub struct TorqueLoopSettings {
    pub arm: ArmId,
    pub controller: ControllerConfig,
    pub realtime: RealtimeRequest,
    pub backend: ArmBackendKind,
    pub robot_ip: Option<String>,
    pub sim: SimFr3Config,
    pub cloth: ClothLink,
    pub cloth_thickness_m: f64,
    pub q_start: [f64; 7],
}

impl TorqueLoopSettings {
    pub fn from_config(config: &CellConfig, arm: ArmId, pacing: Pacing) -> Self {
        let t = &config.torque_loop;
        // ArmId names are exactly the config's two arm tables.
        let of = |a: ArmId| config.arms.by_name(a.name()).expect("[arms] has left and right");
        let (mine, partner) = (of(arm), of(arm.other()));
        let controller = ControllerConfig {
            impedance: JointImpedance { stiffness: t.stiffness, damping: t.damping, armature: fr3_model::FR3_ARMATURE },
            command_timeout_ns: t.command_timeout_ms * 1_000_000,
            stale_trajectory_ns: t.stale_trajectory_ms * 1_000_000,
            trajectory_check: TrajectoryCheck::default(),
            tracking_guard: TrackingGuard { max_position_error_rad: t.max_tracking_error_rad },
            stop_limit_fraction: t.stop_limit_fraction,
            torque_limit_fraction: t.torque_limit_fraction,
            force: ForceEstimatorConfig { cutoff_hz: t.force_filter_hz, ..ForceEstimatorConfig::default() },
            stretch: StretchConfig { acceleration_m_s2: t.stretch.acceleration_m_s2, ..StretchConfig::default() },
        };
        let s = &config.sim;
        let sim = SimFr3Config {
            q_initial: mine.q_start,
            friction_compensation_error: s.friction_compensation_error,
            torque_noise_std_nm: s.torque_noise_std_nm,
            // Two arms with one seed would share their noise.
            seed: s.seed.wrapping_add(arm as u64),
            substeps: s.substeps,
            pacing,
            max_consecutive_lost: s.max_consecutive_lost,
            ..SimFr3Config::default()
        };
        let cloth = ClothLink {
            base_from_partner_base: mine.base.to_isometry().inverse() * partner.base.to_isometry(),
            slack_length_m: s.cloth.slack_length_m,
            stiffness_n_m: s.cloth.stiffness_n_m,
        };
        Self {
            arm,
            controller,
            realtime: RealtimeRequest {
                fifo_priority: t.realtime.fifo_priority.min(99) as i32,
                lock_memory: t.realtime.lock_memory,
                stack_prefault_bytes: t.realtime.stack_prefault_kb as usize * 1024,
            },
            backend: mine.backend,
            robot_ip: mine.robot_ip.clone(),
            sim,
            cloth,
            cloth_thickness_m: s.cloth.thickness_m,
            q_start: mine.q_start,
        }
    }
}
