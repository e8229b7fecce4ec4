//! iceoryx2 has no daemon: when a process dies without cleaning up, its node and
//! port resources stay behind until another process removes them. The supervisor
//! does that for its cell right after a child dies, before restarting it.

use cell_contract::ServiceNames;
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

/// Every node under the cell's root; a failed listing is logged and ends the walk.
fn for_each_node(names: &ServiceNames, mut visit: impl FnMut(NodeState<ipc::Service>)) {
    let config = match crate::cell_root::cell_config(names) {
        Ok(c) => c,
        Err(e) => return tracing::warn!(error = %e, "listing iceoryx2 nodes failed"),
    };
    let result = Node::<ipc::Service>::list(&config, |state| {
        visit(state);
        CallbackProgression::Continue
    });
    if let Err(e) = result {
        tracing::warn!(error = ?e, "listing iceoryx2 nodes failed");
    }
}

fn node_name(view: &impl NodeView) -> Option<String> {
    view.details().as_ref().map(|d| d.name().to_string())
}

/// The cell's nodes (`<cell>/…`).
pub fn list_cell_nodes(names: &ServiceNames) -> Vec<NodeEntry> {
    let prefix = names.prefix();
    let mut entries = Vec::new();
    for_each_node(names, |state| {
        let (name, pid, liveness) = match &state {
            NodeState::Alive(view) => (node_name(view), process_id(view), NodeLiveness::Alive),
            NodeState::Dead(view) => (node_name(view), process_id(view), NodeLiveness::Dead),
            NodeState::Inaccessible(_) => (None, None, NodeLiveness::Inaccessible),
            NodeState::Undefined(_) => (None, None, NodeLiveness::Undefined),
        };
        if let Some(name) = name.filter(|n| n.starts_with(&prefix)) {
            entries.push(NodeEntry { name, pid, liveness });
        }
    });
    entries
}

fn process_id(view: &impl NodeView) -> Option<i32> {
    view.details().as_ref().map(|d| d.process_id().value())
}

/// Removes the stale resources of every dead node of the cell; returns how many
/// nodes were cleaned.
pub fn cleanup_dead_nodes(names: &ServiceNames) -> usize {
    let prefix = names.prefix();
    let mut dead = Vec::new();
    for_each_node(names, |state| {
        if let NodeState::Dead(view) = state {
            if let Some(name) = node_name(&view).filter(|n| n.starts_with(&prefix)) {
                dead.push((name, view));
            }
        }
    });
    let mut cleaned = 0;
    for (name, view) in dead {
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
