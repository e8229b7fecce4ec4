use std::io::Cursor;
use std::path::Path;

use tiff::decoder::{Decoder, DecodingResult};
use tiff::ColorType;

use crate::error::DatasetError;
use crate::image_load::ExpectedSize;
use crate::layout;
use crate::sample::Sample;

/// Where a depth map came from. The synthetic variants exist because the
/// shipped samples lack `depth_map.tiff` (> 4 MB); they are only good enough
/// to exercise the pipeline, never for grasp accuracy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DepthSource {
    DepthMapTiff,
    /// Every pixel at the camera-frame Z of the annotated grasp's surface point.
    SyntheticPlaneThroughGrasp { depth_m: f64 },
    /// No annotation to anchor on: every pixel at the caller's fallback depth.
    SyntheticPlaneFixed { depth_m: f64 },
}

/// Depth in metres along the camera Z axis, one `f32` per left-image pixel,
/// row-major; `NaN` marks pixels without a measurement.
///
/// Uses `observation_start/depth_map.tiff` when present. Otherwise a
/// fronto-parallel plane (constant Z), through the grasp surface point
/// (grasp position − grasp_depth · grasp Z) if the sample is annotated, else
/// at `fallback_depth_m`.
pub fn load_depth(sample: &Sample, fallback_depth_m: f64) -> Result<(Vec<f32>, DepthSource), DatasetError> {
    let intrinsics = &sample.observation_start.intrinsics;
    let tiff_path = sample.observation_start.dir.join(layout::DEPTH_MAP);
    if tiff_path.is_file() {
        let intrinsics_path = sample.observation_start.intrinsics_path();
        let expected = ExpectedSize::of_sample(sample, &intrinsics_path);
        let depth = decode_depth_tiff(&tiff_path, Some(expected))?;
        return Ok((depth.values, DepthSource::DepthMapTiff));
    }
    let pixels = intrinsics.width as usize * intrinsics.height as usize;
    let (depth_m, source) = match sample.grasp_surface_point_camera() {
        Some(p) => {
            if !(p.z.is_finite() && p.z > 0.0) {
                return Err(DatasetError::Geometry {
                    path: sample.dir.join(layout::GRASP).join(layout::GRASP_POSE),
                    message: format!(
                        "the grasp surface point is not in front of the camera \
                         (camera-frame z = {} m), so no depth plane can pass through it",
                        p.z
                    ),
                });
            }
            (p.z, DepthSource::SyntheticPlaneThroughGrasp { depth_m: p.z })
        }
        None => {
            if !(fallback_depth_m.is_finite() && fallback_depth_m > 0.0) {
                return Err(DatasetError::InvalidArgument {
                    name: "fallback_depth_m".to_owned(),
                    expected: "a finite depth > 0 in metres".to_owned(),
                    got: fallback_depth_m.to_string(),
                });
            }
            (fallback_depth_m, DepthSource::SyntheticPlaneFixed { depth_m: fallback_depth_m })
        }
    };
    tracing::debug!(sample = %sample.name, ?source, "no depth_map.tiff, using a synthetic plane");
    Ok((vec![depth_m as f32; pixels], source))
}

/// A decoded single-channel float depth map.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthMap {
    pub width: u32,
    pub height: u32,
    pub values: Vec<f32>,
}

/// Reads a float32 (or float64) single-channel TIFF in metres, turning
/// NaN, ±inf and values <= 0 (the ZED's "no measurement" codes) into NaN.
pub fn read_depth_tiff(path: &Path) -> Result<DepthMap, DatasetError> {
    decode_float_tiff(path, None, "depth TIFF")
}

fn decode_depth_tiff(path: &Path, expected: Option<ExpectedSize<'_>>) -> Result<DepthMap, DatasetError> {
    decode_float_tiff(path, expected, "depth TIFF")
}

/// Shared by depth and confidence maps, which the ZED writes alike;
/// `label` names the kind in error messages.
pub(crate) fn decode_float_tiff(
    path: &Path,
    expected: Option<ExpectedSize<'_>>,
    label: &str,
) -> Result<DepthMap, DatasetError> {
    let bytes = std::fs::read(path).map_err(|e| DatasetError::io(path, e))?;
    let err = |message: String| DatasetError::Decode {
        path: path.to_path_buf(),
        format: label.to_owned(),
        message,
    };
    let mut decoder = Decoder::new(Cursor::new(bytes.as_slice())).map_err(|e| err(e.to_string()))?;
    let (width, height) = decoder.dimensions().map_err(|e| err(e.to_string()))?;
    let color = decoder.colortype().map_err(|e| err(e.to_string()))?;
    if !matches!(color, ColorType::Gray(32) | ColorType::Gray(64)) {
        return Err(err(format!(
            "expected a single-channel 32-bit float image, got colour type {color:?}"
        )));
    }
    ExpectedSize::check(expected, path, width, height)?;
    let raw = decoder.read_image().map_err(|e| err(e.to_string()))?;
    let mut values: Vec<f32> = match raw {
        DecodingResult::F32(v) => v,
        DecodingResult::F64(v) => v.into_iter().map(|x| x as f32).collect(),
        _ => {
            return Err(err(
                "expected 32-bit float samples, got integer samples".to_owned(),
            ))
        }
    };
    let pixels = width as usize * height as usize;
    if values.len() != pixels {
        return Err(err(format!(
            "expected {pixels} samples for {width}x{height}, got {}",
            values.len()
        )));
    }
    for v in &mut values {
        if !(v.is_finite() && *v > 0.0) {
            *v = f32::NAN;
        }
    }
    Ok(DepthMap { width, height, values })
}
