//! The grasp model as the cell runs it, frame after frame: preprocessing, the dense
//! CeDiRNet, LocNet, peaks, candidates in image space. Everything per-frame lives in
//! buffers allocated at load; see the crate doc for what allocates.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::bound_model::BoundModel;
use crate::candidates::{decode, DroppedCandidate, GraspCandidate, Mapping};
use crate::card::{DenseCard, LocNetCard};
use crate::contract::{Variant, C_COS, C_SIN, MAX_CANDIDATES};
use crate::error::InferenceError;
use crate::image::{CropRect, DepthChannel, RgbImage};
use crate::locnet_input::LocNetInput;
use crate::peaks::PeakFinder;
use crate::preprocess::Preprocessor;
use crate::runtime::Runtime;
use crate::session::{open_session, SessionOptions};
use crate::session_check::check_session;

/// How the pipeline is built.
#[derive(Clone, Debug)]
pub struct PipelineOptions {
    pub session: SessionOptions,
    /// Peak threshold; `None`: the LocNet card's (0.01, SPEC §2).
    pub peak_threshold: Option<f32>,
    /// Candidates per frame, at most [`MAX_CANDIDATES`].
    pub max_candidates: usize,
    /// Renormalise the direction field to unit length also when LocNet runs at the
    /// dense size (it always is after a resize); on by default, as `cedirnet.evaluate`.
    pub renormalise_directions: bool,
    /// The camera image size, to reserve the preprocessing buffers for any crop of it
    /// at load (otherwise the first frame of each larger crop allocates).
    pub image_size: Option<(usize, usize)>,
}

impl Default for PipelineOptions {
    fn default() -> Self {
        PipelineOptions {
            session: SessionOptions::default(),
            peak_threshold: None,
            max_candidates: MAX_CANDIDATES,
            renormalise_directions: true,
            image_size: None,
        }
    }
}

/// Wall time of each stage of the last frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimings {
    pub preprocess: Duration,
    pub dense: Duration,
    pub locnet: Duration,
    pub decode: Duration,
}

impl StageTimings {
    pub fn total(&self) -> Duration {
        self.preprocess + self.dense + self.locnet + self.decode
    }
}

/// One frame's result; borrows the pipeline's buffers until the next frame.
#[derive(Clone, Copy, Debug)]
pub struct Detections<'a> {
    /// Best first, at most `max_candidates`.
    pub candidates: &'a [GraspCandidate],
    /// Peaks that gave no candidate, and why.
    pub dropped: &'a [DroppedCandidate],
    /// All peaks of the heat map (more than the candidates when over the limit).
    pub peaks_total: usize,
    /// Dense pixels whose direction was NaN (they entered LocNet as no direction).
    pub nan_direction_pixels: usize,
    /// LocNet heat pixels that were NaN (counted as 0).
    pub nan_heat_pixels: usize,
    pub variant: Variant,
    pub crop: CropRect,
    pub timings: StageTimings,
}

/// The loaded models and every buffer a frame needs.
pub struct GraspPipeline {
    dense_card: DenseCard,
    locnet_card: LocNetCard,
    dense: BoundModel,
    locnet: BoundModel,
    preprocessor: Preprocessor,
    locnet_input: LocNetInput,
    locnet_size: (usize, usize),
    peaks: PeakFinder,
    max_candidates: usize,
    candidates: Vec<GraspCandidate>,
    dropped: Vec<DroppedCandidate>,
    crop: Option<CropRect>,
    nan_direction_pixels: usize,
    timings: StageTimings,
}

