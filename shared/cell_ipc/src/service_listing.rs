use cell_contract::ServiceNames;
use iceoryx2::prelude::*;
use iceoryx2::service::static_config::messaging_pattern::MessagingPattern as StaticPattern;

/// A service of the cell and the nodes attached to it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServiceEntry {
    pub name: String,
    pub pattern: &'static str,
    pub nodes: usize,
}

/// The cell's services (`<cell>/…`). Port counts need the payload type, so they
/// come from [`crate::CellNode::port_counts`].
pub fn list_cell_services(names: &ServiceNames) -> Vec<ServiceEntry> {
    let prefix = names.prefix();
    let mut entries = Vec::new();
    let config = match crate::cell_root::cell_config(names) {
        Ok(c) => c,
        Err(e) => {
            tracing::warn!(error = %e, "listing iceoryx2 services failed");
            return entries;
        }
    };
    let result = ipc::Service::list(&config, |details| {
        let name = details.static_details.name().to_string();
        if name.starts_with(&prefix) {
            let pattern = match details.static_details.messaging_pattern() {
                StaticPattern::PublishSubscribe(_) => "publish_subscribe",
                StaticPattern::Event(_) => "event",
                _ => "other",
            };
            let nodes = details.dynamic_details.as_ref().map_or(0, |d| d.nodes.len());
            entries.push(ServiceEntry { name, pattern, nodes });
        }
        CallbackProgression::Continue
    });
    if let Err(e) = result {
        tracing::warn!(error = ?e, "listing iceoryx2 services failed");
    }
    entries.sort_by(|a, b| (a.name.as_str(), a.pattern).cmp(&(b.name.as_str(), b.pattern)));
    entries
}
