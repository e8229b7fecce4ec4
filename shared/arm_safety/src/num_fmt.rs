//! Compact number formatting for error messages, without allocating.
//!
//! `{}` on an f64 prints every digit of values like `2.6199999999999997` and `{:.4}`
//! pads `2.9` to `2.9000`; log lines read better with at most four decimals and no
//! trailing zeros. Formatting goes through a stack buffer so a `Display` impl that
//! uses it stays allocation-free (the caller's sink may allocate; we do not).

use core::fmt;

/// Displays an f64 rounded to four decimals with trailing zeros trimmed; very small or
/// very large magnitudes use scientific notation so they do not print as `0`.
#[derive(Clone, Copy)]
pub(crate) struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if !v.is_finite() || v == 0.0 {
            return write!(f, "{v}");
        }
        let magnitude = v.abs();
        if !(1e-3..1e9).contains(&magnitude) {
            return write!(f, "{v:.3e}");
        }
        let mut buf = StackBuf { bytes: [0; 40], len: 0 };
        // 1e9 with four decimals is 14 characters: always fits, so this cannot fail.
        if fmt::write(&mut buf, format_args!("{v:.4}")).is_err() {
            return write!(f, "{v}");
        }
        let mut text = buf.as_str();
        if text.contains('.') {
            text = text.trim_end_matches('0').trim_end_matches('.');
        }
        // "-0" after rounding a tiny negative would be confusing; the magnitude guard
        // above keeps it from happening, but stay defensive.
        f.write_str(if text == "-0" { "0" } else { text })
    }
}

struct StackBuf {
    bytes: [u8; 40],
    len: usize,
}

impl StackBuf {
    fn as_str(&self) -> &str {
        // Only `write_str` fills the buffer, with whole UTF-8 strings.
        core::str::from_utf8(self.bytes.get(..self.len).unwrap_or(&[])).unwrap_or("")
    }
}

impl fmt::Write for StackBuf {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len.checked_add(s.len()).ok_or(fmt::Error)?;
        let dest = self.bytes.get_mut(self.len..end).ok_or(fmt::Error)?;
        dest.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::Num;

    #[test]
    fn trims_and_rounds() {
        assert_eq!(Num(2.9).to_string(), "2.9");
        assert_eq!(Num(2.6199999999999997).to_string(), "2.62");
        assert_eq!(Num(-0.2).to_string(), "-0.2");
        assert_eq!(Num(3.0).to_string(), "3");
        assert_eq!(Num(0.0).to_string(), "0");
        assert_eq!(Num(2.1e-4).to_string(), "2.100e-4");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
        assert_eq!(Num(f64::NEG_INFINITY).to_string(), "-inf");
        assert_eq!(Num(1e300).to_string(), "1.000e300");
    }
}
