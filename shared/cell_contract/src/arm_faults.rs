//! Bits of [`crate::ArmState::fault_flags`]. The low half mirrors the robot's own
//! reflexes (libfranka's `Errors`), the high half is what the torque loop's safety
//! layer rejected. A set bit stays set until an explicit clear-faults command.

// Raised by the robot (or the simulated FR3) itself.
pub const JOINT_POSITION_LIMITS: u32 = 1 << 0;
pub const JOINT_VELOCITY: u32 = 1 << 1;
pub const JOINT_TORQUE: u32 = 1 << 2;
/// libfranka's `controller_torque_discontinuity`: commanded torque rate above 1000 Nm/s.
pub const TORQUE_DISCONTINUITY: u32 = 1 << 3;
/// libfranka's `communication_constraints_violation`: too many consecutive lost commands.
pub const COMMUNICATION_CONSTRAINTS: u32 = 1 << 4;
/// The arm interface itself failed (connection lost, backend error).
pub const BACKEND: u32 = 1 << 5;

// Raised by the torque loop's safety layer.
pub const TRAJECTORY_REJECTED: u32 = 1 << 16;
pub const COMMAND_REJECTED: u32 = 1 << 17;
/// A commander (planner or supervisor) went silent during a motion.
pub const COMMAND_TIMEOUT: u32 = 1 << 18;
pub const STOP_REQUESTED: u32 = 1 << 19;
/// The measured state left the safety envelope (e.g. tracking error too large).
pub const TRACKING_ERROR: u32 = 1 << 20;

/// Faults the robot raises itself: the arm stops and the backend must recover.
pub const ROBOT_REFLEXES: u32 =
    JOINT_POSITION_LIMITS | JOINT_VELOCITY | JOINT_TORQUE | TORQUE_DISCONTINUITY | COMMUNICATION_CONSTRAINTS | BACKEND;

const NAMES: [(u32, &str); 11] = [
    (JOINT_POSITION_LIMITS, "joint_position_limits"),
    (JOINT_VELOCITY, "joint_velocity"),
    (JOINT_TORQUE, "joint_torque"),
    (TORQUE_DISCONTINUITY, "torque_discontinuity"),
    (COMMUNICATION_CONSTRAINTS, "communication_constraints"),
    (BACKEND, "backend"),
    (TRAJECTORY_REJECTED, "trajectory_rejected"),
    (COMMAND_REJECTED, "command_rejected"),
    (COMMAND_TIMEOUT, "command_timeout"),
    (STOP_REQUESTED, "stop_requested"),
    (TRACKING_ERROR, "tracking_error"),
];

/// Names of the set bits, in bit order (for `cell status` and logs).
pub fn names(flags: u32) -> impl Iterator<Item = &'static str> {
    NAMES.into_iter().filter(move |(bit, _)| flags & bit != 0).map(|(_, name)| name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_lists_set_bits_only() {
        let got: Vec<_> = names(JOINT_VELOCITY | COMMAND_TIMEOUT).collect();
        assert_eq!(got, ["joint_velocity", "command_timeout"]);
        assert_eq!(names(0).count(), 0);
    }

    #[test]
    fn every_bit_is_distinct_and_named() {
        let mut all = 0;
        for (bit, _) in NAMES {
            assert_eq!(all & bit, 0, "bit {bit:#x} used twice");
            all |= bit;
        }
        assert_eq!(names(all).count(), NAMES.len());
    }
}
