use serde::{Deserialize, Serialize};

/// `[qos]`: iceoryx2 quality of service per service.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QosConfig {
    pub frame: FrameQos,
    pub health: HealthQos,
}

/// `[qos.frame]`: the `camera/frame` publish-subscribe service.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameQos {
    /// 1..=16.
    pub max_subscribers: u32,
    /// Frames buffered per subscriber, 1..=8.
    pub subscriber_buffer: u32,
}

/// `[qos.health]`: the `health` publish-subscribe service (every process publishes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HealthQos {
    /// 2..=64.
    pub max_publishers: u32,
    /// 1..=16.
    pub max_subscribers: u32,
    /// Messages buffered per subscriber, 1..=1024.
    pub subscriber_buffer: u32,
}
