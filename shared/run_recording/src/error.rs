use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    #[error("--record {}: expected a file name ending in .rrd (the Rerun viewer opens recordings by that extension)", path.display())]
    NotRrd { path: PathBuf },
    #[error("cannot write the recording {}: {source}", path.display())]
    Unwritable { path: PathBuf, source: std::io::Error },
    #[error("cannot start the recording {}: {source}", path.display())]
    Create { path: PathBuf, source: rerun::RecordingStreamError },
    #[error("writing the recording {} failed: {message}", path.display())]
    Write { path: PathBuf, message: String },
    /// A message that breaks the contract: not recorded, the recording goes on.
    #[error("not recorded: {0}")]
    Rejected(#[from] cell_contract::ContractError),
    #[error("encoding for the recording: {0}")]
    Encode(String),
    #[error("logging to the recording: {0}")]
    Log(#[from] rerun::RecordingStreamError),
}

impl RecordingError {
    /// Whether the recording itself failed (rather than one message not being recorded).
    pub fn is_fatal(&self) -> bool {
        matches!(
            self,
            RecordingError::NotRrd { .. } | RecordingError::Unwritable { .. } | RecordingError::Create { .. } | RecordingError::Write { .. }
        )
    }
}
