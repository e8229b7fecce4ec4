//! `cell up` / `cell demo` `--record FILE.rrd`: a thread of the supervisor, with its
//! own iceoryx2 node, that subscribes to what flows through the cell (camera frames,
//! inference's fields and candidates, both arms' states, the planner's grasp status)
//! and hears the trial runner's records through a queue (`cell demo`), and writes
//! them into a Rerun recording ([`run_recording`]; docs/recording.md).
//!
//! The recorder never holds the cell up: it only reads services whose publishers
//! overwrite the oldest sample when a reader falls behind, the records reach it by a
//! `try_send` that drops them when its queue is full, and its thread (and the
//! writer threads the recording starts from it) runs at a lower priority. A path that
//! cannot be written stops the command before the cell starts; a recording that
//! fails later (disk full, I/O error) is logged with its path and ends the recorder,
//! and the cell runs on without it.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, SyncSender, TryRecvError};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::Context;
use cell_config::CellConfig;
use cell_contract::{clock, ArmId};
use cell_ipc::{receive_newest_frame, ArmStateSubscriber, CandidatesSubscriber, CellNode, FieldsSubscriber, FrameSubscriber, GraspStatusSubscriber};
use run_recording::{CellGeometry, RecordingError, RecordingLimits, RunRecording};
use serde_json::Value;
use trial_sequencer::RecordObserver;

/// How often the recorder takes what arrived. Arm states queue 128 deep (at 1 kHz),
/// so this loses none of the 50 Hz it keeps.
const POLL: Duration = Duration::from_millis(20);
/// How often the recording is flushed and its writer checked.
const CHECK_PERIOD: Duration = Duration::from_secs(2);
const FLUSH_TIMEOUT: Duration = Duration::from_secs(2);
const FINISH_TIMEOUT: Duration = Duration::from_secs(10);
/// Records waiting for the recorder; a trial appends a few a second.
const RECORD_QUEUE: usize = 1024;
/// Niceness of the recorder's thread: its JPEG encoding and compression give way to
/// the supervisor, the model and the torque loops on a small machine.
const NICENESS: i32 = 10;

pub struct Recorder {
    thread: Option<JoinHandle<()>>,
    stop: Arc<AtomicBool>,
    records: SyncSender<(u64, Value)>,
}

struct Ports {
    frames: FrameSubscriber,
    fields: FieldsSubscriber,
    candidates: CandidatesSubscriber,
    states: [ArmStateSubscriber; 2],
    grasp: GraspStatusSubscriber,
    _node: CellNode,
}

impl Ports {
    fn open(cell: &str, config: &CellConfig) -> anyhow::Result<Ports> {
        let node = CellNode::create(cell, "supervisor_recorder")?;
        Ok(Ports {
            frames: node.frame_subscriber(&cell_process::frame_qos(config)).context(
                "subscribing to the camera frames (qos.frame.max_subscribers must count the recorder besides the processes, and `cell demo`'s trial runner)",
            )?,
            fields: node.fields_subscriber()?,
            candidates: node.candidates_subscriber()?,
            states: [node.arm_state_subscriber(ArmId::Left)?, node.arm_state_subscriber(ArmId::Right)?],
            grasp: node.grasp_status_subscriber()?,
            _node: node,
        })
    }
}

