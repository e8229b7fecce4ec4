//! `<cell>/inference/fields`: the dense network output for one frame, shared so
//! tools (viewers, recorders) can look at exactly what the model saw and said.
//! Payload: `[f32]`, channel-major (`channel_count` planes of `height x width`).

use iceoryx2::prelude::ZeroCopySend;

use crate::error::ContractError;
use crate::MessageHeader;

pub const MAX_FIELD_CHANNELS: usize = 16;

/// Output channels of CeDiRNet-6DoF (SPEC §2), stored as `u32` ids in the header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum FieldChannel {
    CenterSin = 1,
    CenterCos = 2,
    LogDistance = 3,
    Segmentation = 4,
    RollSin = 5,
    RollCos = 6,
    PitchSin = 7,
    PitchCos = 8,
    YawSin = 9,
    YawCos = 10,
    /// LocNet output heat map.
    Localization = 11,
}

impl FieldChannel {
    pub fn from_raw(raw: u32) -> Option<Self> {
        use FieldChannel::*;
        [
            CenterSin, CenterCos, LogDistance, Segmentation, RollSin, RollCos, PitchSin,
            PitchCos, YawSin, YawCos, Localization,
        ]
        .into_iter()
        .find(|c| *c as u32 == raw)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct FieldsHeader {
    pub header: MessageHeader,
    /// Sequence of the camera frame the fields were computed from.
    pub frame_sequence: u64,
    /// Crop in full-image pixels: x0, y0, x1, y1 (exclusive end).
    pub crop: [u32; 4],
    /// Model input (and field) size.
    pub width: u32,
    pub height: u32,
    pub channel_count: u32,
    /// [`FieldChannel`] ids of the first `channel_count` planes.
    pub channels: [u32; MAX_FIELD_CHANNELS],
}

impl FieldsHeader {
    pub fn plane_len(&self) -> usize {
        self.width as usize * self.height as usize
    }

    pub fn validate(&self, payload_len: usize) -> Result<(), ContractError> {
        const MSG: &str = "inference fields";
        self.header.validate()?;
        if self.channel_count as usize > MAX_FIELD_CHANNELS {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "channel_count",
                value: self.channel_count.to_string(),
                expected: format!("<= {MAX_FIELD_CHANNELS}"),
            });
        }
        for &raw in &self.channels[..self.channel_count as usize] {
            if FieldChannel::from_raw(raw).is_none() {
                return Err(ContractError::InvalidField {
                    message: MSG,
                    field: "channels",
                    value: raw.to_string(),
                    expected: "a FieldChannel id 1..=11".into(),
                });
            }
        }
        if self.width == 0 || self.height == 0 || self.width > 4096 || self.height > 4096 {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "width x height",
                value: format!("{}x{}", self.width, self.height),
                expected: "1..=4096 each".into(),
            });
        }
        if self.crop[0] >= self.crop[2] || self.crop[1] >= self.crop[3] {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "crop",
                value: format!("{:?}", self.crop),
                expected: "x0 < x1 and y0 < y1".into(),
            });
        }
        let expected = self.plane_len() * self.channel_count as usize;
        if payload_len != expected {
            return Err(ContractError::SizeMismatch { message: MSG, expected, found: payload_len });
        }
        Ok(())
    }
}

/// iceoryx2 initialises user headers of loaned samples with `Default`; a 0x0 header
/// never validates, so an unfilled one cannot pass for fields.
impl Default for FieldsHeader {
    fn default() -> Self {
        FieldsHeader {
            header: MessageHeader::new(0, 0),
            frame_sequence: 0,
            crop: [0; 4],
            width: 0,
            height: 0,
            channel_count: 0,
            channels: [0; MAX_FIELD_CHANNELS],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> FieldsHeader {
        let mut channels = [0; MAX_FIELD_CHANNELS];
        channels[0] = FieldChannel::CenterSin as u32;
        channels[1] = FieldChannel::CenterCos as u32;
        FieldsHeader {
            header: MessageHeader::new(0, 0),
            frame_sequence: 1,
            crop: [10, 20, 110, 220],
            width: 8,
            height: 4,
            channel_count: 2,
            channels,
        }
    }

    #[test]
    fn accepts_consistent_and_rejects_inconsistent_fields() {
        let h = header();
        assert!(h.validate(64).is_ok());
        assert!(h.validate(63).is_err());
        let mut bad = h;
        bad.channels[1] = 99;
        assert!(bad.validate(64).is_err());
        let mut bad = h;
        bad.channel_count = 17;
        assert!(bad.validate(64).is_err());
        let mut bad = h;
        bad.crop = [5, 5, 5, 9];
        assert!(bad.validate(64).is_err());
    }
}
