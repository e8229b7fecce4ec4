//! The [`FrameHeader`] as bytes for the socket transport. `FrameHeader` has tail
//! padding, so its bytes are not all initialised; encoding writes field by field into
//! zeroed storage, which leaves the padding zero and every byte defined.

use core::mem::{size_of, MaybeUninit};

use cell_contract::FrameHeader;

pub const HEADER_LEN: usize = size_of::<FrameHeader>();

pub fn encode_header(h: &FrameHeader) -> [u8; HEADER_LEN] {
    // Exhaustive destructuring: a field added to FrameHeader fails to compile here
    // instead of being sent as zeros.
    let FrameHeader {
        header,
        capture_unix_ns,
        width,
        height,
        pixel_format,
        depth_source,
        rgb_offset,
        rgb_len,
        depth_offset,
        depth_len,
        intrinsics,
        world_from_camera,
        world_from_arm_base,
        world_from_tcp,
        source,
    } = *h;
    let mut out = MaybeUninit::<FrameHeader>::zeroed();
    let p = out.as_mut_ptr();
    // SAFETY: `p` points to writable, aligned storage of a FrameHeader; each write goes
    // to one field's place (no reference to uninitialised data is created). The field
    // types (MessageHeader, CameraIntrinsics, Transform, FixedString, integers) have
    // no internal padding, so after the zeroing and these writes all HEADER_LEN bytes
    // are initialised and can be read as a byte array.
    unsafe {
        (&raw mut (*p).header).write(header);
        (&raw mut (*p).capture_unix_ns).write(capture_unix_ns);
        (&raw mut (*p).width).write(width);
        (&raw mut (*p).height).write(height);
        (&raw mut (*p).pixel_format).write(pixel_format);
        (&raw mut (*p).depth_source).write(depth_source);
        (&raw mut (*p).rgb_offset).write(rgb_offset);
        (&raw mut (*p).rgb_len).write(rgb_len);
        (&raw mut (*p).depth_offset).write(depth_offset);
        (&raw mut (*p).depth_len).write(depth_len);
        (&raw mut (*p).intrinsics).write(intrinsics);
        (&raw mut (*p).world_from_camera).write(world_from_camera);
        (&raw mut (*p).world_from_arm_base).write(world_from_arm_base);
        (&raw mut (*p).world_from_tcp).write(world_from_tcp);
        (&raw mut (*p).source).write(source);
        out.as_ptr().cast::<[u8; HEADER_LEN]>().read()
    }
}

/// Reads a header back. Any byte pattern is a valid `FrameHeader` (integers,
/// floats and byte arrays only; enums are stored as raw `u32`), so this is total;
/// whether the header makes sense is [`FrameHeader::validate`]'s job.
pub fn decode_header(bytes: &[u8; HEADER_LEN]) -> FrameHeader {
    // SAFETY: the array holds HEADER_LEN initialised bytes, read_unaligned does not
    // need alignment, and every bit pattern is a valid FrameHeader (see above).
    unsafe { bytes.as_ptr().cast::<FrameHeader>().read_unaligned() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame_content::frame_header;
    use cell_contract::FrameLayout;

    #[test]
    fn header_round_trips_and_padding_is_zero() {
        let layout = FrameLayout::new(640, 480);
        let h = frame_header(layout, 42);
        let bytes = encode_header(&h);
        assert_eq!(decode_header(&bytes), h);
        // The tail (after `source`, the last field) is padding and must be zero.
        let end = core::mem::offset_of!(FrameHeader, source) + size_of_val(&h.source);
        assert!(bytes[end..].iter().all(|&b| b == 0));
        assert!(decode_header(&bytes).validate(layout.payload_len()).is_ok());
    }
}
