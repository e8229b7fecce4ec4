use iceoryx2::prelude::ZeroCopySend;

use crate::error::{check_version, ContractError};

/// Common head of every message: who may read it, its order, and when it was made.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct MessageHeader {
    pub contract_version: u32,
    _reserved: u32,
    /// Per-publisher sequence, starting at 0 and incremented by one per message, so a
    /// receiver can count gaps.
    pub sequence: u64,
    /// CLOCK_MONOTONIC nanoseconds when the message was written.
    pub stamp_monotonic_ns: u64,
}

impl MessageHeader {
    pub fn new(sequence: u64, stamp_monotonic_ns: u64) -> Self {
        Self {
            contract_version: crate::CONTRACT_VERSION,
            _reserved: 0,
            sequence,
            stamp_monotonic_ns,
        }
    }

    pub fn now(sequence: u64) -> Self {
        Self::new(sequence, crate::clock::monotonic_ns())
    }

    pub fn validate(&self) -> Result<(), ContractError> {
        check_version(self.contract_version)
    }

    /// Age relative to `now_monotonic_ns`; a stamp from the future counts as age 0
    /// (clocks are shared, so that only happens for a rogue writer and the caller's
    /// staleness check still applies to the sequence).
    pub fn age_ns(&self, now_monotonic_ns: u64) -> u64 {
        now_monotonic_ns.saturating_sub(self.stamp_monotonic_ns)
    }
}
