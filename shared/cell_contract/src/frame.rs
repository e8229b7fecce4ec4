//! `<cell>/camera/frame`: one RGB-D capture. The payload is a byte slice holding
//! the RGB8 image followed by the f32 depth image; the header (an iceoryx2 user
//! header) says where each lies, so frame size is a deployment choice, not a type.

use iceoryx2::prelude::ZeroCopySend;

use crate::error::{check_finite, ContractError};
use crate::{CameraIntrinsics, FixedString, MessageHeader, Transform};

/// Alignment of the payload and of the depth block inside it: cache-line aligned
/// so depth can be read as `&[f32]` in place and copied with wide stores.
pub const FRAME_PAYLOAD_ALIGNMENT: usize = 64;

/// Stored as `u32` in the header: an enum read from memory a rogue process wrote
/// could hold an invalid discriminant, which is undefined behaviour in Rust.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum PixelFormat {
    /// 3 bytes per pixel, row-major, no padding.
    Rgb8 = 1,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum DepthSource {
    /// Depth measured by the camera (or recorded from it).
    Measured = 1,
    /// A fronto-parallel plane through the annotated grasp point: the replayed sample
    /// had no depth map. Geometry downstream works; cloth shape does not.
    SyntheticPlaneThroughGrasp = 2,
    /// A fronto-parallel plane at a configured distance (no depth, no annotation).
    SyntheticPlaneFixed = 3,
}

impl PixelFormat {
    pub fn from_raw(raw: u32) -> Option<Self> {
        (raw == Self::Rgb8 as u32).then_some(Self::Rgb8)
    }
}

impl DepthSource {
    pub fn from_raw(raw: u32) -> Option<Self> {
        match raw {
            1 => Some(Self::Measured),
            2 => Some(Self::SyntheticPlaneThroughGrasp),
            3 => Some(Self::SyntheticPlaneFixed),
            _ => None,
        }
    }
}

/// Where RGB and depth lie in the payload for a given image size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameLayout {
    pub width: u32,
    pub height: u32,
    pub rgb_offset: usize,
    pub rgb_len: usize,
    pub depth_offset: usize,
    pub depth_len: usize,
}

impl FrameLayout {
    pub const fn new(width: u32, height: u32) -> Self {
        let pixels = width as usize * height as usize;
        let rgb_len = pixels * 3;
        let depth_offset = rgb_len.div_ceil(FRAME_PAYLOAD_ALIGNMENT) * FRAME_PAYLOAD_ALIGNMENT;
        Self {
            width,
            height,
            rgb_offset: 0,
            rgb_len,
            depth_offset,
            depth_len: pixels * core::mem::size_of::<f32>(),
        }
    }

    pub const fn payload_len(&self) -> usize {
        self.depth_offset + self.depth_len
    }
}

/// Metadata of one frame: everything a consumer needs to turn pixels into world
/// geometry without asking another process.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct FrameHeader {
    pub header: MessageHeader,
    /// Wall-clock capture time for records; staleness uses `header.stamp_monotonic_ns`.
    pub capture_unix_ns: u64,
    pub width: u32,
    pub height: u32,
    /// A [`PixelFormat`] value.
    pub pixel_format: u32,
    /// A [`DepthSource`] value.
    pub depth_source: u32,
    pub rgb_offset: u64,
    pub rgb_len: u64,
    pub depth_offset: u64,
    pub depth_len: u64,
    pub intrinsics: CameraIntrinsics,
    pub world_from_camera: Transform,
    /// Arm base poses in the world, index by [`crate::ArmId`].
    pub world_from_arm_base: [Transform; 2],
    /// Franka Hand TCP poses in the world at capture.
    pub world_from_tcp: [Transform; 2],
    /// Where the frame came from (sample directory name, camera serial).
    pub source: FixedString<64>,
}

impl FrameHeader {
    pub fn layout(&self) -> FrameLayout {
        FrameLayout::new(self.width, self.height)
    }

