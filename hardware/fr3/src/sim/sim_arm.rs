use cell_contract::arm_faults;
use fr3_model::Fr3Model;
use nalgebra::{SMatrix, SVector};

use super::cloth_spring::ClothSpring;
use super::config::SimFr3Config;
use super::reflexes::{command_reflexes, state_reflexes};
use crate::pacing::{PeriodClock, Wakeup};
use crate::{ArmError, ArmInterface, RobotState};

const PERIOD_NS: u64 = 1_000_000;
const PERIOD_S: f64 = 1e-3;
/// Width of the smooth Coulomb friction transition, rad/s: narrow enough to hold
/// like stiction, wide enough to stay stable at 4 substeps per millisecond.
const FRICTION_SMOOTHING_RAD_S: f64 = 0.02;

/// The simulated arm. `read` advances the plant by the periods that elapsed (the
/// robot applies the last torque it received to every period it got no new one).
pub struct SimFr3 {
    config: SimFr3Config,
    model: Fr3Model,
    clock: PeriodClock,
    noise: seeded_rng::SplitMix64,
    q: [f64; 7],
    dq: [f64; 7],
    ddq: [f64; 7],
    /// Torque the robot applies (gravity excluded), and the one before it.
    tau_applied: [f64; 7],
    tau_pending: Option<[f64; 7]>,
    cloth: Option<ClothSpring>,
    reflexes: u32,
    robot_tick: u64,
    lost_commands: u64,
    consecutive_lost: u32,
    last_lateness_ns: u64,
}

impl SimFr3 {
    pub fn new(config: SimFr3Config, model: Fr3Model) -> Self {
        let q = config.q_initial;
        Self {
            clock: PeriodClock::new(config.pacing, PERIOD_NS),
            noise: seeded_rng::SplitMix64::new(config.seed),
            config,
            model,
            q,
            dq: [0.0; 7],
            ddq: [0.0; 7],
            tau_applied: [0.0; 7],
            // A torque controller starts at zero torque (FCI).
            tau_pending: Some([0.0; 7]),
            cloth: None,
            reflexes: 0,
            robot_tick: 0,
            lost_commands: 0,
            consecutive_lost: 0,
            last_lateness_ns: 0,
        }
    }

    /// Engages (Some) or releases (None) a cloth held between this and another gripper.
    pub fn set_cloth(&mut self, cloth: Option<ClothSpring>) {
        self.cloth = cloth;
    }

    /// The plant's true joint position and velocity (for tests; the controller reads
    /// [`RobotState`]).
    pub fn true_state(&self) -> ([f64; 7], [f64; 7]) {
        (self.q, self.dq)
    }

    /// Force the cloth currently exerts on the TCP, base frame.
    pub fn cloth_force(&self) -> [f64; 3] {
        self.cloth.map(|c| c.force_on(&tcp_position(&self.q))).unwrap_or([0.0; 3])
    }

    /// One robot period with the torque the robot holds for it.
    fn advance_period(&mut self) {
        let tau = match self.tau_pending.take() {
            Some(tau) => {
                self.consecutive_lost = 0;
                let g = self.model.gravity(&self.q);
                if self.reflexes == 0 {
                    self.reflexes |= command_reflexes(&tau, &self.tau_applied, &g, PERIOD_S);
                }
                tau
            }
            None => {
                self.lost_commands += 1;
                self.consecutive_lost += 1;
                if self.consecutive_lost > self.config.max_consecutive_lost {
                    self.reflexes |= arm_faults::COMMUNICATION_CONSTRAINTS;
                }
                self.tau_applied
            }
        };
        self.tau_applied = tau;
        self.robot_tick += 1;
        if self.reflexes != 0 {
            // The robot stops on a reflex: brakes hold the joints where they are.
            self.dq = [0.0; 7];
            self.ddq = [0.0; 7];
            return;
        }
        let h = PERIOD_S / f64::from(self.config.substeps.max(1));
        for _ in 0..self.config.substeps.max(1) {
            self.substep(&tau, h);
        }
        self.reflexes |= state_reflexes(&self.q, &self.dq);
    }

    /// Semi-implicit Euler on (M + armature) ddq = tau + robot compensation - h(q, dq)
    /// - friction + tau_ext.
    fn substep(&mut self, tau_command: &[f64; 7], h: f64) {
        let c = &self.config;
        let bias = self.model.rnea(&self.q, &self.dq, &[0.0; 7]); // C dq + g
        let gravity = self.model.gravity(&self.q);
        let tau_ext = self.external_torque();
        let mut mass = self.model.mass_matrix(&self.q);
        let mut rhs = SVector::<f64, 7>::zeros();
        for j in 0..7 {
            mass[(j, j)] += c.armature[j];
            let friction = self.friction(j);
            // The robot compensates gravity exactly and friction up to its model error.
            let compensation = gravity[j] + (1.0 - c.friction_compensation_error) * friction;
            rhs[j] = tau_command[j] + compensation - bias[j] - friction + tau_ext[j];
        }
        let ddq = match mass.cholesky() {
            Some(chol) => chol.solve(&rhs),
            None => SVector::zeros(),
        };
        for j in 0..7 {
            self.ddq[j] = ddq[j];
            self.dq[j] += ddq[j] * h;
            self.q[j] += self.dq[j] * h;
        }
    }

    fn friction(&self, j: usize) -> f64 {
        let c = &self.config;
        let v = self.dq[j];
        c.coulomb_friction_nm[j] * (v / FRICTION_SMOOTHING_RAD_S).tanh() + c.viscous_friction[j] * v
    }

