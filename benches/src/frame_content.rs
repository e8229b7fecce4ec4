//! What the publisher writes into every frame and how the subscriber checks it: a
//! valid [`FrameHeader`] and a payload whose bytes depend on the sequence number, so a
//! stale, torn or mixed-up frame is detected.

use cell_contract::clock::monotonic_ns;
use cell_contract::{
    split_payload_mut, CameraIntrinsics, FrameHeader, FrameLayout, FrameView, MessageHeader,
};

/// A header that passes [`FrameHeader::validate`] for `layout`, stamped now
/// (the hand-off stamp is written again just before sending).
pub fn frame_header(layout: FrameLayout, sequence: u64) -> FrameHeader {
    let mut header = FrameHeader::for_layout(layout, MessageHeader::new(sequence, monotonic_ns()));
    header.intrinsics = CameraIntrinsics {
        fx: 1000.0,
        fy: 1000.0,
        cx: f64::from(layout.width) / 2.0,
        cy: f64::from(layout.height) / 2.0,
    };
    header
}

pub fn rgb_value(sequence: u64) -> u8 {
    (sequence as u8) ^ 0x5a
}

pub fn depth_value(sequence: u64) -> f32 {
    0.25 + (sequence % 4096) as f32
}

/// Writes every byte of `payload` (exactly `layout.payload_len()` long): RGB and
/// depth with the sequence's pattern, the alignment gap between them with zeros.
pub fn fill_payload(layout: &FrameLayout, payload: &mut [u8], sequence: u64) {
    debug_assert_eq!(payload.len(), layout.payload_len());
    payload[layout.rgb_offset + layout.rgb_len..layout.depth_offset].fill(0);
    let (rgb, depth) = split_payload_mut(layout, payload);
    rgb.fill(rgb_value(sequence));
    depth.fill(depth_value(sequence));
}

/// Checks the pattern of a validated frame: one value per 4 KiB page and the last
/// value of each block, so every page is looked at without reading 20 MB.
pub fn payload_matches(view: &FrameView<'_>) -> bool {
    let sequence = view.header.header.sequence;
    let (rgb, depth) = (rgb_value(sequence), depth_value(sequence));
    let rgb_ok = view.rgb.iter().step_by(4096).all(|&b| b == rgb)
        && view.rgb.last().is_none_or(|&b| b == rgb);
    let depth_ok = view.depth.iter().step_by(1024).all(|&d| d == depth)
        && view.depth.last().is_none_or(|&d| d == depth);
    rgb_ok && depth_ok
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aligned_buffer::AlignedBuffer;

    #[test]
    fn filled_frame_validates_and_matches_only_its_own_sequence() {
        let layout = FrameLayout::new(33, 7);
        let mut buffer = AlignedBuffer::new(layout.payload_len());
        fill_payload(&layout, buffer.as_mut_slice(), 9);
        let header = frame_header(layout, 9);
        let view = FrameView::new(&header, buffer.as_slice()).unwrap();
        assert!(payload_matches(&view));

        let other = frame_header(layout, 10);
        let view = FrameView::new(&other, buffer.as_slice()).unwrap();
        assert!(!payload_matches(&view));
    }
}
