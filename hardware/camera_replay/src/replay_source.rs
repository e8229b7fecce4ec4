use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::thread::JoinHandle;

use cell_contract::FrameLayout;
use crossbeam_channel::{bounded, Receiver, TryRecvError};
use icra_dataset::{list_samples, load_sample, ImageSource};

use crate::DecodedFrame;

#[derive(Debug, Clone)]
pub struct ReplayOptions {
    pub dir: PathBuf,
    pub looping: bool,
    /// Decoded frames are kept while they fit this budget, so a small dataset (the
    /// shared ten samples) is decoded once and then replayed from memory.
    pub cache_bytes: usize,
    pub fallback_depth_m: f64,
    pub layout: FrameLayout,
}

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("replay directory {dir}: {reason}")]
    Directory { dir: String, reason: String },
    #[error("replay directory {dir}: none of its {count} samples could be decoded; see the warnings above")]
    NothingDecodable { dir: String, count: usize },
}

/// A background loader feeding decoded samples in order, looping if asked.
pub struct ReplaySource {
    frames: Receiver<Result<Arc<DecodedFrame>, ReplayError>>,
    current: Option<Arc<DecodedFrame>>,
    finished: bool,
    _loader: JoinHandle<()>,
}

impl ReplaySource {
    pub fn open(options: ReplayOptions) -> Result<Self, ReplayError> {
        let dir_text = options.dir.display().to_string();
        let samples = list_samples(&options.dir)
            .map_err(|e| ReplayError::Directory { dir: dir_text.clone(), reason: e.to_string() })?;
        if samples.is_empty() {
            return Err(ReplayError::Directory {
                dir: dir_text,
                reason: "contains no sample directories (expected sample_*/observation_start/)".into(),
            });
        }
        tracing::info!(dir = %dir_text, samples = samples.len(), "replaying ICRA-format samples");
        let (sender, frames) = bounded(2);
        let loader = std::thread::Builder::new()
            .name("replay-loader".into())
            .spawn(move || run_loader(samples, options, sender))
            .map_err(|e| ReplayError::Directory { dir: dir_text, reason: format!("cannot start loader thread: {e}") })?;
        Ok(Self { frames, current: None, finished: false, _loader: loader })
    }

    /// The frame to publish now: the next decoded sample if the loader has one
    /// ready, otherwise the previous one again (a static scene re-captured), so
    /// the camera keeps its rate whatever the decoder does. `Ok(None)` until the
    /// first sample is decoded; `Err` when nothing at all can be decoded.
    pub fn next_frame(&mut self) -> Result<Option<(Arc<DecodedFrame>, bool)>, ReplayError> {
        if !self.finished {
            match self.frames.try_recv() {
                Ok(Ok(frame)) => {
                    self.current = Some(frame.clone());
                    return Ok(Some((frame, true)));
                }
                Ok(Err(e)) => return Err(e),
                Err(TryRecvError::Empty) => {}
                Err(TryRecvError::Disconnected) => self.finished = true,
            }
        }
        Ok(self.current.clone().map(|f| (f, false)))
    }

    /// True once a non-looping replay has sent its last sample.
    pub fn is_finished(&self) -> bool {
        self.finished
    }
}

fn run_loader(
    samples: Vec<PathBuf>,
    options: ReplayOptions,
    sender: crossbeam_channel::Sender<Result<Arc<DecodedFrame>, ReplayError>>,
) {
    let mut cache: Vec<Arc<DecodedFrame>> = Vec::new();
    let mut cached_bytes = 0usize;
    let mut cache_complete = true;
    loop {
        let mut decoded_any = false;
        for dir in &samples {
            let Some(frame) = decode_sample(dir, &options) else {
                continue;
            };
            decoded_any = true;
            if cached_bytes + frame.bytes() <= options.cache_bytes {
                cached_bytes += frame.bytes();
                cache.push(frame.clone());
            } else {
                cache_complete = false;
            }
            if sender.send(Ok(frame)).is_err() {
                return;
            }
        }
        if !decoded_any {
            let _ = sender.send(Err(ReplayError::NothingDecodable {
                dir: options.dir.display().to_string(),
                count: samples.len(),
            }));
            return;
        }
        if !options.looping {
            return;
        }
        if cache_complete {
            tracing::info!(frames = cache.len(), mb = cached_bytes / 1_000_000, "all samples cached; replaying from memory");
            loop {
                for frame in &cache {
                    if sender.send(Ok(frame.clone())).is_err() {
                        return;
                    }
                }
            }
        }
        cache.clear();
        cached_bytes = 0;
        cache_complete = true;
    }
}

/// A bad sample is skipped with a warning that names it; replay goes on.
fn decode_sample(dir: &Path, options: &ReplayOptions) -> Option<Arc<DecodedFrame>> {
    let sample = match load_sample(dir) {
        Ok(s) => s,
        Err(e) => {
            tracing::warn!(sample = %dir.display(), error = %e, "skipping sample");
            return None;
        }
    };
    match DecodedFrame::decode(&sample, options.layout, options.fallback_depth_m) {
        Ok(frame) => {
            if frame.image_source == ImageSource::FrontalGraspJpgWithOverlay {
                tracing::info!(sample = %sample.name, "no image_left.png: replaying grasp/frontal_image_grasp.jpg (it carries the annotation overlay)");
            }
            if frame.depth_source != cell_contract::DepthSource::Measured {
                tracing::info!(sample = %sample.name, source = ?frame.depth_source, "no depth_map.tiff: publishing a synthetic fronto-parallel depth plane");
            }
            Some(Arc::new(frame))
        }
        Err(e) => {
            tracing::warn!(sample = %dir.display(), error = %e, "skipping sample");
            None
        }
    }
}