    fn external_torque(&self) -> [f64; 7] {
        let Some(cloth) = self.cloth else { return [0.0; 7] };
        let force = cloth.force_on(&tcp_position(&self.q));
        let jacobian: SMatrix<f64, 6, 7> = fr3_model::tcp_jacobian(&self.q);
        let mut tau = [0.0; 7];
        for (j, t) in tau.iter_mut().enumerate() {
            *t = (0..3).map(|r| jacobian[(r, j)] * force[r]).sum();
        }
        tau
    }

    /// What the link-side torque sensors read: the drive torque after friction and
    /// rotor inertia, plus noise.
    fn measured_torque(&mut self) -> [f64; 7] {
        let c = &self.config;
        let gravity = self.model.gravity(&self.q);
        let mut tau = [0.0; 7];
        for j in 0..7 {
            let friction = self.friction(j);
            let drive = self.tau_applied[j] + gravity[j] + (1.0 - c.friction_compensation_error) * friction;
            tau[j] = drive - friction - c.armature[j] * self.ddq[j] + self.noise.gaussian(c.torque_noise_std_nm);
        }
        tau
    }

    fn state(&mut self) -> RobotState {
        RobotState {
            robot_tick: self.robot_tick,
            q: self.q,
            dq: self.dq,
            tau_measured: self.measured_torque(),
            reflexes: self.reflexes,
            lateness_ns: self.last_lateness_ns,
            lost_commands: self.lost_commands,
        }
    }
}

fn tcp_position(q: &[f64; 7]) -> [f64; 3] {
    let p = fr3_model::tcp_pose(q).translation.vector;
    [p.x, p.y, p.z]
}

impl ArmInterface for SimFr3 {
    fn read(&mut self) -> Result<RobotState, ArmError> {
        let Wakeup { lateness_ns, missed_periods, .. } = self.clock.wait();
        self.last_lateness_ns = lateness_ns;
        // The period that just ended, then those nobody served.
        self.advance_period();
        for _ in 0..missed_periods {
            self.advance_period();
        }
        Ok(self.state())
    }

    fn write(&mut self, tau: &[f64; 7]) -> Result<(), ArmError> {
        self.tau_pending = Some(*tau);
        Ok(())
    }

    fn recover(&mut self) -> Result<(), ArmError> {
        self.reflexes = 0;
        self.consecutive_lost = 0;
        self.tau_applied = [0.0; 7];
        self.tau_pending = Some([0.0; 7]);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::config::READY_POSE;
    use crate::Pacing;

    fn arm() -> SimFr3 {
        let config = SimFr3Config { pacing: Pacing::FreeRunning, torque_noise_std_nm: 0.0, ..SimFr3Config::default() };
        SimFr3::new(config, Fr3Model::with_franka_hand())
    }

    #[test]
    fn zero_torque_floats_gravity_compensated() {
        let mut a = arm();
        for _ in 0..2000 {
            a.read().unwrap();
            a.write(&[0.0; 7]).unwrap();
        }
        let (q, _) = a.true_state();
        for j in 0..7 {
            assert!((q[j] - READY_POSE[j]).abs() < 1e-6, "joint {} drifted to {}", j + 1, q[j]);
        }
    }

    #[test]
    fn a_torque_pushes_the_joint_and_the_sensor_sees_it() {
        let mut a = arm();
        let mut tau = [0.0; 7];
        let mut last = a.read().unwrap();
        for k in 1..=200 {
            tau[0] = (k as f64 * 0.5).min(2.0); // ramped: torque rate 500 Nm/s
            a.write(&tau).unwrap();
            last = a.read().unwrap();
        }
        assert_eq!(last.reflexes, 0);
        assert!(last.dq[0] > 0.1, "joint 1 did not accelerate: {}", last.dq[0]);
        let g = Fr3Model::with_franka_hand().gravity(&last.q);
        assert!((last.tau_measured[1] - g[1]).abs() < 2.0, "measured torque should carry gravity");
    }

    #[test]
    fn a_torque_step_raises_torque_discontinuity_and_the_brakes_hold() {
        let mut a = arm();
        a.read().unwrap();
        let mut tau = [0.0; 7];
        tau[3] = 2.0; // 2000 Nm/s
        a.write(&tau).unwrap();
        let s = a.read().unwrap();
        assert_ne!(s.reflexes & arm_faults::TORQUE_DISCONTINUITY, 0);
        a.write(&[0.0; 7]).unwrap();
        let s = a.read().unwrap();
        assert!(s.dq.iter().all(|v| *v == 0.0), "brakes hold");
        a.recover().unwrap();
        let s = a.read().unwrap();
        assert_eq!(s.reflexes, 0);
    }

    #[test]
    fn more_than_the_allowed_lost_commands_in_a_row_raise_communication_constraints() {
        let mut a = arm();
        a.read().unwrap();
        a.write(&[0.0; 7]).unwrap();
        // The first read applies the command written; the next 20 get none.
        for _ in 0..21 {
            assert_eq!(a.read().unwrap().reflexes, 0, "20 lost commands are tolerated");
        }
        let s = a.read().unwrap();
        assert_eq!(s.reflexes, arm_faults::COMMUNICATION_CONSTRAINTS);
        assert_eq!(s.lost_commands, 21);
    }

    #[test]
    fn too_fast_or_past_the_limit_raises_the_motion_reflexes() {
        let mut a = arm();
        a.read().unwrap();
        let mut tau = [0.0; 7];
        let mut reflexes = 0;
        for k in 1..=3000 {
            tau[6] = (k as f64 * 0.9).min(11.0);
            a.write(&tau).unwrap();
            reflexes = a.read().unwrap().reflexes;
            if reflexes != 0 {
                break;
            }
        }
        assert_ne!(reflexes & (arm_faults::JOINT_VELOCITY | arm_faults::JOINT_POSITION_LIMITS), 0, "{reflexes:#x}");
    }
}
