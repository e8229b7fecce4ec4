//! What the detector needs of one camera frame, whether it arrived on
//! `camera/frame` or was loaded from a sample directory by `cell detect`.

use cell_contract::transform_conversion::transform_to_isometry;
use cell_contract::{ArmId, CameraIntrinsics, DepthSource, FrameView};
use grasp_inference::CropRect;
use nalgebra::{Isometry3, Point3};

/// One RGB-D frame and the geometry it was taken with (world frame).
#[derive(Clone, Copy, Debug)]
pub struct CameraFrame<'a> {
    /// RGB8, row-major, `width * height * 3` bytes.
    pub rgb: &'a [u8],
    /// Metres along the camera axis, row-major, aligned to the RGB image.
    pub depth: &'a [f32],
    pub width: usize,
    pub height: usize,
    pub intrinsics: CameraIntrinsics,
    pub world_from_camera: Isometry3<f64>,
    pub left_base: Point3<f64>,
    pub right_base: Point3<f64>,
    /// The holding (left) gripper's TCP.
    pub left_tcp: Point3<f64>,
    /// False when the depth is a stated synthetic plane (a replayed sample without
    /// a depth map): candidates carry it on.
    pub depth_measured: bool,
}

impl<'a> CameraFrame<'a> {
    /// A frame received on `camera/frame` (already validated by [`FrameView::new`]).
    pub fn from_view(view: &FrameView<'a>) -> Self {
        let h = view.header;
        let position = |t: &cell_contract::Transform| Point3::from(transform_to_isometry(&t.column_major).translation.vector);
        CameraFrame {
            rgb: view.rgb,
            depth: view.depth,
            width: h.width as usize,
            height: h.height as usize,
            intrinsics: h.intrinsics,
            world_from_camera: transform_to_isometry(&h.world_from_camera.column_major),
            left_base: position(&h.world_from_arm_base[ArmId::Left.index()]),
            right_base: position(&h.world_from_arm_base[ArmId::Right.index()]),
            left_tcp: position(&h.world_from_tcp[ArmId::Left.index()]),
            depth_measured: DepthSource::from_raw(h.depth_source) == Some(DepthSource::Measured),
        }
    }

    /// The robot-aware crop (SPEC §2), the same rule as the training package's.
    pub fn crop(&self) -> CropRect {
        let k = icra_dataset::CameraIntrinsics {
            width: self.width as u32,
            height: self.height as u32,
            fx: self.intrinsics.fx,
            fy: self.intrinsics.fy,
            cx: self.intrinsics.cx,
            cy: self.intrinsics.cy,
        };
        let c = icra_dataset::robot_aware_crop(&k, &self.world_from_camera, &self.left_base, &self.right_base, &self.left_tcp);
        CropRect::new(c.x0 as usize, c.y0 as usize, c.x1 as usize, c.y1 as usize)
    }
}
