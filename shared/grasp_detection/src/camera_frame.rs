//! What the detector needs of one camera frame, whether it arrived on
//! `camera/frame` or was loaded from a sample directory by `cell detect`.

use cell_contract::transform_conversion::transform_to_isometry;
use cell_contract::{ArmId, CameraIntrinsics, DepthSource, FrameView, Transform};
use grasp_inference::CropRect;
use nalgebra::{Isometry3, Point3};

/// Where a frame was taken from, as the frame header carries it: the camera's
/// intrinsics and pose, the arm bases and TCPs (indexed by `ArmId`), world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameGeometry {
    pub intrinsics: CameraIntrinsics,
    pub world_from_camera: Transform,
    pub world_from_arm_base: [Transform; 2],
    pub world_from_tcp: [Transform; 2],
}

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
        let geometry = FrameGeometry {
            intrinsics: h.intrinsics,
            world_from_camera: h.world_from_camera,
            world_from_arm_base: h.world_from_arm_base,
            world_from_tcp: h.world_from_tcp,
        };
        let measured = DepthSource::from_raw(h.depth_source) == Some(DepthSource::Measured);
        CameraFrame::from_parts(view.rgb, view.depth, h.width as usize, h.height as usize, &geometry, measured)
    }

    /// A frame from its images and the geometry in the contract's form (a frame
    /// header's, or a replayed sample's).
    pub fn from_parts(rgb: &'a [u8], depth: &'a [f32], width: usize, height: usize, g: &FrameGeometry, depth_measured: bool) -> Self {
        let position = |t: &Transform| Point3::from(transform_to_isometry(&t.column_major).translation.vector);
        CameraFrame {
            rgb,
            depth,
            width,
            height,
            intrinsics: g.intrinsics,
            world_from_camera: transform_to_isometry(&g.world_from_camera.column_major),
            left_base: position(&g.world_from_arm_base[ArmId::Left.index()]),
            right_base: position(&g.world_from_arm_base[ArmId::Right.index()]),
            left_tcp: position(&g.world_from_tcp[ArmId::Left.index()]),
            depth_measured,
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
