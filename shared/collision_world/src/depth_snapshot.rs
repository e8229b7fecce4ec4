//! A decimated copy of a frame's depth image: what the cloth obstacle needs,
//! without holding the shared-memory frame (or copying 11 MB of it).

use cell_contract::{CameraIntrinsics, FrameView};
use nalgebra::Isometry3;

use crate::DepthImage;

#[derive(Debug, Clone)]
pub struct DepthSnapshot {
    pub frame_sequence: u64,
    depth_m: Vec<f32>,
    width: usize,
    height: usize,
    /// Intrinsics of the decimated image.
    intrinsics: CameraIntrinsics,
    world_from_camera: Isometry3<f64>,
}

impl DepthSnapshot {
    /// Every `stride`-th pixel of every `stride`-th row of `frame`'s depth. Pixel
    /// (u, v) here is pixel (stride u, stride v) there, so fx, fy, cx, cy scale by
    /// 1 / stride.
    pub fn from_frame(frame: &FrameView<'_>, world_from_camera: Isometry3<f64>, stride: usize) -> Self {
        let stride = stride.max(1);
        let (w, h) = (frame.header.width as usize, frame.header.height as usize);
        let (width, height) = (w.div_ceil(stride), h.div_ceil(stride));
        let mut depth_m = Vec::with_capacity(width * height);
        for v in (0..h).step_by(stride) {
            let row = &frame.depth[v * w..(v + 1) * w];
            depth_m.extend(row.iter().step_by(stride).copied());
        }
        let k = frame.header.intrinsics;
        let s = stride as f64;
        Self {
            frame_sequence: frame.header.header.sequence,
            depth_m,
            width,
            height,
            intrinsics: CameraIntrinsics { fx: k.fx / s, fy: k.fy / s, cx: k.cx / s, cy: k.cy / s },
            world_from_camera,
        }
    }

    pub fn image(&self) -> DepthImage<'_> {
        DepthImage {
            depth_m: &self.depth_m,
            width: self.width,
            height: self.height,
            intrinsics: self.intrinsics,
            world_from_camera: self.world_from_camera,
        }
    }
}
