use iceoryx2::prelude::ZeroCopySend;

/// A UTF-8 string of at most `N` bytes stored inline, so it can live in shared
/// memory. Longer input is cut at a character boundary rather than rejected:
/// these carry names and log details, never data a decision depends on.
#[derive(Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct FixedString<const N: usize> {
    len: u32,
    bytes: [u8; N],
}

impl<const N: usize> FixedString<N> {
    pub const fn empty() -> Self {
        Self { len: 0, bytes: [0; N] }
    }

    pub fn new(text: &str) -> Self {
        let mut end = text.len().min(N);
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        let mut bytes = [0; N];
        bytes[..end].copy_from_slice(&text.as_bytes()[..end]);
        Self { len: end as u32, bytes }
    }

    /// The stored text; a corrupted length or invalid UTF-8 (a rogue writer) yields
    /// the longest valid prefix instead of undefined behaviour.
    pub fn as_str(&self) -> &str {
        let len = (self.len as usize).min(N);
        match core::str::from_utf8(&self.bytes[..len]) {
            Ok(s) => s,
            Err(e) => core::str::from_utf8(&self.bytes[..e.valid_up_to()]).unwrap_or(""),
        }
    }
}

impl<const N: usize> Default for FixedString<N> {
    fn default() -> Self {
        Self::empty()
    }
}

impl<const N: usize> core::fmt::Debug for FixedString<N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{:?}", self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_truncates_on_char_boundary() {
        assert_eq!(FixedString::<8>::new("camera").as_str(), "camera");
        // "é" is two bytes: cutting at 8 would split it.
        assert_eq!(FixedString::<8>::new("abcdefgé").as_str(), "abcdefg");
    }

    #[test]
    fn corrupted_length_is_clamped() {
        let mut s = FixedString::<4>::new("abcd");
        s.len = 1000;
        assert_eq!(s.as_str(), "abcd");
        s.bytes[1] = 0xff;
        assert_eq!(s.as_str(), "a");
    }
}
