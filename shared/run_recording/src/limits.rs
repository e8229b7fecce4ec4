//! How much of the cell's traffic a recording keeps. The camera publishes 2K RGB-D
//! (19 MB a frame) at 15 Hz, inference every field plane at ~10 Hz and each arm its
//! state at 1 kHz; kept whole, a minute would be gigabytes. These limits keep a
//! minute-long demo at tens of megabytes and the recorder's CPU share small.

use std::time::Duration;

/// At most one camera frame per this period (2 Hz).
pub const CAMERA_PERIOD: Duration = Duration::from_millis(500);
/// Camera images are logged at 1/this of the camera's resolution in each direction.
pub const CAMERA_DOWNSCALE: u32 = 4;
/// JPEG quality of the logged colour image.
pub const JPEG_QUALITY: u8 = 85;
/// At most one set of dense fields per this period.
pub const FIELDS_PERIOD: Duration = Duration::from_secs(1);
/// Field planes are downscaled (by a whole factor) until neither side exceeds this.
pub const FIELDS_MAX_SIDE: u32 = 96;
/// At most one candidate list per this period (inference publishes ~10 a second).
pub const CANDIDATES_PERIOD: Duration = Duration::from_millis(200);
/// At most one state per arm per this period (50 Hz).
pub const ARM_STATE_PERIOD: Duration = Duration::from_millis(20);

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordingLimits {
    pub camera_period: Duration,
    pub camera_downscale: u32,
    pub jpeg_quality: u8,
    pub fields_period: Duration,
    pub fields_max_side: u32,
    pub candidates_period: Duration,
    pub arm_state_period: Duration,
}

impl Default for RecordingLimits {
    fn default() -> Self {
        Self {
            camera_period: CAMERA_PERIOD,
            camera_downscale: CAMERA_DOWNSCALE,
            jpeg_quality: JPEG_QUALITY,
            fields_period: FIELDS_PERIOD,
            fields_max_side: FIELDS_MAX_SIDE,
            candidates_period: CANDIDATES_PERIOD,
            arm_state_period: ARM_STATE_PERIOD,
        }
    }
}

/// Lets a stream of stamped messages through at most once per period, by the
/// messages' own stamps (so an irregular poll keeps the spacing).
#[derive(Debug, Clone, Copy)]
pub struct RateGate {
    period_ns: u64,
    last_ns: Option<u64>,
}

impl RateGate {
    pub fn new(period: Duration) -> Self {
        Self {
            period_ns: period.as_nanos().min(u64::MAX as u128) as u64,
            last_ns: None,
        }
    }

    /// True (and the stamp taken) when `stamp_ns` is a period past the last one let
    /// through. A stamp that goes backwards (a restarted publisher's clock is the
    /// same CLOCK_MONOTONIC, so only a rogue one) is let through and restarts the gate.
    pub fn admit(&mut self, stamp_ns: u64) -> bool {
        let open = match self.last_ns {
            None => true,
            Some(last) => stamp_ns < last || stamp_ns - last >= self.period_ns,
        };
        if open {
            self.last_ns = Some(stamp_ns);
        }
        open
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gate_admits_once_per_period_by_stamp() {
        let mut gate = RateGate::new(Duration::from_millis(20));
        let admitted: Vec<u64> = (0..100u64).map(|i| i * 1_000_000).filter(|&t| gate.admit(t)).collect();
        assert_eq!(admitted, vec![0, 20_000_000, 40_000_000, 60_000_000, 80_000_000]);
        // A stamp from before the last admitted one restarts the gate.
        assert!(gate.admit(5_000_000));
        assert!(!gate.admit(6_000_000));
    }
}