impl GraspPipeline {
    /// Loads the dense model and LocNet (each with its card beside it), checks both
    /// against their cards and the contract, and allocates every per-frame buffer.
    pub fn load(runtime: &Runtime, dense: &Path, locnet: &Path, options: &PipelineOptions) -> Result<GraspPipeline, InferenceError> {
        if options.max_candidates == 0 || options.max_candidates > MAX_CANDIDATES {
            return Err(InferenceError::argument("max_candidates", format!("1..={MAX_CANDIDATES}"), options.max_candidates.to_string()));
        }
        if let Some(t) = options.peak_threshold.filter(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(InferenceError::argument("peak_threshold", "a finite threshold >= 0", t.to_string()));
        }
        let dense_card = DenseCard::read(dense)?;
        let locnet_card = LocNetCard::read(locnet)?;
        locnet_card.check_file(locnet)?;

        let dense_session = open_session(runtime, dense, &options.session)?;
        check_session(dense, &dense_card.path, &dense_session, &dense_card.input, &dense_card.output, false)?;
        let locnet_session = open_session(runtime, locnet, &options.session)?;
        check_session(locnet, &locnet_card.path, &locnet_session, &locnet_card.input, &locnet_card.output, locnet_card.dynamic)?;

        let (w, h) = (dense_card.output.width(), dense_card.output.height());
        let m = locnet_card.size_multiple;
        // A dynamic LocNet runs at the dense size when that size suits it; otherwise
        // (and for a fixed LocNet) at the card's size, with the field resized.
        let (lw, lh) = if locnet_card.dynamic && w % m == 0 && h % m == 0 {
            (w, h)
        } else {
            (locnet_card.input.width(), locnet_card.input.height())
        };
        tracing::info!(
            dense = %dense.display(),
            variant = dense_card.variant.name(),
            input = format!("{}x{}", dense_card.input.width(), dense_card.input.height()),
            locnet = %locnet.display(),
            locnet_size = format!("{lw}x{lh}"),
            resized = (lw, lh) != (w, h),
            provider = options.session.execution_provider.name(),
            "grasp model loaded"
        );

        let dense_model = BoundModel::new(dense, dense_session, &dense_card.input.name, dense_card.input.shape, &dense_card.output.name, dense_card.output.shape)?;
        let locnet_model = BoundModel::new(locnet, locnet_session, &locnet_card.input.name, [1, 2, lh, lw], &locnet_card.output.name, [1, 1, lh, lw])?;
        let mut preprocessor = Preprocessor::new(dense_card.input.width(), dense_card.input.height(), dense_card.mean, dense_card.std, dense_card.depth_input);
        if let Some((iw, ih)) = options.image_size {
            preprocessor.reserve_for_image(iw, ih);
        }
        let mut settings = locnet_card.peaks;
        if let Some(t) = options.peak_threshold {
            settings.threshold = t;
        }
        // Twice the candidates, so that peaks dropped for NaN leave room for the next.
        let keep = 2 * options.max_candidates;
        Ok(GraspPipeline {
            preprocessor,
            locnet_input: LocNetInput::new((w, h), (lw, lh), options.renormalise_directions),
            locnet_size: (lw, lh),
            peaks: PeakFinder::new(settings, lw, lh, keep),
            max_candidates: options.max_candidates,
            candidates: Vec::with_capacity(options.max_candidates),
            dropped: Vec::with_capacity(keep),
            crop: None,
            nan_direction_pixels: 0,
            timings: StageTimings::default(),
            dense_card,
            locnet_card,
            dense: dense_model,
            locnet: locnet_model,
        })
    }

    /// The whole frame: [`preprocess`](Self::preprocess), [`run_dense`](Self::run_dense),
    /// [`run_locnet`](Self::run_locnet), [`decode`](Self::decode).
    pub fn run(&mut self, image: &RgbImage<'_>, crop: CropRect) -> Result<Detections<'_>, InferenceError> {
        self.run_with_depth(image, None, crop)
    }

    /// [`run`](Self::run) with the RGB-D model's depth channel (ignored by an RGB model).
    pub fn run_with_depth(&mut self, image: &RgbImage<'_>, depth: Option<&DepthChannel<'_>>, crop: CropRect) -> Result<Detections<'_>, InferenceError> {
        self.preprocess_with_depth(image, depth, crop)?;
        self.run_dense()?;
        self.run_locnet()?;
        self.decode()
    }

    /// Crop, resize and normalise `image` into the dense model's input tensor.
    pub fn preprocess(&mut self, image: &RgbImage<'_>, crop: CropRect) -> Result<(), InferenceError> {
        self.preprocess_with_depth(image, None, crop)
    }

    /// [`preprocess`](Self::preprocess) with the RGB-D model's depth channel.
    pub fn preprocess_with_depth(&mut self, image: &RgbImage<'_>, depth: Option<&DepthChannel<'_>>, crop: CropRect) -> Result<(), InferenceError> {
        let t = Instant::now();
        self.crop = None;
        self.preprocessor.run(image, depth, crop, self.dense.input_mut())?;
        self.crop = Some(crop);
        self.timings.preprocess = t.elapsed();
        Ok(())
    }

