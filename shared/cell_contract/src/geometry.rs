use iceoryx2::prelude::ZeroCopySend;

/// A rigid transform as a 4x4 homogeneous matrix, column-major (the FCI `O_T_EE`
/// convention), so it reads the same in Rust, C and NumPy (`reshape(4,4).T`).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct Transform {
    pub column_major: [f64; 16],
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        column_major: [
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ],
    };

    pub fn translation(&self) -> [f64; 3] {
        [self.column_major[12], self.column_major[13], self.column_major[14]]
    }

    pub fn is_finite(&self) -> bool {
        self.column_major.iter().all(|v| v.is_finite())
    }
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// Pinhole intrinsics of the left image in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
pub struct CameraIntrinsics {
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}
