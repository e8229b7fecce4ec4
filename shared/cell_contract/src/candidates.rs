//! `<cell>/inference/candidates`: ranked 6-DoF grasp candidates for one frame.

use iceoryx2::prelude::ZeroCopySend;

use crate::error::{check_finite, ContractError};
use crate::{MessageHeader, Transform};

pub const MAX_GRASP_CANDIDATES: usize = 64;

#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
pub struct GraspCandidate {
    /// Full-image pixel (column, row) of the grasp point.
    pub pixel: [f64; 2],
    /// LocNet confidence (raw heat at the peak).
    pub confidence: f64,
    /// Grasp pose: gripper z = approach, x = closing direction.
    pub camera_from_grasp: Transform,
    pub world_from_grasp: Transform,
    /// 1 when depth at the pixel was measured and valid, 0 when it came from a
    /// synthetic plane (replayed samples without depth maps).
    pub depth_measured: u32,
    _reserved: u32,
}

impl GraspCandidate {
    pub fn new(
        pixel: [f64; 2],
        confidence: f64,
        camera_from_grasp: Transform,
        world_from_grasp: Transform,
        depth_measured: bool,
    ) -> Self {
        Self {
            pixel,
            confidence,
            camera_from_grasp,
            world_from_grasp,
            depth_measured: depth_measured as u32,
            _reserved: 0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct GraspCandidates {
    pub header: MessageHeader,
    /// The camera frame the candidates were detected in: its sequence and its
    /// header stamp (CLOCK_MONOTONIC ns), so a consumer can tell candidates seen
    /// before a motion from those seen after it, whatever the detection took.
    pub frame_sequence: u64,
    pub frame_stamp_monotonic_ns: u64,
    /// Number of valid entries, sorted by descending confidence.
    pub count: u32,
    _reserved: u32,
    pub candidates: [GraspCandidate; MAX_GRASP_CANDIDATES],
}

impl GraspCandidates {
    pub fn new(header: MessageHeader, frame_sequence: u64, frame_stamp_monotonic_ns: u64) -> Self {
        Self {
            header,
            frame_sequence,
            frame_stamp_monotonic_ns,
            count: 0,
            _reserved: 0,
            candidates: [GraspCandidate::default(); MAX_GRASP_CANDIDATES],
        }
    }

    /// Appends a candidate; returns false (and keeps the list) when full.
    pub fn push(&mut self, candidate: GraspCandidate) -> bool {
        let n = self.count as usize;
        if n >= MAX_GRASP_CANDIDATES {
            return false;
        }
        self.candidates[n] = candidate;
        self.count += 1;
        true
    }

    /// The valid entries; only meaningful after [`Self::validate`] for received data.
    pub fn as_slice(&self) -> &[GraspCandidate] {
        &self.candidates[..(self.count as usize).min(MAX_GRASP_CANDIDATES)]
    }

    pub fn validate(&self) -> Result<(), ContractError> {
        const MSG: &str = "grasp candidates";
        self.header.validate()?;
        if self.count as usize > MAX_GRASP_CANDIDATES {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "count",
                value: self.count.to_string(),
                expected: format!("<= {MAX_GRASP_CANDIDATES}"),
            });
        }
        let mut previous = f64::INFINITY;
        for c in self.as_slice() {
            check_finite(MSG, "pixel/confidence", &[c.pixel[0], c.pixel[1], c.confidence])?;
            if !c.camera_from_grasp.is_finite() || !c.world_from_grasp.is_finite() {
                return Err(ContractError::NotFinite { message: MSG, field: "pose" });
            }
            if c.confidence > previous {
                return Err(ContractError::InvalidField {
                    message: MSG,
                    field: "confidence",
                    value: c.confidence.to_string(),
                    expected: format!("sorted descending (previous {previous})"),
                });
            }
            previous = c.confidence;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_stops_at_capacity_and_validate_checks_order() {
        let mut list = GraspCandidates::new(MessageHeader::new(0, 0), 0, 0);
        for i in 0..MAX_GRASP_CANDIDATES + 3 {
            let c = GraspCandidate::new([1.0, 2.0], 1.0 / (i + 1) as f64, Transform::IDENTITY, Transform::IDENTITY, true);
            assert_eq!(list.push(c), i < MAX_GRASP_CANDIDATES);
        }
        assert_eq!(list.as_slice().len(), MAX_GRASP_CANDIDATES);
        assert!(list.validate().is_ok());
        list.candidates[5].confidence = 2.0;
        assert!(list.validate().is_err());
        list.candidates[5].confidence = f64::NAN;
        assert!(list.validate().is_err());
        list.count = 1000;
        assert!(list.validate().is_err());
    }
}
