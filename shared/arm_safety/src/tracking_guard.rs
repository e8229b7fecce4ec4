//! Detecting that the arm no longer follows its reference.
//!
//! A large position error means a collision, a payload the model does not know, or a
//! controller fault; pushing harder would only make it worse, so the loop stops.

use core::fmt;

use crate::num_fmt::Num;

/// Bounds the per-joint error between the measured and the desired position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingGuard {
    /// Largest allowed |q - q_desired| per joint, rad. A NaN limit rejects everything.
    pub max_position_error_rad: f64,
}

/// The joint with the largest position error above the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingViolation {
    /// 1-based joint.
    pub joint: usize,
    /// Signed error `q - q_desired`, rad (NaN if either was not finite).
    pub error: f64,
    /// The allowed magnitude, rad.
    pub limit: f64,
}

impl fmt::Display for TrackingViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "joint {}: tracking error {} rad exceeds {} rad",
            self.joint,
            Num(self.error),
            Num(self.limit)
        )
    }
}

impl core::error::Error for TrackingViolation {}

impl TrackingGuard {
    /// A guard allowing `max_position_error_rad` per joint.
    pub const fn new(max_position_error_rad: f64) -> Self {
        Self { max_position_error_rad }
    }

    /// `Ok` if every joint is within the limit. Otherwise the first joint whose error
    /// is not finite, or else the one with the largest error.
    pub fn check(&self, q: &[f64; 7], q_desired: &[f64; 7]) -> Result<(), TrackingViolation> {
        let limit = self.max_position_error_rad;
        let mut worst: Option<TrackingViolation> = None;
        for j in 0..7 {
            let error = q[j] - q_desired[j];
            if !error.is_finite() {
                return Err(TrackingViolation { joint: j + 1, error: f64::NAN, limit });
            }
            if !(error.abs() <= limit) && worst.is_none_or(|w| error.abs() > w.error.abs()) {
                worst = Some(TrackingViolation { joint: j + 1, error, limit });
            }
        }
        worst.map_or(Ok(()), Err)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_the_worst_joint() {
        let guard = TrackingGuard::new(0.05);
        let q_d = [0.0; 7];
        assert_eq!(guard.check(&[0.05, -0.05, 0.0, 0.0, 0.0, 0.0, 0.0], &q_d), Ok(()));
        let err = guard.check(&[0.06, 0.0, -0.2, 0.1, 0.0, 0.0, 0.0], &q_d).unwrap_err();
        assert_eq!(err, TrackingViolation { joint: 3, error: -0.2, limit: 0.05 });
        assert_eq!(err.to_string(), "joint 3: tracking error -0.2 rad exceeds 0.05 rad");
    }

    #[test]
    fn non_finite_always_violates() {
        let guard = TrackingGuard::new(0.05);
        let mut q = [0.0; 7];
        q[5] = f64::INFINITY;
        assert_eq!(guard.check(&q, &[0.0; 7]).unwrap_err().joint, 6);
        let mut q_d = [0.0; 7];
        q_d[1] = f64::NAN;
        assert_eq!(guard.check(&[0.0; 7], &q_d).unwrap_err().joint, 2);
        assert!(TrackingGuard::new(f64::NAN).check(&[0.0; 7], &[0.0; 7]).is_err());
    }
}
