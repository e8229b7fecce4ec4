use crate::Pacing;

/// Parameters of the simulated arm. Defaults: MuJoCo Menagerie's FR3 armature and
/// friction loss (SPEC §4), the robot compensating friction with a 20 % model error,
/// 4 substeps per 1 ms tick.
#[derive(Debug, Clone, PartialEq)]
pub struct SimFr3Config {
    pub q_initial: [f64; 7],
    /// Reflected rotor inertia added to the mass matrix diagonal, kg m^2.
    pub armature: [f64; 7],
    /// Coulomb friction magnitude, Nm.
    pub coulomb_friction_nm: [f64; 7],
    /// Viscous friction, Nm s/rad.
    pub viscous_friction: [f64; 7],
    /// Fraction of the friction the robot's own compensation misses (0 = perfect).
    pub friction_compensation_error: f64,
    /// Standard deviation of the measured joint torque noise, Nm.
    pub torque_noise_std_nm: f64,
    pub seed: u64,
    /// Integration substeps per 1 ms robot period.
    pub substeps: u32,
    pub pacing: Pacing,
    /// Consecutive lost commands that raise communication_constraints_violation
    /// (libfranka: 20).
    pub max_consecutive_lost: u32,
}

/// The pose Franka calls "ready": TCP 0.3069 m in front of the base, pointing down.
pub const READY_POSE: [f64; 7] =
    [0.0, -std::f64::consts::FRAC_PI_4, 0.0, -3.0 * std::f64::consts::FRAC_PI_4, 0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_4];

impl Default for SimFr3Config {
    fn default() -> Self {
        Self {
            q_initial: READY_POSE,
            armature: fr3_model::FR3_ARMATURE,
            coulomb_friction_nm: [1.137, 1.137, 1.137, 1.137, 0.763, 0.763, 0.763],
            viscous_friction: [0.003; 7],
            friction_compensation_error: 0.2,
            torque_noise_std_nm: 0.05,
            seed: 1,
            substeps: 4,
            pacing: Pacing::RealTime,
            max_consecutive_lost: 20,
        }
    }
}
