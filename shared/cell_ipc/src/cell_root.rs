//! Each cell keeps its iceoryx2 files to itself: the management files under
//! `/tmp/iox2-<cell>/` (mode 0700, owned by the cell's user) and the shared memory
//! in /dev/shm named `iox2_<tag>.…` (0600), where the tag is a hash of the cell's
//! name. So another user of the robot PC can neither open a node of the cell nor lay
//! files in its way before it starts, and two cells of two users run side by side
//! (with iceoryx2's one default root, the first user's 0750 directory shuts every
//! other user out, and all cells share one node counter that everyone may write).
//!
//! The names are short because an event is a Unix socket under the root, named
//! with the prefix: its path must fit a socket address's 108 bytes for the longest
//! cell name (a test checks it).
//!
//! Everything that reaches the cell's services (nodes, listings, clean-up, the
//! Python ZED bridge, the `iox2` CLI through a `config/iceoryx2.toml`) uses this
//! root and prefix; [`cell_config`] is the one place that sets them in Rust.

use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};

use cell_contract::ServiceNames;
use iceoryx2::prelude::{Config, FileName, SemanticString};

use crate::{IpcError, SHM_DIR};

/// The cell's root is this followed by its name.
pub const ROOT_BASE: &str = "/tmp/iox2-";

/// `/tmp/iox2-<cell>/`: the cell's iceoryx2 management files.
pub fn cell_root(names: &ServiceNames) -> PathBuf {
    PathBuf::from(format!("{ROOT_BASE}{}/", names.cell()))
}

/// `iox2_<tag>.`: the start of every file the cell's iceoryx2 creates; the tag is
/// the 32-bit FNV-1a hash of the cell's name in hex (the dot cannot occur in a tag,
/// so no cell's prefix starts another's).
pub fn cell_file_prefix(names: &ServiceNames) -> String {
    let tag = names.cell().bytes().fold(0x811c_9dc5u32, |h, b| (h ^ b as u32).wrapping_mul(0x0100_0193));
    format!("iox2_{tag:08x}.")
}

/// The iceoryx2 configuration of the cell: the host's (its config files, if any)
/// with the cell's root and file prefix.
pub fn cell_config(names: &ServiceNames) -> Result<Config, IpcError> {
    let invalid = |what: &str, value: &str, e: &dyn std::fmt::Debug| IpcError::InvalidName {
        name: value.into(),
        reason: format!("not a valid iceoryx2 {what}: {e:?}"),
    };
    let mut config = Config::global_config().clone();
    let root = cell_root(names);
    let root = root.to_string_lossy();
    let path = iceoryx2::prelude::Path::new(root.as_bytes()).map_err(|e| invalid("root path", &root, &e))?;
    config.global.set_root_path(&path);
    let prefix = cell_file_prefix(names);
    config.global.prefix = FileName::new(prefix.as_bytes()).map_err(|e| invalid("file prefix", &prefix, &e))?;
    Ok(config)
}

// SAFETY: geteuid has no preconditions.
fn euid() -> u32 {
    unsafe { libc::geteuid() }
}

fn not_ours(node: &str, path: &Path, meta: &std::fs::Metadata) -> IpcError {
    IpcError::Node {
        node: node.into(),
        reason: format!(
            "{} belongs to uid {} with mode {:o}; the cell's iceoryx2 files are its user's only: run as that user (or, if no such cell runs, remove it)",
            path.display(),
            meta.uid(),
            meta.mode() & 0o777
        ),
    }
}

/// Before the node `node` of the cell is created: its root exists as the calling
/// user's 0700 directory, and no file of the cell in /dev/shm belongs to anyone
/// else. Root (uid 0) may use a cell of another user.
pub fn prepare_cell_root(names: &ServiceNames, node: &str) -> Result<(), IpcError> {
    let root = cell_root(names);
    let io = |what: &str, path: &Path, e: std::io::Error| IpcError::Node {
        node: node.into(),
        reason: format!("{what} {}: {e}", path.display()),
    };
    match std::fs::symlink_metadata(&root) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            match std::fs::DirBuilder::new().mode(0o700).create(&root) {
                Ok(()) => {}
                // Another process of the cell made it first: checked below.
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io("creating", &root, e)),
            }
        }
        Err(e) => return Err(io("reading", &root, e)),
        Ok(_) => {}
    }
    let meta = std::fs::symlink_metadata(&root).map_err(|e| io("reading", &root, e))?;
    let uid = euid();
    if !meta.is_dir() || (meta.uid() != uid && uid != 0) {
        return Err(not_ours(node, &root, &meta));
    }
    if meta.uid() == uid && meta.mode() & 0o077 != 0 {
        std::fs::set_permissions(&root, std::fs::Permissions::from_mode(0o700)).map_err(|e| io("setting mode 0700 on", &root, e))?;
    }
    if uid != 0 {
        for (path, meta) in shm_files(names) {
            if meta.uid() != uid {
                return Err(not_ours(node, &path, &meta));
            }
        }
    }
    Ok(())
}

/// After the node is created: iceoryx2 makes its node counter in /dev/shm
/// readable and writable by everyone (0666); the cell's own is its user's only.
pub fn tighten_node_counter(names: &ServiceNames) {
    let uid = euid();
    for (path, meta) in shm_files(names) {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if name.ends_with(".global_mgmt") && meta.uid() == uid && meta.mode() & 0o077 != 0 {
            if let Err(e) = std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)) {
                tracing::warn!(path = %path.display(), error = %e, "could not make the cell's iceoryx2 node counter 0600");
            }
        }
    }
}

/// The cell's files in /dev/shm (its prefix), with their metadata.
fn shm_files(names: &ServiceNames) -> Vec<(PathBuf, std::fs::Metadata)> {
    let prefix = cell_file_prefix(names);
    let Ok(dir) = std::fs::read_dir(SHM_DIR) else { return Vec::new() };
    dir.flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .filter_map(|e| Some((e.path(), std::fs::symlink_metadata(e.path()).ok()?)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `sun_path` of a Unix socket address, its terminating NUL included.
    const MAX_SOCKET_PATH: usize = 108;

    #[test]
    fn the_longest_cell_names_event_socket_fits_a_unix_socket_address() {
        let names = ServiceNames::new(&"c".repeat(32)).unwrap();
        // iceoryx2 names an event `<prefix><u128 in decimal>.event` under the root.
        let socket = format!("{}{}{}.event", cell_root(&names).display(), cell_file_prefix(&names), u128::MAX);
        assert!(socket.len() < MAX_SOCKET_PATH, "{} bytes: {socket}", socket.len());
    }

    #[test]
    fn each_cell_has_its_own_root_and_prefix() {
        let (a, b) = (ServiceNames::new("cell").unwrap(), ServiceNames::new("cell2").unwrap());
        assert_eq!(cell_root(&a), PathBuf::from("/tmp/iox2-cell/"));
        // FNV-1a of "cell", as the Python bridge computes it too.
        assert_eq!(cell_file_prefix(&a), "iox2_68dc9cb5.");
        assert_ne!(cell_file_prefix(&a), cell_file_prefix(&b));
        let config = cell_config(&a).unwrap();
        assert_eq!(config.global.prefix.as_bytes(), b"iox2_68dc9cb5.");
    }
}
