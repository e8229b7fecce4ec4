//! iceoryx2 has no daemon: when a process dies without cleaning up, its node and
//! port resources stay behind until another process removes them. The supervisor
//! does that for its cell right after a child dies, before restarting it.

use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeLiveness {
    Alive,
    Dead,
    Inaccessible,
    Undefined,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeEntry {
    pub name: String,
    pub pid: Option<i32>,
    pub liveness: NodeLiveness,
}

/// Nodes whose name starts with `prefix` (a cell's `<cell>/`).
pub fn list_cell_nodes(prefix: &str) -> Vec<NodeEntry> {
    let mut entries = Vec::new();
    let result = Node::<ipc::Service>::list(Config::global_config(), |state| {
        let (name, pid, liveness) = match &state {
            NodeState::Alive(view) => (view.details().as_ref().map(|d| d.name().to_string()), view.details().as_ref().map(|d| d.process_id().value()), NodeLiveness::Alive),
            NodeState::Dead(view) => (view.details().as_ref().map(|d| d.name().to_string()), view.details().as_ref().map(|d| d.process_id().value()), NodeLiveness::Dead),
            NodeState::Inaccessible(_) => (None, None, NodeLiveness::Inaccessible),
            NodeState::Undefined(_) => (None, None, NodeLiveness::Undefined),
        };
        if let Some(name) = name.filter(|n| n.starts_with(prefix)) {
            entries.push(NodeEntry { name, pid, liveness });
        }
        CallbackProgression::Continue
    });
    if let Err(e) = result {
        tracing::warn!(error = ?e, "listing iceoryx2 nodes failed");
    }
    entries
}

/// Removes the stale resources of every dead node of the cell; returns how many
/// nodes were cleaned.
pub fn cleanup_dead_nodes(prefix: &str) -> usize {
    let mut dead = Vec::new();
    let result = Node::<ipc::Service>::list(Config::global_config(), |state| {
        if let NodeState::Dead(view) = state {
            let ours = view.details().as_ref().is_some_and(|d| d.name().to_string().starts_with(prefix));
            if ours {
                dead.push(view);
            }
        }
        CallbackProgression::Continue
    });
    if let Err(e) = result {
        tracing::warn!(error = ?e, "listing iceoryx2 nodes failed");
    }
    let mut cleaned = 0;
    for view in dead {
        let name = view.details().as_ref().map(|d| d.name().to_string()).unwrap_or_default();
        match view.try_remove_stale_resources() {
            Ok(()) => {
                tracing::info!(node = %name, "removed stale resources of a dead node");
                cleaned += 1;
            }
            Err(e) => tracing::warn!(node = %name, error = ?e, "could not remove a dead node's resources"),
        }
    }
    cleaned
}
