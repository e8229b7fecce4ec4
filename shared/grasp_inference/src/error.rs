use std::path::{Path, PathBuf};

/// Everything that can go wrong while loading or running the grasp model.
///
/// Messages start with the file they are about and name the field, the value found
/// and what was expected, so that a line in the inference process's log can be acted
/// on without reading this crate.
#[derive(Debug, thiserror::Error)]
pub enum InferenceError {
    #[error(
        "ONNX Runtime library not found (looked at: {searched}); run `training/run env-path` once \
         to create the Python environment (it installs the onnxruntime wheel, which ships \
         libonnxruntime.so), or set ORT_DYLIB_PATH to a libonnxruntime.so.1.* (1.31 or newer)"
    )]
    LibraryNotFound { searched: String },

    #[error(
        "{}: ONNX Runtime library does not exist (given by {origin}); fix the path, or unset it \
         and run `training/run env-path` once to create the Python environment that ships it",
        path.display()
    )]
    LibraryMissing { path: PathBuf, origin: String },

    #[error("{}: cannot load ONNX Runtime: {message}", path.display())]
    LibraryLoad { path: PathBuf, message: String },

    #[error(
        "ONNX Runtime is already loaded from {} in this process; it cannot be switched to {}",
        loaded.display(),
        requested.display()
    )]
    LibraryConflict { loaded: PathBuf, requested: PathBuf },

    #[error("{}: file is missing ({what})", path.display())]
    MissingFile { path: PathBuf, what: String },

    #[error("{}: cannot read: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    #[error("{}: not valid JSON: {message}", path.display())]
    Json { path: PathBuf, message: String },

    #[error("{}: field `{field}` is missing (expected {expected})", path.display())]
    MissingField { path: PathBuf, field: String, expected: String },

    #[error("{}: field `{field}`: expected {expected}, found {found}", path.display())]
    InvalidField { path: PathBuf, field: String, expected: String, found: String },

    /// The ONNX model itself differs from what its card says.
    #[error("{0}")]
    CardMismatch(Box<CardMismatch>),

    #[error("{}: not a loadable ONNX model: {message}", path.display())]
    CorruptModel { path: PathBuf, message: String },

    #[error("execution provider {provider}: {message}")]
    ExecutionProvider { provider: String, message: String },

    #[error("ONNX Runtime: {message}")]
    Runtime { message: String },

    #[error("{}: inference failed: {message}", model.display())]
    Run { model: PathBuf, message: String },

    #[error("argument `{name}`: expected {expected}, got {got}")]
    InvalidArgument { name: String, expected: String, got: String },

    /// A whole output field is NaN: the model is broken, not one candidate.
    #[error("{}: output `{field}` is NaN everywhere ({pixels} pixels)", model.display())]
    AllNan { model: PathBuf, field: String, pixels: usize },
}

/// What [`InferenceError::CardMismatch`] is about (boxed: the error stays small).
#[derive(Debug)]
pub struct CardMismatch {
    pub model: PathBuf,
    pub card: PathBuf,
    /// What differs, in words (`output name`).
    pub what: String,
    /// The card's field (`outputs[0].name`).
    pub field: String,
    /// The model's value.
    pub found: String,
    /// The card's value.
    pub expected: String,
}

impl std::fmt::Display for CardMismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: the model's {} is {}, but its card {} says {} (field `{}`)",
            self.model.display(),
            self.what,
            self.found,
            self.card.display(),
            self.expected,
            self.field
        )
    }
}

impl InferenceError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        if source.kind() == std::io::ErrorKind::NotFound {
            return InferenceError::MissingFile { path: path.to_path_buf(), what: source.to_string() };
        }
        InferenceError::Io { path: path.to_path_buf(), source }
    }

    pub(crate) fn invalid(path: &Path, field: &str, expected: impl Into<String>, found: impl Into<String>) -> Self {
        InferenceError::InvalidField {
            path: path.to_path_buf(),
            field: field.to_string(),
            expected: expected.into(),
            found: found.into(),
        }
    }

    pub fn argument(name: &str, expected: impl Into<String>, got: impl Into<String>) -> Self {
        InferenceError::InvalidArgument { name: name.to_string(), expected: expected.into(), got: got.into() }
    }
}
