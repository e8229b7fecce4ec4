//! `camera.source = "sim"`: the simulated cell's camera. It follows both arms'
//! states (TCP, gripper closed) so the simulated cloth ([`sim_scene::ClothScene`])
//! lies on the table, is picked and regrasped as the arms do it, and renders the
//! scene into the loaned frame (steps i-ii). Once the cloth hangs from the left
//! gripper alone the process publishes the replayed samples instead: the ICRA 2024
//! samples show a real cloth held there, which is what the grasp model is for.

use cell_config::CellConfig;
use cell_contract::transform_conversion::{isometry_to_transform, transform_to_isometry};
use cell_contract::{split_payload_mut, ArmId, ArmState, CameraIntrinsics, DepthSource, FixedString, FrameHeader, FrameLayout};
use cell_ipc::{ArmStateSubscriber, CellNode};
use nalgebra::{Isometry3, Point3};
use sim_scene::{scene_camera, scene_settings, ClothHold, ClothScene, Gripper, SceneCamera};

pub struct SimSource {
    scene: ClothScene,
    camera: SceneCamera,
    layout: FrameLayout,
    states: [ArmStateSubscriber; 2],
    world_from_base: [Isometry3<f64>; 2],
    /// Each arm's newest TCP in the world and gripper flag (before the first
    /// state: the TCP at `q_start`, open).
    world_from_tcp: [Isometry3<f64>; 2],
    grippers: [Gripper; 2],
}

impl SimSource {
    pub fn open(node: &CellNode, config: &CellConfig) -> anyhow::Result<Self> {
        let scene = ClothScene::new(scene_settings(config).map_err(anyhow::Error::msg)?, config.sim.seed).map_err(|e| anyhow::anyhow!("[sim.scene]: {e}"))?;
        let layout = FrameLayout::new(config.camera.width, config.camera.height);
        let camera = scene_camera(config);
        camera.validate().map_err(|e| anyhow::anyhow!("[camera] for the simulated camera: {e}"))?;
        let world_from_base = [config.arms.left.base.to_isometry(), config.arms.right.base.to_isometry()];
        let start = [config.arms.left.q_start, config.arms.right.q_start];
        let world_from_tcp = [0, 1].map(|k| world_from_base[k] * fr3_model::tcp_pose(&start[k]));
        let grippers = world_from_tcp.map(|t| Gripper {
            tcp_world: Point3::from(t.translation.vector),
            closed: false,
        });
        let states = [node.arm_state_subscriber(ArmId::Left)?, node.arm_state_subscriber(ArmId::Right)?];
        Ok(Self {
            scene,
            camera,
            layout,
            states,
            world_from_base,
            world_from_tcp,
            grippers,
        })
    }

    /// Takes the arms' newest states and moves the cloth with them; true while the
    /// frame is the rendered scene, false once the replay takes over.
    pub fn update(&mut self) -> bool {
        for (k, sub) in self.states.iter().enumerate() {
            let mut newest: Option<ArmState> = None;
            loop {
                match sub.receive() {
                    Ok(Some(sample)) => {
                        if sample.payload().validate().is_ok() {
                            newest = Some(*sample.payload());
                        }
                    }
                    Ok(None) => break,
                    Err(e) => {
                        tracing::warn!(error = ?e, "simulated camera: receiving an arm state failed");
                        break;
                    }
                }
            }
            if let Some(s) = newest {
                self.world_from_tcp[k] = self.world_from_base[k] * transform_to_isometry(&s.base_from_tcp.column_major);
                self.grippers[k] = Gripper {
                    tcp_world: Point3::from(self.world_from_tcp[k].translation.vector),
                    closed: s.gripper_grasped != 0,
                };
            }
        }
        let before = self.scene.hold();
        self.scene.update(self.grippers);
        let hold = self.scene.hold();
        if hold != before {
            tracing::info!(from = hold_name(before), to = hold_name(hold), "simulated cloth");
        }
        hold != ClothHold::Left
    }

    /// Writes the rendered scene into a loaned frame.
    pub fn write_into(&self, header: &mut FrameHeader, payload: &mut [u8]) {
        let message_header = header.header;
        *header = FrameHeader::for_layout(self.layout, message_header);
        header.depth_source = DepthSource::Measured as u32;
        let c = &self.camera;
        header.intrinsics = CameraIntrinsics {
            fx: c.fx,
            fy: c.fy,
            cx: c.cx,
            cy: c.cy,
        };
        header.world_from_camera = isometry_to_transform(&c.world_from_camera);
        header.world_from_arm_base = self.world_from_base.map(|b| isometry_to_transform(&b));
        header.world_from_tcp = self.world_from_tcp.map(|t| isometry_to_transform(&t));
        header.source = FixedString::new(&format!("sim_scene:{}", hold_name(self.scene.hold())));
        payload[self.layout.rgb_len..self.layout.depth_offset].fill(0);
        let (rgb, depth) = split_payload_mut(&self.layout, payload);
        if let Err(e) = self.scene.render(c, rgb, depth) {
            // The buffers come from the layout the camera was opened with: not reached.
            tracing::error!("simulated camera: {e}");
        }
    }
}

fn hold_name(hold: ClothHold) -> &'static str {
    match hold {
        ClothHold::OnTable => "on_table",
        ClothHold::Left => "held_left",
        ClothHold::Right => "held_right",
        ClothHold::Both => "held_both",
    }
}
