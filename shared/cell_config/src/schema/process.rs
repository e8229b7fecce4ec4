use serde::{Deserialize, Serialize};

fn default_true() -> bool {
    true
}

/// One `[[process]]` of the process graph.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessConfig {
    /// `[a-z_]+`, unique in the graph.
    pub name: String,
    /// Executable name: looked up next to the supervisor's own executable, then on PATH.
    pub binary: String,
    /// Extra command-line arguments (default: none).
    #[serde(default)]
    pub args: Vec<String>,
    /// Disabled processes are not started (default: true).
    #[serde(default = "default_true")]
    pub enabled: bool,
    /// CPU indices to pin to, each 0..=1023; empty = no pinning (default).
    #[serde(default)]
    pub cpu_affinity: Vec<u32>,
    /// Scheduling niceness, -20..=19 (default 0).
    #[serde(default)]
    pub nice: i32,
    /// Service suffixes this process publishes (documentation of the graph, validated
    /// against [`crate::KNOWN_SERVICES`]).
    #[serde(default)]
    pub publishes: Vec<String>,
    /// Service suffixes this process subscribes to.
    #[serde(default)]
    pub subscribes: Vec<String>,
}

impl ProcessConfig {
    pub fn publishes_service(&self, suffix: &str) -> bool {
        self.publishes.iter().any(|s| s == suffix)
    }
    pub fn subscribes_service(&self, suffix: &str) -> bool {
        self.subscribes.iter().any(|s| s == suffix)
    }
}
