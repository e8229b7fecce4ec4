use std::fmt;

/// One out-of-range setting: which field, the value given, and what it must be.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingViolation {
    /// Field path, e.g. `cloth_size_m[1]`, `pile_max_m[0]`.
    pub field: String,
    /// The value given, as written by `{}`.
    pub value: String,
    /// The allowed range or rule, e.g. `0.1..=1.5`.
    pub expected: String,
}

impl fmt::Display for SettingViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}, expected {}", self.field, self.value, self.expected)
    }
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// Every rule is checked, so one message lists all the bad values at once.
    #[error("scene settings: {}", join(.0))]
    Settings(Vec<SettingViolation>),
    #[error("scene camera: {0}")]
    Camera(SettingViolation),
    #[error("render: {buffer} buffer has {actual} elements, {expected} needed for {width} x {height}")]
    BufferSize {
        buffer: &'static str,
        actual: usize,
        expected: usize,
        width: usize,
        height: usize,
    },
}

fn join(v: &[SettingViolation]) -> String {
    v.iter().map(ToString::to_string).collect::<Vec<_>>().join("; ")
}
