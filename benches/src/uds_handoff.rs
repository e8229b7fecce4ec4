//! Frame hand-off through a Unix domain stream socket: the parent writes the same
//! bytes iceoryx2 would share (the encoded [`FrameHeader`], then the payload); the
//! child reads them into preallocated buffers. Latency = child has read the last
//! byte minus the stamp taken just before the first `write()`.

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::thread;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use cell_contract::clock::monotonic_ns;
use cell_contract::{FrameLayout, FrameView};

use crate::aligned_buffer::AlignedBuffer;
use crate::child_process::ChildProcess;
use crate::frame_content::{fill_payload, frame_header, payload_matches};
use crate::pacing::Pacer;
use crate::protocol::ChildReport;
use crate::wire::{decode_header, encode_header, HEADER_LEN};

/// The listening side; removes its socket file when dropped.
pub struct UdsPublisher {
    listener: UnixListener,
    path: PathBuf,
    layout: FrameLayout,
    payload: AlignedBuffer,
}

impl UdsPublisher {
    /// Binds `<temp dir>/<name>.sock`.
    pub fn bind(name: &str, layout: FrameLayout) -> Result<Self> {
        let path = std::env::temp_dir().join(format!("{name}.sock"));
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == ErrorKind::NotFound => {}
            Err(e) => {
                return Err(e).with_context(|| format!("removing stale socket {}", path.display()))
            }
        }
        let listener =
            UnixListener::bind(&path).with_context(|| format!("binding {}", path.display()))?;
        Ok(Self {
            listener,
            path,
            layout,
            payload: AlignedBuffer::new(layout.payload_len()),
        })
    }

    pub fn socket_path(&self) -> &Path {
        &self.path
    }

    /// Waits for the child to connect, giving up if it exits or `timeout` passes.
    pub fn accept(&self, child: &mut ChildProcess, timeout: Duration) -> Result<UnixStream> {
        self.listener
            .set_nonblocking(true)
            .context("making the listener non-blocking")?;
        let deadline = Instant::now() + timeout;
        loop {
            match self.listener.accept() {
                Ok((stream, _)) => {
                    stream
                        .set_nonblocking(false)
                        .context("making the stream blocking")?;
                    return Ok(stream);
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => {
                    if let Some(status) = child.exited()? {
                        bail!(
                            "subscriber child exited ({status}) before connecting to {}",
                            self.path.display()
                        );
                    }
                    if Instant::now() >= deadline {
                        bail!(
                            "subscriber child did not connect to {} within {timeout:?}",
                            self.path.display()
                        );
                    }
                    thread::sleep(Duration::from_millis(2));
                }
                Err(e) => {
                    return Err(e).with_context(|| format!("accepting on {}", self.path.display()))
                }
            }
        }
    }

    /// Sends sequences `0..count`, one per pacer slot.
    pub fn publish(
        &mut self,
        stream: &mut UnixStream,
        count: u64,
        pacer: &mut Pacer<'_>,
    ) -> Result<()> {
        for sequence in 0..count {
            pacer.wait()?;
            fill_payload(&self.layout, self.payload.as_mut_slice(), sequence);
            let mut header = frame_header(self.layout, sequence);
            header.header.stamp_monotonic_ns = monotonic_ns();
            let header = encode_header(&header);
            stream
                .write_all(&header)
                .with_context(|| format!("writing header of frame {sequence}"))?;
            stream
                .write_all(self.payload.as_slice())
                .with_context(|| format!("writing payload of frame {sequence}"))?;
        }
        Ok(())
    }
}

impl Drop for UdsPublisher {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The subscriber side (in the child). `ready` is called once connected and the
/// buffers are allocated and touched.
pub fn subscribe(
    socket: &Path,
    layout: FrameLayout,
    count: u64,
    idle_timeout: Duration,
    ready: impl FnOnce(),
) -> Result<ChildReport> {
    let mut stream = UnixStream::connect(socket)
        .with_context(|| format!("connecting to {}", socket.display()))?;
    stream
        .set_read_timeout(Some(idle_timeout))
        .context("setting the read timeout")?;
    let mut header_bytes = [0u8; HEADER_LEN];
    let mut payload = AlignedBuffer::new(layout.payload_len());
    ready();

    let mut report = ChildReport::started("uds", count);
    for _ in 0..count {
        let read_header = stream.read_exact(&mut header_bytes);
        let woken_at = monotonic_ns();
        let read = read_header.and_then(|()| stream.read_exact(payload.as_mut_slice()));
        let now = monotonic_ns();
        if let Err(e) = read {
            report.stop_reason = format!("socket read failed: {e}");
            break;
        }
        let header = decode_header(&header_bytes);
        match FrameView::new(&header, payload.as_slice()) {
            Ok(view) => {
                report.latencies_ns.push(view.header.header.age_ns(now));
                report.woken_ns.push(view.header.header.age_ns(woken_at));
                report.sequences.push(view.header.header.sequence);
                if view.header.layout() != layout || !payload_matches(&view) {
                    report.content_mismatches += 1;
                }
            }
            Err(e) => {
                report.rejected += 1;
                report.first_rejection.get_or_insert_with(|| e.to_string());
            }
        }
    }
    Ok(report)
}
