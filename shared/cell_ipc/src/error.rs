/// Why a port could not be opened. Each message names the service and says what
/// the operator can do about it.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    #[error("invalid name {name:?}: {reason}")]
    InvalidName { name: String, reason: String },
    #[error("iceoryx2 node `{node}` could not be created: {reason}")]
    Node { node: String, reason: String },
    #[error(
        "service `{service}`: contract version mismatch: this binary requires {attribute}={expected}; \
         the running peer was built from another contract version (rebuild and restart the whole cell)"
    )]
    ContractMismatch { service: String, attribute: &'static str, expected: u32 },
    #[error(
        "service `{service}`: message type differs from the running peer's (type name, size or \
         alignment): the peer was built from another contract; rebuild and restart the whole cell"
    )]
    IncompatibleTypes { service: String },
    #[error(
        "service `{service}`: the running service was created with smaller QoS than this process \
         asks for ({detail}); all processes of one cell must use the same rt_config"
    )]
    QosMismatch { service: String, detail: String },
    #[error("service `{service}`: {operation} failed: {reason}")]
    Service { service: String, operation: &'static str, reason: String },
    #[error(
        "{dir} has {free_mb} MB free but the cell's services need about {required_mb} MB \
         ({what}); enlarge it (e.g. `mount -o remount,size=1G {dir}`) or lower qos.* in rt_config"
    )]
    SharedMemoryTooSmall { dir: String, free_mb: u64, required_mb: u64, what: String },
}
