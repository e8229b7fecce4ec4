//! A cell recording: one Rerun stream (an .rrd file, or memory for tests) that takes
//! the cell's messages as they arrive, keeps what [`RecordingLimits`] lets through,
//! and puts everything on one timeline, [`TIMELINE`]: the messages' CLOCK_MONOTONIC
//! header stamps relative to the recording's start.

use std::path::{Path, PathBuf};
use std::time::Duration;

use cell_contract::{ArmId, ArmState, FieldsHeader, FrameView, GraspAttemptState, GraspAttemptStatus, GraspCandidates};
use nalgebra::Isometry3;
use rerun::sink::{FileSinkError, MemorySinkStorage, SinkFlushError};
use rerun::{RecordingStream, RecordingStreamBuilder, RecordingStreamError, TextLog, TextLogLevel, TimeCell, ViewCoordinates};
use serde_json::Value;

use crate::entity_paths::{GRASP_STATUS, TIMELINE, WORLD};
use crate::grasps::has_chosen_grasp;
use crate::limits::{RateGate, RecordingLimits};
use crate::{arms, camera, fields, grasps, trial_records, RecordingError};

/// The application id the viewer groups recordings of the cell under.
pub const APPLICATION_ID: &str = "cloth_cell";

/// What the recording needs from the cell description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellGeometry {
    /// Arm base poses in the world, indexed by [`ArmId`].
    pub world_from_base: [Isometry3<f64>; 2],
}

pub struct RunRecording {
    rec: RecordingStream,
    /// None for a recording in memory.
    path: Option<PathBuf>,
    origin_ns: u64,
    limits: RecordingLimits,
    camera: RateGate,
    fields: RateGate,
    candidates: RateGate,
    arms: [RateGate; 2],
    /// The last grasp status logged as text (trial, state, detail) and the last
    /// chosen grasp drawn (trial, trajectory), so repeats are not logged again.
    grasp_text: Option<(u64, u32, String)>,
    chosen: Option<(u64, u64)>,
}

impl RunRecording {
    /// Creates the .rrd file at `path` (truncating one that exists) and writes the
    /// cell's fixed geometry into it. `origin_ns` (CLOCK_MONOTONIC) is time zero.
    pub fn create(path: &Path, name: &str, geometry: &CellGeometry, limits: RecordingLimits, origin_ns: u64) -> Result<Self, RecordingError> {
        if path.extension().and_then(|e| e.to_str()) != Some("rrd") {
            return Err(RecordingError::NotRrd { path: path.to_path_buf() });
        }
        // `enabled`: the RERUN environment variable must not turn off a recording asked for.
        let rec = RecordingStreamBuilder::new(APPLICATION_ID)
            .recording_name(name)
            .enabled(true)
            .save(path)
            .map_err(|e| match e {
                // Rerun's message for this nests three deep; the file's error is what matters.
                RecordingStreamError::FileSink(FileSinkError::CreateFile { source, .. }) => RecordingError::Unwritable {
                    path: path.to_path_buf(),
                    source,
                },
                source => RecordingError::Create {
                    path: path.to_path_buf(),
                    source,
                },
            })?;
        Self::start(rec, Some(path.to_path_buf()), geometry, limits, origin_ns)
    }

    /// A recording kept in memory (what the viewer would read, for tests).
    pub fn in_memory(name: &str, geometry: &CellGeometry, limits: RecordingLimits, origin_ns: u64) -> Result<(Self, MemorySinkStorage), RecordingError> {
        let (rec, storage) = RecordingStreamBuilder::new(APPLICATION_ID)
            .recording_name(name)
            .enabled(true)
            .memory()
            .map_err(|source| RecordingError::Create {
                path: PathBuf::from("<memory>"),
                source,
            })?;
        Ok((Self::start(rec, None, geometry, limits, origin_ns)?, storage))
    }

