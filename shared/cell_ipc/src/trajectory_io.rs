//! Publishing a 370 KB trajectory straight into its loaned sample: building it by
//! value would put it on the stack (several times over in a debug build).

use cell_contract::JointTrajectory;

use crate::{IpcError, TrajectoryPublisher};

pub fn send_trajectory(publisher: &TrajectoryPublisher, trajectory: &JointTrajectory) -> Result<(), IpcError> {
    let fail = |operation: &'static str, e: &dyn std::fmt::Debug| IpcError::Service {
        service: "planner/trajectory".into(),
        operation,
        reason: format!("{e:?}"),
    };
    let mut sample = publisher.loan_uninit().map_err(|e| fail("loan", &e))?;
    // SAFETY: the loaned memory holds one JointTrajectory; plain data copied whole.
    let sample = unsafe {
        std::ptr::copy_nonoverlapping(trajectory as *const JointTrajectory, sample.payload_mut().as_mut_ptr(), 1);
        sample.assume_init()
    };
    sample.send().map(|_| ()).map_err(|e| fail("send", &e))
}