impl Recorder {
    /// Creates the recording at `path` and opens the recorder's ports; either failing
    /// is an error naming the path, before the cell starts.
    pub fn start(path: &Path, config: &CellConfig, cell: &str, name: &str) -> anyhow::Result<Recorder> {
        let stop = Arc::new(AtomicBool::new(false));
        let (opened, result) = mpsc::channel();
        let (records, queue) = mpsc::sync_channel(RECORD_QUEUE);
        let geometry = CellGeometry {
            world_from_base: [config.arms.left.base.to_isometry(), config.arms.right.base.to_isometry()],
        };
        let (path, config, cell, name, flag) = (path.to_path_buf(), config.clone(), cell.to_owned(), name.to_owned(), stop.clone());
        let thread = std::thread::Builder::new().name("recorder".into()).spawn(move || {
            // Before the recording exists: the threads it starts inherit the niceness.
            lower_priority();
            let recording = match RunRecording::create(&path, &name, &geometry, RecordingLimits::default(), clock::monotonic_ns()) {
                Ok(r) => r,
                Err(e) => {
                    let _ = opened.send(Err(anyhow::Error::new(e)));
                    return;
                }
            };
            let ports = match Ports::open(&cell, &config) {
                Ok(p) => p,
                Err(e) => {
                    let _ = opened.send(Err(e.context(format!("--record {}: the recorder could not open its ports", path.display()))));
                    return;
                }
            };
            let _ = opened.send(Ok(()));
            record(recording, &ports, &queue, &flag);
        })?;
        result.recv().map_err(|_| anyhow::anyhow!("the recorder ended before it started"))??;
        Ok(Recorder {
            thread: Some(thread),
            stop,
            records,
        })
    }

    /// What the run log hands each record to: the records the recording shows,
    /// stamped now, onto the recorder's queue without waiting.
    pub fn record_observer(&self) -> RecordObserver {
        let queue = self.records.clone();
        Box::new(move |record| {
            if run_recording::trial_records::is_recorded(record) {
                // A full queue (the recorder behind) or none (it failed) drops the
                // record here; trials.jsonl has it all the same.
                let _ = queue.try_send((clock::monotonic_ns(), record.clone()));
            }
        })
    }
}

/// Stops the recorder and waits while it writes the rest and closes the file.
impl Drop for Recorder {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        if let Some(thread) = self.thread.take() {
            if thread.join().is_err() {
                tracing::error!("the recorder panicked; its recording may be cut short");
            }
        }
    }
}

fn lower_priority() {
    // SAFETY: setpriority(2) on this thread's own id (Linux: per-thread niceness).
    let rc = unsafe { libc::setpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t, NICENESS) };
    if rc != 0 {
        tracing::debug!("the recorder runs at normal priority: {}", std::io::Error::last_os_error());
    }
}

fn record(mut recording: RunRecording, ports: &Ports, queue: &Receiver<(u64, Value)>, stop: &AtomicBool) {
    let path = recording.path().to_path_buf();
    tracing::info!(path = %path.display(), "recording the cell");
    let mut skipped = Skipped::default();
    let mut last_check = Instant::now();
    while !stop.load(Ordering::Acquire) {
        let mut result = poll(&mut recording, ports, queue, &mut skipped);
        if result.is_ok() && last_check.elapsed() >= CHECK_PERIOD {
            last_check = Instant::now();
            result = recording.check(FLUSH_TIMEOUT).map_err(anyhow::Error::new);
        }
        if let Err(e) = result {
            tracing::error!(path = %path.display(), "the recording stopped: {e:#}; the cell runs on without it");
            return;
        }
        std::thread::sleep(POLL);
    }
    // The records of the last moments (a trial's end) are already queued.
    if let Err(e) = poll(&mut recording, ports, queue, &mut skipped) {
        tracing::error!(path = %path.display(), "the recording's last messages were lost: {e:#}");
    }
    match recording.finish(FINISH_TIMEOUT) {
        Ok(()) => {
            let mb = std::fs::metadata(&path).map_or(0.0, |m| m.len() as f64 / 1e6);
            tracing::info!(path = %path.display(), size_mb = format!("{mb:.1}"), not_recorded = skipped.count, "recording written (open it with `rerun {}`)", path.display());
        }
        Err(e) => tracing::error!(path = %path.display(), "{e}"),
    }
}

/// Messages not recorded because they broke the contract (or would not encode): the
/// first is logged, the rest counted.
#[derive(Default)]
struct Skipped {
    count: u64,
}

impl Skipped {
    /// A fatal recording error goes up; one message not recorded is counted here.
    fn keep(&mut self, result: Result<bool, RecordingError>) -> anyhow::Result<()> {
        match result {
            Ok(_) => Ok(()),
            Err(e) if e.is_fatal() => Err(e.into()),
            Err(e) => {
                if self.count == 0 {
                    tracing::warn!("{e} (further ones are counted, not logged)");
                }
                self.count += 1;
                Ok(())
            }
        }
    }
}

