//! The model contract of SPEC §2 as this crate checks it: channel layouts of the dense
//! network and of LocNet, and the peak rule's constants.

/// Output channels of the 6-DoF dense model, in order (`cedirnet.model.CHANNELS`).
pub const DENSE_6DOF_CHANNELS: [&str; 10] =
    ["C_sin", "C_cos", "R", "S", "Dx_sin", "Dx_cos", "Dy_sin", "Dy_cos", "Dz_sin", "Dz_cos"];
/// Output channels of the 3-DoF dense model (yaw only).
pub const DENSE_3DOF_CHANNELS: [&str; 6] = ["C_sin", "C_cos", "R", "S", "Dz_sin", "Dz_cos"];
/// Input channels of the RGB dense model.
pub const RGB_CHANNELS: [&str; 3] = ["R", "G", "B"];
/// Input channels of the RGB-D dense model (D: the depth encoding of SPEC §2).
pub const RGBD_CHANNELS: [&str; 4] = ["R", "G", "B", "D"];
/// LocNet's input channels, in order. The dense output lists C_sin first: LocNet's
/// input is the swapped pair.
pub const LOCNET_INPUT_CHANNELS: [&str; 2] = ["C_cos", "C_sin"];

/// Dense output channel of the direction field's sine (dx / r) and cosine (dy / r).
pub const C_SIN: usize = 0;
pub const C_COS: usize = 1;

/// Peak rule of SPEC §2 (and `cedirnet.peaks`): the defaults a LocNet card may restate.
pub const PEAK_THRESHOLD: f32 = 0.01;
pub const SMOOTH_KERNEL: usize = 7;
pub const SMOOTH_SIGMA: f64 = 1.0;
pub const MAX_POOL: usize = 11;
pub const BORDER_PX: usize = 5;

/// The cell publishes at most this many candidates per frame.
pub const MAX_CANDIDATES: usize = 64;

/// Which angles the dense model predicts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// Roll, pitch and yaw of the grasp relative to the camera frame.
    SixDof,
    /// Yaw only (rotation about the camera axis); roll and pitch are not predicted.
    ThreeDof,
}

impl Variant {
    pub fn parse(name: &str) -> Option<Variant> {
        match name {
            "6dof" => Some(Variant::SixDof),
            "3dof" => Some(Variant::ThreeDof),
            _ => None,
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Variant::SixDof => "6dof",
            Variant::ThreeDof => "3dof",
        }
    }

    pub fn channels(&self) -> &'static [&'static str] {
        match self {
            Variant::SixDof => &DENSE_6DOF_CHANNELS,
            Variant::ThreeDof => &DENSE_3DOF_CHANNELS,
        }
    }

    /// `(euler index, sin channel, cos channel)` of each predicted axis; euler index
    /// 0 roll (x), 1 pitch (y), 2 yaw (z).
    pub fn axes(&self) -> &'static [(usize, usize, usize)] {
        match self {
            Variant::SixDof => &[(0, 4, 5), (1, 6, 7), (2, 8, 9)],
            Variant::ThreeDof => &[(2, 4, 5)],
        }
    }
}
