//! Every service is `<cell>/<suffix>`: the cell name scopes a whole cell so two
//! cells (or parallel tests) share a host without colliding.

use crate::ArmId;

pub const DEFAULT_CELL_NAME: &str = "cell";

pub const CAMERA_FRAME: &str = "camera/frame";
pub const INFERENCE_FIELDS: &str = "inference/fields";
pub const INFERENCE_CANDIDATES: &str = "inference/candidates";
pub const HEALTH: &str = "health";
pub const SUPERVISOR_STATUS: &str = "supervisor/status";
pub const SUPERVISOR_CONTROL: &str = "supervisor/control";
pub const HOLDING_REQUEST: &str = "planner/holding_request";
pub const HOLDING_STATUS: &str = "supervisor/holding_status";
pub const TRIAL_COMMAND: &str = "supervisor/trial";
pub const GRASP_STATUS: &str = "planner/grasp_status";

/// Service names of one cell.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServiceNames {
    cell: String,
}

impl ServiceNames {
    /// `cell` must be 1..=32 characters of `[A-Za-z0-9_-]`: it becomes part of
    /// iceoryx2 file names.
    pub fn new(cell: &str) -> Result<Self, String> {
        let valid = !cell.is_empty()
            && cell.len() <= 32
            && cell.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if valid {
            Ok(Self { cell: cell.to_owned() })
        } else {
            Err(format!(
                "cell name {cell:?}: expected 1..=32 characters of [A-Za-z0-9_-]"
            ))
        }
    }

    pub fn cell(&self) -> &str {
        &self.cell
    }

    /// `<cell>/` — every service and node of this cell starts with it.
    pub fn prefix(&self) -> String {
        format!("{}/", self.cell)
    }

    pub fn service(&self, suffix: &str) -> String {
        format!("{}/{suffix}", self.cell)
    }

    pub fn camera_frame(&self) -> String {
        self.service(CAMERA_FRAME)
    }
    pub fn inference_fields(&self) -> String {
        self.service(INFERENCE_FIELDS)
    }
    pub fn inference_candidates(&self) -> String {
        self.service(INFERENCE_CANDIDATES)
    }
    pub fn health(&self) -> String {
        self.service(HEALTH)
    }
    pub fn supervisor_status(&self) -> String {
        self.service(SUPERVISOR_STATUS)
    }
    pub fn supervisor_control(&self) -> String {
        self.service(SUPERVISOR_CONTROL)
    }
    pub fn holding_request(&self) -> String {
        self.service(HOLDING_REQUEST)
    }
    pub fn holding_status(&self) -> String {
        self.service(HOLDING_STATUS)
    }
    pub fn trial_command(&self) -> String {
        self.service(TRIAL_COMMAND)
    }
    pub fn grasp_status(&self) -> String {
        self.service(GRASP_STATUS)
    }
    pub fn trajectory(&self, arm: ArmId) -> String {
        format!("{}/planner/trajectory/{}", self.cell, arm.name())
    }
    pub fn arm_state(&self, arm: ArmId) -> String {
        format!("{}/arm/{}/state", self.cell, arm.name())
    }
    pub fn arm_command(&self, arm: ArmId) -> String {
        format!("{}/arm/{}/command", self.cell, arm.name())
    }
    pub fn gripper_command(&self, arm: ArmId) -> String {
        format!("{}/arm/{}/gripper", self.cell, arm.name())
    }

    /// iceoryx2 node name of a process of this cell.
    pub fn node(&self, process: &str) -> String {
        format!("{}/{process}", self.cell)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_scoped_by_cell() {
        let a = ServiceNames::new("cell").unwrap();
        let b = ServiceNames::new("test-42").unwrap();
        assert_eq!(a.camera_frame(), "cell/camera/frame");
        assert_eq!(b.arm_state(ArmId::Right), "test-42/arm/right/state");
        assert_eq!(b.trajectory(ArmId::Left), "test-42/planner/trajectory/left");
        assert_ne!(a.health(), b.health());
        assert!(a.node("camera").starts_with(&a.prefix()));
    }

    #[test]
    fn rejects_names_that_cannot_be_file_names() {
        assert!(ServiceNames::new("").is_err());
        assert!(ServiceNames::new("a/b").is_err());
        assert!(ServiceNames::new(&"x".repeat(33)).is_err());
        assert!(ServiceNames::new("ok_name-1").is_ok());
    }
}
