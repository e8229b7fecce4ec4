use std::io::Cursor;
use std::path::{Path, PathBuf};

use image::{DynamicImage, ImageDecoder, ImageFormat, ImageReader};

use crate::error::DatasetError;
use crate::layout;
use crate::sample::Sample;

/// 8-bit RGB, row-major, tightly packed: `data.len() == width * height * 3`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

/// Which file a left image came from. The JPEG fallback has the annotation
/// overlay burnt in, so consumers that care (training, evaluation) can tell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageSource {
    ImageLeftPng,
    FrontalGraspJpgWithOverlay,
}

impl ImageSource {
    /// The file this source names inside `sample`.
    pub fn path_in(self, sample: &Sample) -> PathBuf {
        match self {
            ImageSource::ImageLeftPng => sample.observation_start.dir.join(layout::IMAGE_LEFT),
            ImageSource::FrontalGraspJpgWithOverlay => {
                sample.dir.join(layout::GRASP).join(layout::FRONTAL_GRASP_JPG)
            }
        }
    }
}

/// A resolution an image must have, with the file it comes from so the error
/// can point at both.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ExpectedSize<'a> {
    pub width: u32,
    pub height: u32,
    pub from: &'a Path,
}

impl<'a> ExpectedSize<'a> {
    /// Fails when `expected` is set and the decoded `width x height` differs.
    pub(crate) fn check(expected: Option<Self>, path: &Path, width: u32, height: u32) -> Result<(), DatasetError> {
        match expected {
            Some(want) if (width, height) != (want.width, want.height) => Err(DatasetError::ImageSize {
                path: path.to_path_buf(),
                got_width: width,
                got_height: height,
                expected_width: want.width,
                expected_height: want.height,
                intrinsics_path: want.from.to_path_buf(),
            }),
            _ => Ok(()),
        }
    }

    pub(crate) fn of_sample(sample: &'a Sample, intrinsics_path: &'a Path) -> Self {
        ExpectedSize {
            width: sample.observation_start.intrinsics.width,
            height: sample.observation_start.intrinsics.height,
            from: intrinsics_path,
        }
    }
}

/// The left camera image: `observation_start/image_left.png` when present,
/// else `grasp/frontal_image_grasp.jpg` (same view, with the annotation
/// overlay). Either must have the resolution of the sample's intrinsics.
pub fn load_left_image(sample: &Sample) -> Result<(RgbImage, ImageSource), DatasetError> {
    let source = left_image_source(sample).ok_or_else(|| DatasetError::MissingFile {
        path: ImageSource::ImageLeftPng.path_in(sample),
        what: format!(
            "expected a left image here or at {}",
            ImageSource::FrontalGraspJpgWithOverlay.path_in(sample).display()
        ),
    })?;
    let path = source.path_in(sample);
    let intrinsics_path = sample.observation_start.intrinsics_path();
    let expected = ExpectedSize::of_sample(sample, &intrinsics_path);
    let image = decode_image_file(&path, Some(expected))?;
    Ok((into_rgb(image), source))
}

/// Which left image `load_left_image` would use, without decoding anything.
pub fn left_image_source(sample: &Sample) -> Option<ImageSource> {
    [ImageSource::ImageLeftPng, ImageSource::FrontalGraspJpgWithOverlay]
        .into_iter()
        .find(|s| s.path_in(sample).is_file())
}

/// Decodes any PNG / JPEG / TIFF file to RGB8, with no size constraint.
pub fn load_rgb_image(path: &Path) -> Result<RgbImage, DatasetError> {
    decode_image_file(path, None).map(into_rgb)
}

fn into_rgb(image: DynamicImage) -> RgbImage {
    // A no-op move for the dataset's 8-bit RGB files; converts anything else.
    let rgb = image.into_rgb8();
    RgbImage {
        width: rgb.width(),
        height: rgb.height(),
        data: rgb.into_raw(),
    }
}

/// Fully decodes `path` in its native pixel format, checking the header's
/// size against `expected` before paying for the pixel data.
pub(crate) fn decode_image_file(
    path: &Path,
    expected: Option<ExpectedSize<'_>>,
) -> Result<DynamicImage, DatasetError> {
    // Reading the whole file first is faster than `ImageReader::open`'s
    // buffered reads and lets the JPEG end-marker check see the tail.
    let bytes = std::fs::read(path).map_err(|e| DatasetError::io(path, e))?;
    let reader = ImageReader::new(Cursor::new(bytes.as_slice()))
        .with_guessed_format()
        .map_err(|e| DatasetError::io(path, e))?;
    let Some(format) = reader.format() else {
        return Err(DatasetError::Decode {
            path: path.to_path_buf(),
            format: "image".to_owned(),
            message: "not a PNG, JPEG or TIFF file (unrecognised signature)".to_owned(),
        });
    };
    let format_name = format_name(format);
    let decode_err = |e: image::ImageError| DatasetError::Decode {
        path: path.to_path_buf(),
        format: format_name.to_owned(),
        message: e.to_string(),
    };
    if format == ImageFormat::Jpeg && !jpeg_has_end_marker(&bytes) {
        // The JPEG decoder pads a cut-off scan with grey instead of failing,
        // which would silently feed half an image to the model.
        return Err(DatasetError::Decode {
            path: path.to_path_buf(),
            format: format_name.to_owned(),
            message: format!(
                "file ends without the JPEG end-of-image marker (truncated? {} bytes)",
                bytes.len()
            ),
        });
    }
    let decoder = reader.into_decoder().map_err(decode_err)?;
    let (width, height) = decoder.dimensions();
    ExpectedSize::check(expected, path, width, height)?;
    DynamicImage::from_decoder(decoder).map_err(decode_err)
}

fn format_name(format: ImageFormat) -> &'static str {
    match format {
        ImageFormat::Png => "PNG",
        ImageFormat::Jpeg => "JPEG",
        ImageFormat::Tiff => "TIFF",
        _ => "image",
    }
}

fn jpeg_has_end_marker(bytes: &[u8]) -> bool {
    // Some writers pad after EOI; zero bytes past the marker are harmless.
    let end = bytes.iter().rposition(|&b| b != 0).map_or(0, |i| i + 1);
    end >= 2 && bytes[end - 2..end] == [0xFF, 0xD9]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jpeg_end_marker() {
        assert!(jpeg_has_end_marker(&[0xFF, 0xD8, 1, 2, 0xFF, 0xD9]));
        assert!(jpeg_has_end_marker(&[0xFF, 0xD8, 0xFF, 0xD9, 0, 0]));
        assert!(!jpeg_has_end_marker(&[0xFF, 0xD8, 1, 2]));
        assert!(!jpeg_has_end_marker(&[]));
    }
}