    fn start(rec: RecordingStream, path: Option<PathBuf>, geometry: &CellGeometry, limits: RecordingLimits, origin_ns: u64) -> Result<Self, RecordingError> {
        rec.log_static(WORLD, &ViewCoordinates::RIGHT_HAND_Z_UP())?;
        for arm in ArmId::ALL {
            arms::log_arm_setup(&rec, arm, &geometry.world_from_base[arm.index()])?;
        }
        trial_records::log_trial_setup(&rec)?;
        Ok(Self {
            rec,
            path,
            origin_ns,
            camera: RateGate::new(limits.camera_period),
            fields: RateGate::new(limits.fields_period),
            candidates: RateGate::new(limits.candidates_period),
            arms: [RateGate::new(limits.arm_state_period); 2],
            limits,
            grasp_text: None,
            chosen: None,
        })
    }

    /// The file written, `<memory>` for a recording in memory.
    pub fn path(&self) -> &Path {
        self.path.as_deref().unwrap_or(Path::new("<memory>"))
    }

    fn at(&self, stamp_ns: u64) {
        let relative = stamp_ns as i128 - self.origin_ns as i128;
        self.rec.set_time(
            TIMELINE,
            TimeCell::from_duration_nanos(relative.clamp(i64::MIN as i128 + 1, i64::MAX as i128) as i64),
        );
    }

    /// A camera frame, if one is due. Returns whether it was logged.
    pub fn frame(&mut self, view: &FrameView<'_>) -> Result<bool, RecordingError> {
        let stamp = view.header.header.stamp_monotonic_ns;
        if !self.camera.admit(stamp) {
            return Ok(false);
        }
        self.at(stamp);
        camera::log_frame(&self.rec, view, self.limits.camera_downscale, self.limits.jpeg_quality)?;
        Ok(true)
    }

    /// The model's fields and crop, if due.
    pub fn fields(&mut self, header: &FieldsHeader, planes: &[f32]) -> Result<bool, RecordingError> {
        let stamp = header.header.stamp_monotonic_ns;
        if !self.fields.admit(stamp) {
            return Ok(false);
        }
        self.at(stamp);
        fields::log_fields(&self.rec, header, planes, self.limits.fields_max_side, self.limits.camera_downscale)?;
        Ok(true)
    }

    /// A candidate list, if due.
    pub fn candidates(&mut self, list: &GraspCandidates) -> Result<bool, RecordingError> {
        let stamp = list.header.stamp_monotonic_ns;
        if !self.candidates.admit(stamp) {
            return Ok(false);
        }
        self.at(stamp);
        grasps::log_candidates(&self.rec, list, self.limits.camera_downscale)?;
        Ok(true)
    }

    /// An arm state, if due for that arm.
    pub fn arm_state(&mut self, arm: ArmId, state: &ArmState) -> Result<bool, RecordingError> {
        let stamp = state.header.stamp_monotonic_ns;
        if !self.arms[arm.index()].admit(stamp) {
            return Ok(false);
        }
        self.at(stamp);
        arms::log_arm_state(&self.rec, arm, state)?;
        Ok(true)
    }

    /// The planner's grasp attempt: as text when it changes, and its chosen grasp
    /// once there is one.
    pub fn grasp_status(&mut self, status: &GraspAttemptStatus) -> Result<bool, RecordingError> {
        let state = status.validate()?;
        let text = (status.trial_id, status.state, status.detail.as_str().to_owned());
        let chosen = has_chosen_grasp(status).then_some((status.trial_id, status.trajectory_id));
        let new_text = self.grasp_text.as_ref() != Some(&text);
        let new_chosen = chosen.is_some() && self.chosen != chosen;
        if !new_text && !new_chosen {
            return Ok(false);
        }
        self.at(status.header.stamp_monotonic_ns);
        if new_text {
            let level = match state {
                GraspAttemptState::Failed => TextLogLevel::WARN,
                _ => TextLogLevel::INFO,
            };
            let line = format!("trial {}: grasp attempt {}: {}", status.trial_id, state.name(), text.2);
            self.rec.log(GRASP_STATUS, &TextLog::new(line).with_level(level))?;
            self.grasp_text = Some(text);
        }
        if new_chosen {
            grasps::log_chosen_grasp(&self.rec, status)?;
            self.chosen = chosen;
        }
        Ok(true)
    }

