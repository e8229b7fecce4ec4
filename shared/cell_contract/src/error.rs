/// Why a received message was rejected at the process boundary.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContractError {
    #[error("contract version mismatch: message has v{found}, this binary speaks v{expected}")]
    VersionMismatch { expected: u32, found: u32 },
    #[error("{message}: field `{field}` = {value}: expected {expected}")]
    InvalidField {
        message: &'static str,
        field: &'static str,
        value: String,
        expected: String,
    },
    #[error("{message}: payload is {found} bytes, its header describes {expected} bytes")]
    SizeMismatch {
        message: &'static str,
        expected: usize,
        found: usize,
    },
    #[error("{message}: field `{field}` is not finite")]
    NotFinite {
        message: &'static str,
        field: &'static str,
    },
}

pub(crate) fn check_version(found: u32) -> Result<(), ContractError> {
    if found == crate::CONTRACT_VERSION {
        Ok(())
    } else {
        Err(ContractError::VersionMismatch {
            expected: crate::CONTRACT_VERSION,
            found,
        })
    }
}

pub(crate) fn check_finite(
    message: &'static str,
    field: &'static str,
    values: &[f64],
) -> Result<(), ContractError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ContractError::NotFinite { message, field })
    }
}
