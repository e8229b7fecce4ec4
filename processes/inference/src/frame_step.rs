//! One turn of the frame loop: take the newest frame, detect, publish the fields and
//! the candidates. Every failure is reported and counted; none ends the process.

use cell_contract::{FieldsHeader, FrameView, MessageHeader, SequenceTracker, MAX_FIELD_CHANNELS};
use cell_ipc::{receive_newest_frame, CandidatesPublisher, FieldsPublisher, FrameSubscriber};
use grasp_detection::{candidates_message, field_channel_ids, CameraFrame, GraspDetector};

use crate::grasp_source::GraspSource;
use crate::progress::Progress;

pub struct FrameStep {
    pub source: GraspSource,
    pub candidates: CandidatesPublisher,
    /// The model's dense fields (none for the point-cloud policy).
    pub fields: Option<FieldsPublisher>,
    /// The camera size of the cell description; other frames are rejected.
    pub frame_size: (u32, u32),
    tracker: SequenceTracker,
    lists: u64,
    channels: [u32; MAX_FIELD_CHANNELS],
    channel_count: u32,
    /// LocNet's heat map rides along when it has the dense output's size.
    with_heat: bool,
}

impl FrameStep {
    pub fn new(source: GraspSource, candidates: CandidatesPublisher, fields: Option<FieldsPublisher>, frame_size: (u32, u32)) -> anyhow::Result<Self> {
        let (channels, channel_count, with_heat) = match &source {
            GraspSource::Model(detector) => {
                let with_heat = heat_rides_along(detector);
                let names = detector.pipeline().dense_card().variant.channels();
                let (channels, count) = field_channel_ids(names, with_heat).ok_or_else(|| anyhow::anyhow!("dense channels {names:?} have no inference/fields ids"))?;
                (channels, count, with_heat)
            }
            GraspSource::PointCloud(_) => ([0; MAX_FIELD_CHANNELS], 0, false),
        };
        Ok(FrameStep { source, candidates, fields, frame_size, tracker: SequenceTracker::default(), lists: 0, channels, channel_count, with_heat })
    }

    /// f32 values of one fields message; `None` when the source has no fields.
    pub fn fields_len(source: &GraspSource) -> Option<usize> {
        let GraspSource::Model(detector) = source else { return None };
        let card = &detector.pipeline().dense_card().output;
        Some((card.shape[1] + heat_rides_along(detector) as usize) * card.width() * card.height())
    }

    /// Takes the newest pending frame, if any, and runs it.
    pub fn run(&mut self, subscriber: &FrameSubscriber, progress: &Progress) {
        let newest = match receive_newest_frame(subscriber) {
            Ok(Some(n)) => n,
            Ok(None) => return,
            Err(e) => {
                tracing::warn!("{e}");
                return;
            }
        };
        Progress::add(&progress.received, newest.passed_over as u64 + 1);
        let view = match newest.view() {
            Ok(v) => v,
            Err(e) => return self.reject(progress, format!("frame rejected: {e}")),
        };
        let sequence = view.header.header.sequence;
        let missed = self.tracker.observe(sequence);
        Progress::add(&progress.skipped, missed);
        Progress::add(&progress.sequence_gaps, missed.saturating_sub(newest.passed_over as u64));
        progress.last_sequence.store(sequence, std::sync::atomic::Ordering::Relaxed);
        if missed > 0 {
            tracing::debug!(sequence, skipped = missed, passed_over = newest.passed_over, "took the newest frame");
        }
        let frame = match view.header.source.as_str() {
            "" => format!("frame {sequence}"),
            source => format!("frame {sequence} ({source})"),
        };
        let (w, h) = (view.header.width, view.header.height);
        if (w, h) != self.frame_size {
            let (ew, eh) = self.frame_size;
            return self.reject(progress, format!("{frame} is {w}x{h}: expected {ew}x{eh} (camera.width x camera.height)"));
        }
        progress.begin();
        let result = self.detect_and_publish(&view, progress);
        progress.end();
        if let Err(e) = result {
            self.reject(progress, format!("{frame}: {e:#}"));
        } else {
            Progress::add(&progress.published, 1);
        }
    }

    fn detect_and_publish(&mut self, view: &FrameView<'_>, progress: &Progress) -> anyhow::Result<()> {
        let frame = CameraFrame::from_view(view);
        let found = self.source.detect(&frame)?;
        let header = &view.header.header;
        if let Some(reason) = &found.nothing_because {
            let message = format!("frame {}: no grasp candidates: {reason}", header.sequence);
            tracing::warn!("{message}");
            progress.warn(message);
        }
        let list = candidates_message(found.candidates, MessageHeader::now(self.lists), header.sequence, header.stamp_monotonic_ns);
        let (crop, count, dropped, total_ms) = (found.crop, found.candidates.len(), found.dropped, found.total_ms);
        self.publish_fields(header.sequence, [crop.x0 as u32, crop.y0 as u32, crop.x1 as u32, crop.y1 as u32])?;
        self.candidates.send_copy(list).map_err(|e| anyhow::anyhow!("publishing inference/candidates: {e:?}"))?;
        self.lists += 1;
        tracing::debug!(sequence = header.sequence, candidates = count, dropped, total_ms, "frame detected");
        Ok(())
    }

    fn publish_fields(&mut self, frame_sequence: u64, crop: [u32; 4]) -> anyhow::Result<()> {
        let (GraspSource::Model(detector), Some(fields)) = (&self.source, &self.fields) else { return Ok(()) };
        let pipeline = detector.pipeline();
        let (dense, heat) = (pipeline.fields(), pipeline.heat());
        let len = dense.len() + if self.with_heat { heat.len() } else { 0 };
        let card = &pipeline.dense_card().output;
        let mut sample = fields.loan_slice_uninit(len).map_err(|e| anyhow::anyhow!("loaning an inference/fields sample: {e:?}"))?;
        *sample.user_header_mut() = FieldsHeader {
            header: MessageHeader::now(self.lists),
            frame_sequence,
            crop,
            width: card.width() as u32,
            height: card.height() as u32,
            channel_count: self.channel_count,
            channels: self.channels,
        };
        let n = dense.len();
        let sample = sample.write_from_fn(|i| if i < n { dense[i] } else { heat[i - n] });
        sample.send().map_err(|e| anyhow::anyhow!("publishing inference/fields: {e:?}"))?;
        Ok(())
    }

    fn reject(&mut self, progress: &Progress, message: String) {
        Progress::add(&progress.rejected, 1);
        tracing::warn!("{message}");
        progress.warn(message);
    }
}

/// LocNet's heat map goes out with the dense fields when it has their size (a plane
/// of the same message); a LocNet run at another size keeps it to itself.
fn heat_rides_along(detector: &GraspDetector) -> bool {
    let card = &detector.pipeline().dense_card().output;
    detector.pipeline().locnet_input_size() == (card.width(), card.height())
}
