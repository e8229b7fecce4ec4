use std::path::{Path, PathBuf};

/// Everything that can go wrong while reading a sample.
///
/// Every variant starts its message with the offending path, so that a line in a
/// log or in `cell dataset check` output can be acted on without context.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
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
    MissingField {
        path: PathBuf,
        field: String,
        expected: String,
    },

    #[error("{}: field `{field}`: expected {expected}, got {got}", path.display())]
    InvalidField {
        path: PathBuf,
        field: String,
        expected: String,
        got: String,
    },

    #[error("{}: cannot decode {format}: {message}", path.display())]
    Decode {
        path: PathBuf,
        format: String,
        message: String,
    },

    #[error(
        "{}: image is {got_width}x{got_height}, expected {expected_width}x{expected_height} \
         (the resolution in {})",
        path.display(),
        intrinsics_path.display()
    )]
    ImageSize {
        path: PathBuf,
        got_width: u32,
        got_height: u32,
        expected_width: u32,
        expected_height: u32,
        intrinsics_path: PathBuf,
    },

    #[error("{}: {message}", path.display())]
    NotASample { path: PathBuf, message: String },

    #[error("{}: {message}", path.display())]
    Geometry { path: PathBuf, message: String },

    #[error("argument `{name}`: expected {expected}, got {got}")]
    InvalidArgument {
        name: String,
        expected: String,
        got: String,
    },
}

impl DatasetError {
    /// The file or directory the error is about (`None` for a bad argument).
    pub fn path(&self) -> Option<&Path> {
        match self {
            DatasetError::MissingFile { path, .. }
            | DatasetError::Io { path, .. }
            | DatasetError::Json { path, .. }
            | DatasetError::MissingField { path, .. }
            | DatasetError::InvalidField { path, .. }
            | DatasetError::Decode { path, .. }
            | DatasetError::ImageSize { path, .. }
            | DatasetError::NotASample { path, .. }
            | DatasetError::Geometry { path, .. } => Some(path),
            DatasetError::InvalidArgument { .. } => None,
        }
    }

    /// The message without the leading `path: `, for reports that already
    /// carry the path in a column of their own.
    pub fn reason(&self) -> String {
        let full = self.to_string();
        match self.path() {
            Some(path) => {
                let prefix = format!("{}: ", path.display());
                full.strip_prefix(&prefix).map(str::to_owned).unwrap_or(full)
            }
            None => full,
        }
    }

    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        if source.kind() == std::io::ErrorKind::NotFound {
            DatasetError::MissingFile {
                path: path.to_path_buf(),
                what: source.to_string(),
            }
        } else {
            DatasetError::Io {
                path: path.to_path_buf(),
                source,
            }
        }
    }
}
