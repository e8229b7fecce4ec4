//! Process supervision for the cell: the restart policy ([`Backoff`]), one
//! supervised child ([`SupervisedProcess`]) and the table of all of them
//! ([`ProcessTable`]). Transport-free: the `cell` binary feeds it heartbeats and
//! publishes the status it produces.

mod backoff;
mod child_process;
mod process_table;
mod supervised_process;

pub use backoff::Backoff;
pub use child_process::{ChildProcess, ExitReason, ProcessSpec};
pub use process_table::{ProcessTable, SupervisionTimings};
pub use supervised_process::{SupervisedProcess, SupervisionEvent};
