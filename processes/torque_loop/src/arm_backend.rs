//! The arm behind the loop, chosen by `[arms.<side>] backend`.

use fr3_hardware::sim::{ClothSpring, SimFr3};
use fr3_hardware::{ArmError, ArmInterface, RobotState};

pub enum ArmBackend {
    Sim(Box<SimFr3>),
    #[cfg(feature = "fci")]
    Fci(Box<fr3_hardware::fci::FciArm>),
}

impl ArmBackend {
    /// The simulated cloth only exists for simulated arms.
    pub fn set_cloth(&mut self, cloth: Option<ClothSpring>) {
        match self {
            ArmBackend::Sim(sim) => sim.set_cloth(cloth),
            #[cfg(feature = "fci")]
            ArmBackend::Fci(_) => {}
        }
    }

    pub fn is_simulated(&self) -> bool {
        matches!(self, ArmBackend::Sim(_))
    }
}

impl ArmInterface for ArmBackend {
    fn read(&mut self) -> Result<RobotState, ArmError> {
        match self {
            ArmBackend::Sim(a) => a.read(),
            #[cfg(feature = "fci")]
            ArmBackend::Fci(a) => a.read(),
        }
    }

    fn write(&mut self, tau: &[f64; 7]) -> Result<(), ArmError> {
        match self {
            ArmBackend::Sim(a) => a.write(tau),
            #[cfg(feature = "fci")]
            ArmBackend::Fci(a) => a.write(tau),
        }
    }

    fn recover(&mut self) -> Result<(), ArmError> {
        match self {
            ArmBackend::Sim(a) => a.recover(),
            #[cfg(feature = "fci")]
            ArmBackend::Fci(a) => a.recover(),
        }
    }
}