    /// The dense model on the current input.
    pub fn run_dense(&mut self) -> Result<(), InferenceError> {
        let t = Instant::now();
        self.dense.run()?;
        self.timings.dense = t.elapsed();
        Ok(())
    }

    /// LocNet's input from the dense output (no ONNX Runtime call; part of
    /// [`run_locnet`](Self::run_locnet)).
    pub fn prepare_locnet_input(&mut self) -> Result<(), InferenceError> {
        let plane = self.dense_card.output.width() * self.dense_card.output.height();
        let nan = self.locnet_input.fill(self.dense.output(), self.locnet.input_mut());
        if nan == plane {
            let field = format!("{} / {}", self.dense_card.variant.channels()[C_SIN], self.dense_card.variant.channels()[C_COS]);
            return Err(InferenceError::AllNan { model: self.dense.path().to_path_buf(), field, pixels: plane });
        }
        if nan > 0 {
            tracing::warn!(model = %self.dense.path().display(), pixels = nan, "NaN in the direction field");
        }
        self.nan_direction_pixels = nan;
        Ok(())
    }

    /// LocNet on the current dense output.
    pub fn run_locnet(&mut self) -> Result<(), InferenceError> {
        let t = Instant::now();
        self.prepare_locnet_input()?;
        self.locnet.run()?;
        self.timings.locnet = t.elapsed();
        Ok(())
    }

    /// Peaks of the current heat map and their candidates.
    pub fn decode(&mut self) -> Result<Detections<'_>, InferenceError> {
        let t = Instant::now();
        let crop = self.crop.ok_or_else(|| InferenceError::argument("decode", "a preprocessed frame first", "none"))?;
        let heat = self.locnet.output();
        self.peaks.find(heat);
        let nan_heat = self.peaks.nan_pixels();
        if nan_heat == heat.len() {
            return Err(InferenceError::AllNan { model: self.locnet.path().to_path_buf(), field: "heat".into(), pixels: nan_heat });
        }
        let mapping = Mapping {
            variant: self.dense_card.variant,
            dense: (self.dense_card.output.width(), self.dense_card.output.height()),
            heat: self.locnet_size,
            crop,
        };
        self.candidates.clear();
        self.dropped.clear();
        decode(self.peaks.peaks(), self.dense.output(), &mapping, self.max_candidates, &mut self.candidates, &mut self.dropped);
        if let Some(first) = self.dropped.first() {
            // One line per frame, not per peak: a model NaN in one region would
            // otherwise flood the log at the frame rate.
            tracing::warn!(dropped = self.dropped.len(), first = %first.reason, "grasp candidates dropped");
        }
        self.timings.decode = t.elapsed();
        Ok(Detections {
            candidates: &self.candidates,
            dropped: &self.dropped,
            peaks_total: self.peaks.total(),
            nan_direction_pixels: self.nan_direction_pixels,
            nan_heat_pixels: nan_heat,
            variant: self.dense_card.variant,
            crop,
            timings: self.timings,
        })
    }

    pub fn dense_card(&self) -> &DenseCard {
        &self.dense_card
    }

    pub fn locnet_card(&self) -> &LocNetCard {
        &self.locnet_card
    }

    /// The size LocNet runs at, (W, H).
    pub fn locnet_input_size(&self) -> (usize, usize) {
        self.locnet_size
    }

    /// Whether the dense model takes the depth channel (RGB-D).
    pub fn needs_depth(&self) -> bool {
        self.dense_card.depth_input
    }

    /// The dense model's current input (3 or 4 x H x W).
    pub fn input_tensor(&self) -> &[f32] {
        self.dense.input()
    }

    /// The dense model's current output (N x H x W, channels as the card lists them).
    pub fn fields(&self) -> &[f32] {
        self.dense.output()
    }

    /// LocNet's current input (2 x H' x W': C_cos, C_sin).
    pub fn locnet_input(&self) -> &[f32] {
        self.locnet.input()
    }

    /// LocNet's current heat map (H' x W').
    pub fn heat(&self) -> &[f32] {
        self.locnet.output()
    }

    pub fn timings(&self) -> StageTimings {
        self.timings
    }
}
