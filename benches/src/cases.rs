//! The payload sizes measured: a joint command's (seven f64), three round sizes and
//! the real ZED2i 2K frame.

use anyhow::{bail, Result};
use cell_contract::FrameLayout;
use clap::ValueEnum;

/// Width of the synthetic layouts; the height is chosen to hit the target size.
pub const SYNTHETIC_WIDTH: u32 = 1024;

/// A synthetic layout may differ from its nominal size by at most this fraction.
pub const SIZE_TOLERANCE: f64 = 0.05;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SizeName {
    /// About a joint command: an 8 x 1 frame, 56 bytes of image and depth (seven f64).
    #[value(name = "command")]
    JointCommand,
    #[value(name = "1mb")]
    OneMb,
    #[value(name = "5mb")]
    FiveMb,
    #[value(name = "20mb")]
    TwentyMb,
    /// ZED2i 2K: 2208 x 1242 RGB8 + f32 depth.
    #[value(name = "zed2k")]
    Zed2k,
}

impl SizeName {
    pub const ALL: [SizeName; 5] = [
        SizeName::JointCommand,
        SizeName::OneMb,
        SizeName::FiveMb,
        SizeName::TwentyMb,
        SizeName::Zed2k,
    ];
}

/// One payload size to measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SizeCase {
    pub name: SizeName,
    pub label: &'static str,
    pub layout: FrameLayout,
}

impl SizeCase {
    pub fn new(name: SizeName) -> Result<Self> {
        let (label, layout) = match name {
            SizeName::JointCommand => ("joint command", FrameLayout::new(8, 1)),
            SizeName::OneMb => ("1 MB", layout_near(1_000_000, SYNTHETIC_WIDTH)?),
            SizeName::FiveMb => ("5 MB", layout_near(5_000_000, SYNTHETIC_WIDTH)?),
            SizeName::TwentyMb => ("20 MB", layout_near(20_000_000, SYNTHETIC_WIDTH)?),
            SizeName::Zed2k => ("ZED2i 2K", FrameLayout::new(2208, 1242)),
        };
        Ok(Self {
            name,
            label,
            layout,
        })
    }

    pub fn payload_bytes(&self) -> usize {
        self.layout.payload_len()
    }

    pub fn dimensions(&self) -> String {
        format!("{}x{}", self.layout.width, self.layout.height)
    }
}

/// The layout of `width` whose payload (RGB8 + f32 depth) is closest to
/// `target_bytes`; fails if no height gets within [`SIZE_TOLERANCE`].
pub fn layout_near(target_bytes: usize, width: u32) -> Result<FrameLayout> {
    let per_row = FrameLayout::new(width, 1).payload_len().max(1);
    let estimate = (target_bytes as f64 / per_row as f64).round().max(1.0) as u32;
    let best = (estimate.saturating_sub(2).max(1)..=estimate + 2)
        .map(|h| FrameLayout::new(width, h))
        .min_by_key(|l| l.payload_len().abs_diff(target_bytes))
        .expect("non-empty range");
    let error = best.payload_len().abs_diff(target_bytes) as f64 / target_bytes as f64;
    if error > SIZE_TOLERANCE {
        bail!(
            "no {width}-wide frame layout is within {:.0} % of {target_bytes} bytes (best {}x{} = {} bytes)",
            SIZE_TOLERANCE * 100.0,
            best.width,
            best.height,
            best.payload_len()
        );
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn synthetic_layouts_are_within_tolerance() {
        for (name, target) in [
            (SizeName::OneMb, 1_000_000),
            (SizeName::FiveMb, 5_000_000),
            (SizeName::TwentyMb, 20_000_000),
        ] {
            let case = SizeCase::new(name).unwrap();
            let err = case.payload_bytes().abs_diff(target) as f64 / target as f64;
            assert!(
                err <= SIZE_TOLERANCE,
                "{name:?}: {} bytes",
                case.payload_bytes()
            );
            assert_eq!(case.layout.width, SYNTHETIC_WIDTH);
        }
    }

    #[test]
    fn zed_case_is_the_real_camera_frame() {
        let case = SizeCase::new(SizeName::Zed2k).unwrap();
        assert_eq!(
            case.payload_bytes(),
            FrameLayout::new(2208, 1242).payload_len()
        );
        assert!((19_000_000..19_500_000).contains(&case.payload_bytes()));
    }

    #[test]
    fn the_command_case_is_command_sized() {
        let case = SizeCase::new(SizeName::JointCommand).unwrap();
        assert!(case.payload_bytes() < 256, "{} bytes", case.payload_bytes());
    }

    #[test]
    fn impossible_target_is_an_error() {
        assert!(layout_near(10, 8192).is_err());
    }
}
