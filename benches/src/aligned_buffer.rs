//! A heap byte buffer aligned like an iceoryx2 frame payload, with every page
//! touched up front so the first message does not pay page faults.

use cell_contract::FRAME_PAYLOAD_ALIGNMENT;

#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C, align(64))]
struct Line([u8; FRAME_PAYLOAD_ALIGNMENT]);

pub struct AlignedBuffer {
    lines: Vec<Line>,
    len: usize,
}

impl AlignedBuffer {
    /// `len` bytes, 64-byte aligned, all written (prefaulted).
    pub fn new(len: usize) -> Self {
        let mut lines =
            vec![Line([0; FRAME_PAYLOAD_ALIGNMENT]); len.div_ceil(FRAME_PAYLOAD_ALIGNMENT)];
        // `vec![zeroed]` may come from calloc's untouched zero pages: write them.
        bytemuck::cast_slice_mut::<Line, u8>(&mut lines).fill(0xa5);
        Self { lines, len }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn as_slice(&self) -> &[u8] {
        &bytemuck::cast_slice::<Line, u8>(&self.lines)[..self.len]
    }

    pub fn as_mut_slice(&mut self) -> &mut [u8] {
        &mut bytemuck::cast_slice_mut::<Line, u8>(&mut self.lines)[..self.len]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn is_aligned_and_sized() {
        let mut b = AlignedBuffer::new(1000);
        assert_eq!(b.len(), 1000);
        assert_eq!(b.as_slice().as_ptr() as usize % FRAME_PAYLOAD_ALIGNMENT, 0);
        b.as_mut_slice()[999] = 1;
        assert_eq!(b.as_slice()[999], 1);
    }
}
