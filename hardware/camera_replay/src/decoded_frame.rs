use cell_contract::{
    split_payload_mut, CameraIntrinsics, DepthSource, FixedString, FrameHeader, FrameLayout, Transform,
};
use icra_dataset::{load_depth, load_left_image, ImageSource, Sample};

/// One sample decoded and ready to be copied into a loaned frame.
pub struct DecodedFrame {
    pub sample_name: String,
    pub layout: FrameLayout,
    pub rgb: Vec<u8>,
    pub depth: Vec<f32>,
    pub depth_source: DepthSource,
    pub image_source: ImageSource,
    pub intrinsics: CameraIntrinsics,
    pub world_from_camera: Transform,
    pub world_from_arm_base: [Transform; 2],
    pub world_from_tcp: [Transform; 2],
}

impl DecodedFrame {
    /// Decodes a sample's left image and depth. The image must have the camera's
    /// configured size: frame buffers are preallocated for it.
    pub fn decode(sample: &Sample, expected: FrameLayout, fallback_depth_m: f64) -> Result<Self, String> {
        let (image, image_source) = load_left_image(sample).map_err(|e| e.to_string())?;
        if (image.width, image.height) != (expected.width, expected.height) {
            return Err(format!(
                "{}: image is {}x{}, the camera is configured for {}x{} (camera.width/height)",
                sample.dir.display(),
                image.width,
                image.height,
                expected.width,
                expected.height
            ));
        }
        let (depth, depth_source) = load_depth(sample, fallback_depth_m).map_err(|e| e.to_string())?;
        let obs = &sample.observation_start;
        let k = &obs.intrinsics;
        let transform = |p: &icra_dataset::Pose| Transform { column_major: p.to_matrix_column_major() };
        Ok(Self {
            sample_name: sample.name.clone(),
            layout: expected,
            rgb: image.data,
            depth,
            depth_source: match depth_source {
                icra_dataset::DepthSource::DepthMapTiff => DepthSource::Measured,
                icra_dataset::DepthSource::SyntheticPlaneThroughGrasp { .. } => DepthSource::SyntheticPlaneThroughGrasp,
                icra_dataset::DepthSource::SyntheticPlaneFixed { .. } => DepthSource::SyntheticPlaneFixed,
            },
            image_source,
            intrinsics: CameraIntrinsics { fx: k.fx, fy: k.fy, cx: k.cx, cy: k.cy },
            world_from_camera: transform(&obs.camera_pose_in_world),
            world_from_arm_base: [transform(&obs.arm_left_pose_in_world), transform(&obs.arm_right_pose_in_world)],
            world_from_tcp: [transform(&obs.arm_left_tcp_pose_in_world), transform(&obs.arm_right_tcp_pose_in_world)],
        })
    }

    pub fn bytes(&self) -> usize {
        self.rgb.len() + self.depth.len() * 4
    }

    /// Writes this frame into a loaned payload and fills `header` (sequence and
    /// stamps are the caller's: they belong to the publication, not the sample).
    pub fn write_into(&self, header: &mut FrameHeader, payload: &mut [u8]) {
        let message_header = header.header;
        *header = FrameHeader::for_layout(self.layout, message_header);
        header.depth_source = self.depth_source as u32;
        header.intrinsics = self.intrinsics;
        header.world_from_camera = self.world_from_camera;
        header.world_from_arm_base = self.world_from_arm_base;
        header.world_from_tcp = self.world_from_tcp;
        header.source = FixedString::new(&self.sample_name);
        // Padding between RGB and depth is zeroed so no stale bytes leave the process.
        payload[self.layout.rgb_len..self.layout.depth_offset].fill(0);
        let (rgb, depth) = split_payload_mut(&self.layout, payload);
        rgb.copy_from_slice(&self.rgb);
        depth.copy_from_slice(&self.depth);
    }
}