fn poll(recording: &mut RunRecording, ports: &Ports, queue: &Receiver<(u64, Value)>, skipped: &mut Skipped) -> anyhow::Result<()> {
    if let Some(newest) = receive_newest_frame(&ports.frames)? {
        match newest.view() {
            Ok(view) => skipped.keep(recording.frame(&view))?,
            Err(e) => skipped.keep(Err(e.into()))?,
        }
    }
    while let Some(sample) = ports.fields.receive().context("receiving inference fields")? {
        skipped.keep(recording.fields(sample.user_header(), sample.payload()))?;
    }
    while let Some(sample) = ports.candidates.receive().context("receiving grasp candidates")? {
        skipped.keep(recording.candidates(sample.payload()))?;
    }
    for (arm, states) in ArmId::ALL.into_iter().zip(&ports.states) {
        while let Some(sample) = states.receive().context("receiving arm state")? {
            skipped.keep(recording.arm_state(arm, sample.payload()))?;
        }
    }
    while let Some(sample) = ports.grasp.receive().context("receiving grasp status")? {
        skipped.keep(recording.grasp_status(sample.payload()))?;
    }
    loop {
        match queue.try_recv() {
            Ok((stamp_ns, record)) => skipped.keep(recording.record(stamp_ns, &record))?,
            Err(TryRecvError::Empty | TryRecvError::Disconnected) => return Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A recording whose file stops taking data (here a pipe whose reader went away;
    /// on a cell, a full disk) ends the recorder with the error, while whatever else
    /// runs in the process goes on.
    #[test]
    fn a_recording_that_fails_ends_the_recorder_alone() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cut.rrd");
        let c_path = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
        // SAFETY: mkfifo(3) with a NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0);
        // The reader takes the stream's first bytes and goes, as a disk that fills up would.
        let reader_path = path.clone();
        let reader = std::thread::spawn(move || {
            use std::io::Read;
            let mut header = [0u8; 4];
            std::fs::File::open(reader_path).unwrap().read_exact(&mut header).unwrap();
            header
        });
        let cell = format!("trecorder{}", std::process::id());
        let config = cell_config::load_embedded_default().unwrap().config;
        let recorder = Recorder::start(&path, &config, &cell, "test").unwrap();
        assert_eq!(&reader.join().unwrap(), b"RRF2", "an .rrd stream starts with its magic");

        // Arm states to record: the writer meets the closed pipe with them.
        let node = CellNode::create(&cell, "test_arm").unwrap();
        let publisher = node.arm_state_publisher(ArmId::Left).unwrap();
        let started = Instant::now();
        while !recorder.thread.as_ref().unwrap().is_finished() {
            assert!(started.elapsed() < Duration::from_secs(20), "the recorder did not notice its recording fail");
            let mut state = cell_contract::ArmState::zeroed();
            state.header = cell_contract::MessageHeader::now(started.elapsed().as_millis() as u64);
            publisher.send_copy(state).unwrap();
            std::thread::sleep(Duration::from_millis(30));
        }
        // Records still find the queue's sender without blocking.
        let mut observer = recorder.record_observer();
        for _ in 0..2 * RECORD_QUEUE {
            observer(&serde_json::json!({ "event": "step_start", "trial": 1, "step": "grasp" }));
        }
        drop(recorder);
    }

    #[test]
    fn an_unwritable_path_is_refused_with_its_name() {
        let config = cell_config::load_embedded_default().unwrap().config;
        let cell = format!("trecorderbad{}", std::process::id());
        let err = Recorder::start(Path::new("/nonexistent/dir/run.rrd"), &config, &cell, "test").err().unwrap();
        let text = format!("{err:#}");
        assert!(text.contains("/nonexistent/dir/run.rrd") && text.contains("No such file"), "{text}");
        let err = Recorder::start(Path::new("run.txt"), &config, &cell, "test").err().unwrap();
        assert!(format!("{err:#}").contains("ending in .rrd"), "{err:#}");
    }
}