    /// Checks a received header against the payload it came with. Everything a
    /// consumer indexes with is checked, so a rogue publisher cannot make a reader
    /// go out of bounds or compute with NaN poses.
    pub fn validate(&self, payload_len: usize) -> Result<(), ContractError> {
        const MSG: &str = "camera frame";
        self.header.validate()?;
        if self.width == 0 || self.height == 0 || self.width > 8192 || self.height > 8192 {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "width x height",
                value: format!("{}x{}", self.width, self.height),
                expected: "1..=8192 each".into(),
            });
        }
        if PixelFormat::from_raw(self.pixel_format).is_none() {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "pixel_format",
                value: self.pixel_format.to_string(),
                expected: "1 (Rgb8)".into(),
            });
        }
        if DepthSource::from_raw(self.depth_source).is_none() {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "depth_source",
                value: self.depth_source.to_string(),
                expected: "1..=3".into(),
            });
        }
        let layout = self.layout();
        let declared = [
            ("rgb_offset", self.rgb_offset, layout.rgb_offset),
            ("rgb_len", self.rgb_len, layout.rgb_len),
            ("depth_offset", self.depth_offset, layout.depth_offset),
            ("depth_len", self.depth_len, layout.depth_len),
        ];
        for (field, found, expected) in declared {
            if found != expected as u64 {
                return Err(ContractError::InvalidField {
                    message: MSG,
                    field,
                    value: found.to_string(),
                    expected: format!("{expected} for {}x{}", self.width, self.height),
                });
            }
        }
        if payload_len < layout.payload_len() {
            return Err(ContractError::SizeMismatch {
                message: MSG,
                expected: layout.payload_len(),
                found: payload_len,
            });
        }
        let k = &self.intrinsics;
        check_finite(MSG, "intrinsics", &[k.fx, k.fy, k.cx, k.cy])?;
        if k.fx <= 0.0 || k.fy <= 0.0 {
            return Err(ContractError::InvalidField {
                message: MSG,
                field: "intrinsics.fx/fy",
                value: format!("{}/{}", k.fx, k.fy),
                expected: "> 0".into(),
            });
        }
        let poses = [self.world_from_camera]
            .iter()
            .chain(&self.world_from_arm_base)
            .chain(&self.world_from_tcp)
            .all(Transform::is_finite);
        if !poses {
            return Err(ContractError::NotFinite { message: MSG, field: "poses" });
        }
        Ok(())
    }

    /// A header for `layout` with every offset filled in; poses and intrinsics are the
    /// caller's to set.
    pub fn for_layout(layout: FrameLayout, header: MessageHeader) -> Self {
        Self {
            header,
            capture_unix_ns: 0,
            width: layout.width,
            height: layout.height,
            pixel_format: PixelFormat::Rgb8 as u32,
            depth_source: DepthSource::Measured as u32,
            rgb_offset: layout.rgb_offset as u64,
            rgb_len: layout.rgb_len as u64,
            depth_offset: layout.depth_offset as u64,
            depth_len: layout.depth_len as u64,
            intrinsics: CameraIntrinsics::default(),
            world_from_camera: Transform::IDENTITY,
            world_from_arm_base: [Transform::IDENTITY; 2],
            world_from_tcp: [Transform::IDENTITY; 2],
            source: FixedString::empty(),
        }
    }
}

/// iceoryx2 initialises user headers of loaned samples with `Default`; an empty
/// 0x0 frame never validates, so an unfilled header cannot pass for a frame.
impl Default for FrameHeader {
    fn default() -> Self {
        Self::for_layout(FrameLayout::new(0, 0), MessageHeader::new(0, 0))
    }
}

/// A validated frame borrowed straight from shared memory.
pub struct FrameView<'a> {
    pub header: &'a FrameHeader,
    pub rgb: &'a [u8],
    pub depth: &'a [f32],
}

