//! Latched fault bits (`cell_contract::arm_faults`).
//!
//! A fault that clears itself as soon as its cause disappears would let the arm
//! resume a motion nobody re-approved; the cell requires an explicit clear-faults
//! command, so bits only ever accumulate until [`FaultLatch::clear`].

/// A set of latched fault bits (see `cell_contract::arm_faults`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FaultLatch {
    bits: u32,
}

impl FaultLatch {
    /// No faults.
    pub const fn new() -> Self {
        Self { bits: 0 }
    }

    /// Latches `bits` in addition to those already set.
    pub fn raise(&mut self, bits: u32) {
        self.bits |= bits;
    }

    /// All latched bits.
    pub const fn active(&self) -> u32 {
        self.bits
    }

    /// Whether any bit is latched.
    pub const fn is_faulted(&self) -> bool {
        self.bits != 0
    }

    /// Whether any of `bits` is latched.
    pub const fn contains(&self, bits: u32) -> bool {
        self.bits & bits != 0
    }

    /// Removes every bit: only on an explicit clear-faults command.
    pub fn clear(&mut self) {
        self.bits = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cell_contract::arm_faults::{COMMAND_TIMEOUT, JOINT_VELOCITY, TRACKING_ERROR};

    #[test]
    fn bits_accumulate_until_cleared() {
        let mut latch = FaultLatch::new();
        assert!(!latch.is_faulted());
        latch.raise(JOINT_VELOCITY);
        latch.raise(COMMAND_TIMEOUT);
        latch.raise(0);
        latch.raise(JOINT_VELOCITY);
        assert_eq!(latch.active(), JOINT_VELOCITY | COMMAND_TIMEOUT);
        assert!(latch.is_faulted() && latch.contains(COMMAND_TIMEOUT) && !latch.contains(TRACKING_ERROR));
        latch.clear();
        assert_eq!(latch.active(), 0);
        assert!(!latch.is_faulted());
    }
}
