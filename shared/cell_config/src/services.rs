//! The service suffixes of the cell's iceoryx2 graph. The full service name is
//! `<cell.name>/<suffix>` (see [`crate::CellConfig::service_name`]).

/// Every service suffix a `[[process]]` may list in `publishes` / `subscribes`.
pub const KNOWN_SERVICES: &[&str] = &[
    "camera/frame",
    "inference/fields",
    "inference/candidates",
    "planner/trajectory/left",
    "planner/trajectory/right",
    "arm/left/state",
    "arm/right/state",
    "arm/left/command",
    "arm/right/command",
    "arm/left/gripper",
    "arm/right/gripper",
    "health",
    "supervisor/status",
    "supervisor/control",
    "planner/holding_request",
    "supervisor/holding_status",
    "supervisor/trial",
    "planner/grasp_status",
];

/// The service every process publishes its heartbeat on.
pub const HEALTH_SERVICE: &str = "health";
/// The camera's frame service.
pub const FRAME_SERVICE: &str = "camera/frame";

pub fn is_known_service(suffix: &str) -> bool {
    KNOWN_SERVICES.contains(&suffix)
}