impl<'a> FrameView<'a> {
    pub fn new(header: &'a FrameHeader, payload: &'a [u8]) -> Result<Self, ContractError> {
        header.validate(payload.len())?;
        let layout = header.layout();
        let rgb = &payload[layout.rgb_offset..layout.rgb_offset + layout.rgb_len];
        let depth_bytes = &payload[layout.depth_offset..layout.depth_offset + layout.depth_len];
        let depth = bytemuck::try_cast_slice(depth_bytes).map_err(|e| {
            ContractError::InvalidField {
                message: "camera frame",
                field: "depth alignment",
                value: format!("{:p}", depth_bytes.as_ptr()),
                expected: format!("f32-aligned ({e})"),
            }
        })?;
        Ok(Self { header, rgb, depth })
    }
}

/// Splits a loaned payload into its RGB and depth parts for writing in place.
pub fn split_payload_mut<'a>(layout: &FrameLayout, payload: &'a mut [u8]) -> (&'a mut [u8], &'a mut [f32]) {
    let (head, tail) = payload.split_at_mut(layout.depth_offset);
    let rgb = &mut head[layout.rgb_offset..layout.rgb_offset + layout.rgb_len];
    // The payload is FRAME_PAYLOAD_ALIGNMENT-aligned by service construction and
    // depth_offset is a multiple of it, so this cast cannot fail for a loaned sample.
    let depth = bytemuck::cast_slice_mut(&mut tail[..layout.depth_len]);
    (rgb, depth)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn aligned_buffer(len: usize) -> Vec<f32> {
        vec![0.0f32; len.div_ceil(4)]
    }

    #[test]
    fn zed_2k_layout_is_aligned_and_sized() {
        let l = FrameLayout::new(2208, 1242);
        assert_eq!(l.rgb_len, 2208 * 1242 * 3);
        assert_eq!(l.depth_offset % FRAME_PAYLOAD_ALIGNMENT, 0);
        assert!(l.depth_offset >= l.rgb_len);
        assert_eq!(l.payload_len(), l.depth_offset + 2208 * 1242 * 4);
    }

    #[test]
    fn valid_frame_round_trips_through_view() {
        let layout = FrameLayout::new(5, 3);
        let mut storage = aligned_buffer(layout.payload_len());
        let payload: &mut [u8] = bytemuck::cast_slice_mut(&mut storage);
        let payload = &mut payload[..layout.payload_len()];
        {
            let (rgb, depth) = split_payload_mut(&layout, payload);
            rgb.fill(7);
            depth.fill(1.5);
        }
        let mut header = FrameHeader::for_layout(layout, MessageHeader::new(3, 10));
        header.intrinsics = CameraIntrinsics { fx: 100.0, fy: 100.0, cx: 2.0, cy: 1.0 };
        let view = FrameView::new(&header, payload).unwrap();
        assert!(view.rgb.iter().all(|&b| b == 7));
        assert_eq!(view.depth.len(), 15);
        assert!(view.depth.iter().all(|&d| d == 1.5));
    }

    #[test]
    fn rejects_wrong_version_sizes_and_nan() {
        let layout = FrameLayout::new(4, 4);
        let mut header = FrameHeader::for_layout(layout, MessageHeader::new(0, 0));
        header.intrinsics = CameraIntrinsics { fx: 1.0, fy: 1.0, cx: 2.0, cy: 2.0 };
        assert!(header.validate(layout.payload_len()).is_ok());

        let short = header.validate(layout.payload_len() - 1).unwrap_err();
        assert!(matches!(short, ContractError::SizeMismatch { .. }), "{short}");

        let mut lying = header;
        lying.depth_len += 4;
        assert!(matches!(
            lying.validate(usize::MAX).unwrap_err(),
            ContractError::InvalidField { field: "depth_len", .. }
        ));

        let mut old = header;
        old.header.contract_version = 0;
        assert!(matches!(
            old.validate(layout.payload_len()).unwrap_err(),
            ContractError::VersionMismatch { found: 0, .. }
        ));

        let mut nan = header;
        nan.world_from_tcp[1].column_major[12] = f64::NAN;
        assert!(matches!(
            nan.validate(layout.payload_len()).unwrap_err(),
            ContractError::NotFinite { .. }
        ));

        let mut huge = header;
        huge.width = 100_000;
        assert!(huge.validate(usize::MAX).is_err());
    }
}
