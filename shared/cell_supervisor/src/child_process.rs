use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus};

/// How to start one process of the cell.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProcessSpec {
    pub name: String,
    pub program: PathBuf,
    pub args: Vec<String>,
    pub cpu_affinity: Vec<usize>,
    pub nice: i32,
}

/// Why a child is gone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExitReason {
    Code(i32),
    Signal(i32),
}

impl ExitReason {
    fn from_status(status: ExitStatus) -> Self {
        match (status.code(), status.signal()) {
            (Some(code), _) => ExitReason::Code(code),
            (None, Some(signal)) => ExitReason::Signal(signal),
            (None, None) => ExitReason::Code(-1),
        }
    }
}

impl std::fmt::Display for ExitReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ExitReason::Code(c) => write!(f, "exit code {c}"),
            ExitReason::Signal(s) => write!(f, "signal {s}"),
        }
    }
}

/// A running child. It gets its own process group (a Ctrl-C in the terminal
/// reaches only the supervisor, which then stops children in order) and dies
/// with the supervisor (PR_SET_PDEATHSIG), so no orphan keeps an arm's service.
pub struct ChildProcess {
    child: Child,
}

impl ChildProcess {
    pub fn spawn(spec: &ProcessSpec) -> std::io::Result<Self> {
        let mut command = Command::new(&spec.program);
        command.args(&spec.args);
        let affinity = spec.cpu_affinity.clone();
        let nice = spec.nice;
        // SAFETY: only async-signal-safe libc calls run between fork and exec.
        unsafe {
            command.pre_exec(move || {
                libc::setpgid(0, 0);
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                if nice != 0 {
                    libc::setpriority(libc::PRIO_PROCESS, 0, nice);
                }
                if !affinity.is_empty() {
                    let mut set: libc::cpu_set_t = std::mem::zeroed();
                    for &cpu in &affinity {
                        libc::CPU_SET(cpu, &mut set);
                    }
                    libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
                }
                Ok(())
            });
        }
        Ok(Self { child: command.spawn()? })
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Non-blocking: `Some` once the child has exited (and is reaped).
    pub fn try_exit(&mut self) -> Option<ExitReason> {
        match self.child.try_wait() {
            Ok(Some(status)) => Some(ExitReason::from_status(status)),
            Ok(None) => None,
            Err(e) => {
                tracing::warn!(pid = self.pid(), error = %e, "waitpid failed; treating child as gone");
                Some(ExitReason::Code(-1))
            }
        }
    }

    pub fn signal(&self, signal: i32) {
        // SAFETY: kill(2) on our own, not yet reaped child's pid.
        unsafe { libc::kill(self.pid() as i32, signal) };
    }
}
