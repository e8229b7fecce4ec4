//! The subscriber child: this binary re-executed with the hidden subcommand. Its
//! stdout is read on a thread so every wait has a timeout; dropping the handle
//! without [`ChildProcess::finish`] kills the child, so no error path leaves it behind.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::thread;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};

use crate::protocol::{ChildReport, READY_LINE, REPORT_PREFIX};

pub struct ChildProcess {
    child: Child,
    lines: Receiver<String>,
    finished: bool,
}

impl ChildProcess {
    pub fn spawn(exe: &Path, args: &[String]) -> Result<Self> {
        let mut child = Command::new(exe)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .with_context(|| format!("starting the subscriber child {}", exe.display()))?;
        let stdout = child.stdout.take().expect("stdout is piped");
        let (tx, lines) = mpsc::channel();
        thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Ok(Self {
            child,
            lines,
            finished: false,
        })
    }

    /// `Ok(Some(status))` once the child has exited.
    pub fn exited(&mut self) -> Result<Option<ExitStatus>> {
        self.child
            .try_wait()
            .context("polling the subscriber child")
    }

    pub fn expect_ready(&mut self, timeout: Duration) -> Result<()> {
        self.next_matching(timeout, "be ready", |l| (l == READY_LINE).then_some(()))
            .map(|_| ())
    }

    pub fn expect_report(&mut self, timeout: Duration) -> Result<ChildReport> {
        let json = self.next_matching(timeout, "report", |l| {
            l.strip_prefix(REPORT_PREFIX).map(str::to_owned)
        })?;
        serde_json::from_str(&json).context("parsing the subscriber child's report")
    }

    /// Waits for a clean exit (status 0).
    pub fn finish(mut self, timeout: Duration) -> Result<()> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(status) = self.exited()? {
                self.finished = true;
                if !status.success() {
                    bail!("subscriber child exited with {status}");
                }
                return Ok(());
            }
            if Instant::now() >= deadline {
                bail!("subscriber child did not exit within {timeout:?} (killed)");
            }
            thread::sleep(Duration::from_millis(5));
        }
    }

    fn next_matching<T>(
        &mut self,
        timeout: Duration,
        what: &str,
        mut parse: impl FnMut(&str) -> Option<T>,
    ) -> Result<T> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    if let Some(value) = parse(&line) {
                        return Ok(value);
                    }
                }
                Err(RecvTimeoutError::Timeout) => {
                    bail!("subscriber child did not {what} within {timeout:?}")
                }
                Err(RecvTimeoutError::Disconnected) => {
                    let status = self
                        .child
                        .wait()
                        .context("waiting for the subscriber child")?;
                    self.finished = true;
                    return Err(anyhow!(
                        "subscriber child exited ({status}) before it could {what} (its error, if any, is on stderr above)"
                    ));
                }
            }
        }
    }
}

impl Drop for ChildProcess {
    fn drop(&mut self) {
        if !self.finished {
            // Killing an exited child fails harmlessly; wait reaps it either way.
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}
