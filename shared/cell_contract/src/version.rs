/// Version of every layout in this crate. Services are created with it as an
/// iceoryx2 attribute and opened only by peers that require the same value, so a
/// stale binary fails to connect with a clear error instead of misreading memory.
/// Every message also carries it in its header so a receiver can reject a sample
/// written by a rogue or outdated publisher.
pub const CONTRACT_VERSION: u32 = 7;

/// Name of the iceoryx2 service attribute that holds [`CONTRACT_VERSION`].
pub const CONTRACT_VERSION_ATTRIBUTE: &str = "cell.contract_version";