    /// A run log record appended at `stamp_ns` (CLOCK_MONOTONIC), if it is one the
    /// recording shows ([`trial_records::is_recorded`]).
    pub fn record(&mut self, stamp_ns: u64, record: &Value) -> Result<bool, RecordingError> {
        if !trial_records::is_recorded(record) {
            return Ok(false);
        }
        self.at(stamp_ns);
        trial_records::log_record(&self.rec, record)?;
        Ok(true)
    }

    /// Pushes what was logged to the file and says whether the writer still works:
    /// the stream drops data silently once its file writer has failed (disk full,
    /// I/O error), and this is where that shows. A flush that merely takes longer
    /// than `timeout` (a slow disk) is no failure.
    pub fn check(&self, timeout: Duration) -> Result<(), RecordingError> {
        match self.rec.flush_with_timeout(timeout) {
            Ok(()) | Err(SinkFlushError::Timeout) => Ok(()),
            Err(SinkFlushError::Failed { message }) => Err(RecordingError::Write {
                path: self.path().to_path_buf(),
                message,
            }),
        }
    }

    /// Flushes and closes the file (its footer written), waiting at most `timeout`.
    pub fn finish(self, timeout: Duration) -> Result<(), RecordingError> {
        let result = match self.rec.flush_with_timeout(timeout) {
            Ok(()) => Ok(()),
            Err(e) => Err(RecordingError::Write {
                path: self.path().to_path_buf(),
                message: e.to_string(),
            }),
        };
        drop(self.rec);
        result
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use cell_contract::transform_conversion::isometry_to_transform;
    use cell_contract::{
        split_payload_mut, ArmMode, CameraIntrinsics, FieldChannel, FrameHeader, FrameLayout, GraspCandidate, MessageHeader, MAX_FIELD_CHANNELS,
    };
    use nalgebra::{Translation3, UnitQuaternion};
    use rerun::log::{Chunk, LogMsg};
    use serde_json::json;

    use super::*;
    use crate::entity_paths;

    const MS: u64 = 1_000_000;
    const ORIGIN: u64 = 1_000 * MS;

    fn geometry() -> CellGeometry {
        CellGeometry {
            world_from_base: [Isometry3::translation(0.0, 0.45, 0.0), Isometry3::translation(0.0, -0.45, 0.0)],
        }
    }

    /// Rows per entity, split into (on the timeline, static), and the earliest `time`.
    #[derive(Debug, Default)]
    struct Logged {
        rows: usize,
        static_rows: usize,
        first_ns: Option<i64>,
    }

    fn logged(storage: &MemorySinkStorage) -> BTreeMap<String, Logged> {
        let mut out: BTreeMap<String, Logged> = BTreeMap::new();
        for msg in storage.take() {
            let LogMsg::ArrowMsg(_, arrow) = msg else { continue };
            let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
            let entry = out.entry(chunk.entity_path().to_string().trim_start_matches('/').to_owned()).or_default();
            if chunk.is_static() {
                entry.static_rows += chunk.num_rows();
            } else {
                entry.rows += chunk.num_rows();
                let time = chunk.timelines().get(&TIMELINE.into()).expect("every row on the time timeline");
                let first = time.times_raw().iter().copied().min();
                entry.first_ns = entry.first_ns.min(first).or(first);
            }
        }
        out
    }

    fn frame(stamp_ns: u64, sequence: u64) -> (FrameHeader, Vec<f32>) {
        let layout = FrameLayout::new(64, 48);
        let mut storage = vec![0f32; layout.payload_len().div_ceil(4)];
        {
            let payload: &mut [u8] = bytemuck::cast_slice_mut(&mut storage);
            let (rgb, depth) = split_payload_mut(&layout, &mut payload[..layout.payload_len()]);
            rgb.fill(90);
            depth.fill(1.1);
        }
        let mut header = FrameHeader::for_layout(layout, MessageHeader::new(sequence, stamp_ns));
        header.intrinsics = CameraIntrinsics {
            fx: 60.0,
            fy: 60.0,
            cx: 32.0,
            cy: 24.0,
        };
        (header, storage)
    }

    fn fields(stamp_ns: u64) -> (FieldsHeader, Vec<f32>) {
        let mut channels = [0; MAX_FIELD_CHANNELS];
        channels[0] = FieldChannel::Segmentation as u32;
        channels[1] = FieldChannel::Localization as u32;
        let header = FieldsHeader {
            header: MessageHeader::new(1, stamp_ns),
            frame_sequence: 1,
            crop: [8, 4, 56, 44],
            width: 16,
            height: 16,
            channel_count: 2,
            channels,
        };
        (header, vec![0.5; 2 * 16 * 16])
    }

    fn candidates(stamp_ns: u64) -> GraspCandidates {
        let pose = isometry_to_transform(&Isometry3::from_parts(Translation3::new(0.4, 0.0, 0.9), UnitQuaternion::identity()));
        let mut list = GraspCandidates::new(MessageHeader::new(1, stamp_ns), 1, stamp_ns);
        list.push(GraspCandidate::new([30.0, 20.0], 0.8, pose, pose, true));
        list
    }

    fn arm(stamp_ns: u64, mode: ArmMode) -> ArmState {
        let mut s = ArmState::zeroed();
        s.header = MessageHeader::new(stamp_ns / MS, stamp_ns);
        s.q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
        s.mode = mode as u32;
        s.force_tcp_n = [3.0, 4.0, 0.0];
        s
    }

    #[test]
    fn every_message_kind_lands_on_its_entity_within_the_limits() {
        let (mut r, storage) = RunRecording::in_memory("test", &geometry(), RecordingLimits::default(), ORIGIN).unwrap();
        // Three frames: the second comes too soon after the first.
        for (stamp, seq) in [(ORIGIN + 5 * MS, 1), (ORIGIN + 105 * MS, 2), (ORIGIN + 605 * MS, 3)] {
            let (header, storage) = frame(stamp, seq);
            let payload: &[u8] = bytemuck::cast_slice(&storage);
            let view = FrameView::new(&header, &payload[..header.layout().payload_len()]).unwrap();
            r.frame(&view).unwrap();
        }
        let (fh, planes) = fields(ORIGIN + 10 * MS);
        assert!(r.fields(&fh, &planes).unwrap());
        assert!(!r.fields(&fh, &planes).unwrap(), "a second set within the period");
        assert!(r.candidates(&candidates(ORIGIN + 20 * MS)).unwrap());
        // 100 ms of 1 kHz states per arm: five of each are kept. The right arm stretches.
        for t in 0..100 {
            r.arm_state(ArmId::Left, &arm(ORIGIN + t * MS, ArmMode::Holding)).unwrap();
            r.arm_state(ArmId::Right, &arm(ORIGIN + t * MS, ArmMode::Stretching)).unwrap();
        }
        let mut status = GraspAttemptStatus::new(MessageHeader::new(1, ORIGIN + 30 * MS), 1, GraspAttemptState::Running, "executing the grasp");
        assert!(r.grasp_status(&status).unwrap());
        assert!(!r.grasp_status(&status).unwrap(), "the same status again");
        status.trajectory_id = 7;
        status.header = MessageHeader::new(2, ORIGIN + 40 * MS);
        assert!(r.grasp_status(&status).unwrap(), "the chosen grasp");
        assert!(r
            .record(ORIGIN + 50 * MS, &json!({ "event": "step_start", "trial": 1, "step": "grasp" }))
            .unwrap());
        assert!(r
            .record(
                ORIGIN + 60 * MS,
                &json!({ "event": "stretch_sample", "trial": 1, "distance_m": 0.5, "force_n": [1.0, 2.0] })
            )
            .unwrap());
        assert!(!r.record(ORIGIN + 60 * MS, &json!({ "event": "candidates", "trial": 1 })).unwrap());
        r.check(Duration::from_secs(5)).unwrap();

        let logged = logged(&storage);
        let rows = |e: &str| logged.get(e).map_or(0, |l| l.rows);
        let left = |f: fn(ArmId) -> String| f(ArmId::Left);
        let right = |f: fn(ArmId) -> String| f(ArmId::Right);
        assert_eq!(rows(entity_paths::CAMERA_RGB), 2, "{logged:?}");
        assert_eq!(rows(entity_paths::CAMERA_DEPTH), 2);
        assert_eq!(rows(entity_paths::CAMERA), 4, "a pose and a pinhole per frame");
        assert_eq!(rows(&entity_paths::field(FieldChannel::Segmentation)), 1);
        assert_eq!(rows(&entity_paths::field(FieldChannel::Localization)), 1);
        assert_eq!(rows(&entity_paths::field(FieldChannel::CenterSin)), 0, "not a channel of these fields");
        assert_eq!(rows(entity_paths::CAMERA_CROP), 1);
        for e in [entity_paths::CANDIDATES, entity_paths::CANDIDATE_AXES, entity_paths::CAMERA_CANDIDATES] {
            assert_eq!(rows(e), 1, "{e}");
        }
        for e in [
            left(entity_paths::arm_joints),
            right(entity_paths::arm_joints),
            left(entity_paths::arm_links),
            right(entity_paths::arm_capsules),
        ] {
            assert_eq!(rows(&e), 5, "{e}");
        }
        assert_eq!(rows(&right(entity_paths::arm_force)), 5, "the stretching arm's force");
        assert_eq!(rows(&left(entity_paths::arm_force)), 0, "no force of a holding arm");
        assert_eq!(rows(entity_paths::GRASP_STATUS), 1);
        assert_eq!(rows(entity_paths::CHOSEN_GRASP), 2, "its pose and axes");
        assert_eq!(rows(entity_paths::TRIAL_STEPS), 1);
        assert_eq!(rows(entity_paths::STRETCH_DISTANCE), 1);
        assert_eq!(rows(entity_paths::STRETCH_FORCE), 1);
        for e in [entity_paths::WORLD.to_owned(), left(entity_paths::arm_base), right(entity_paths::arm_base)] {
            assert!(logged.get(&e).is_some_and(|l| l.static_rows > 0), "{e} static: {logged:?}");
        }
        // The timeline counts from the recording's origin.
        assert_eq!(logged[entity_paths::CAMERA_RGB].first_ns, Some(5 * MS as i64));
        assert_eq!(logged[&left(entity_paths::arm_joints)].first_ns, Some(0));
    }

    #[test]
    fn a_message_that_breaks_the_contract_is_refused_not_fatal() {
        let (mut r, _storage) = RunRecording::in_memory("test", &geometry(), RecordingLimits::default(), ORIGIN).unwrap();
        let mut state = arm(ORIGIN, ArmMode::Holding);
        state.q[3] = f64::NAN;
        let err = r.arm_state(ArmId::Left, &state).unwrap_err();
        assert!(!err.is_fatal() && err.to_string().contains("q"), "{err}");
        let (mut fh, planes) = fields(ORIGIN);
        fh.channel_count = 3;
        assert!(!r.fields(&fh, &planes).unwrap_err().is_fatal());
    }

    #[test]
    fn a_file_is_written_and_closed_and_bad_paths_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.rrd");
        let mut r = RunRecording::create(&path, "test", &geometry(), RecordingLimits::default(), ORIGIN).unwrap();
        r.arm_state(ArmId::Left, &arm(ORIGIN, ArmMode::Holding)).unwrap();
        r.finish(Duration::from_secs(5)).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert!(bytes.starts_with(b"RRF2") && bytes.len() > 1000, "{} bytes", bytes.len());

        let missing = dir.path().join("no/such/run.rrd");
        let err = RunRecording::create(&missing, "test", &geometry(), RecordingLimits::default(), ORIGIN)
            .err()
            .unwrap();
        assert!(
            err.is_fatal() && err.to_string() == format!("cannot write the recording {}: No such file or directory (os error 2)", missing.display()),
            "{err}"
        );
        let err = RunRecording::create(dir.path(), "test", &geometry(), RecordingLimits::default(), ORIGIN)
            .err()
            .unwrap();
        assert!(err.to_string().contains("ending in .rrd"), "{err}");
    }
}
