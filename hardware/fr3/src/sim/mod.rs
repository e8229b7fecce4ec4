//! A simulated FR3: the rigid-body model of `fr3_model` with the Franka Hand,
//! motor armature and joint friction, integrated in substeps, behind the same
//! read → write interface as the real robot, with the robot's own behaviour
//! (gravity and friction compensation, torque-sensor noise, reflexes).

mod cloth_spring;
mod config;
mod reflexes;
mod sim_arm;

pub use cloth_spring::ClothSpring;
pub use config::SimFr3Config;
pub use reflexes::ROBOT_Q_LOWER;
pub use reflexes::ROBOT_Q_UPPER;
pub use sim_arm::SimFr3;
