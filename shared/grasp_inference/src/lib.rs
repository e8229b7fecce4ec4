//! The grasp model of the cell (SPEC §2) on ONNX Runtime: the dense CeDiRNet
//! (6-DoF or 3-DoF, RGB or RGB-D) and LocNet, each validated against its model card
//! at load, preprocessing identical to the training package's, the peak rule and the
//! decoding into grasp candidates in full-image pixels. The RGB-D model's depth
//! channel, depth at the pixel and world-frame poses are `grasp_detection`'s, the
//! process around it `processes/inference`'s.
//!
//! ```no_run
//! use grasp_inference::{CropRect, GraspPipeline, PipelineOptions, RgbImage, Runtime};
//! # fn main() -> Result<(), grasp_inference::InferenceError> {
//! let runtime = Runtime::load(None)?; // explicit path, ORT_DYLIB_PATH, or the Python env
//! let mut model = GraspPipeline::load(&runtime, "models/dense.onnx".as_ref(), "models/locnet.onnx".as_ref(), &PipelineOptions::default())?;
//! # let (w, h, rgb) = (2208, 1242, vec![0u8; 2208 * 1242 * 3]);
//! let image = RgbImage::new(w, h, &rgb)?;
//! let detections = model.run(&image, CropRect::new(807, 149, 1415, 852))?;
//! for c in detections.candidates {
//!     println!("{:?} {} {:?}", c.pixel, c.confidence, c.euler);
//! }
//! # Ok(()) }
//! ```
//!
//! Allocation: after [`GraspPipeline::load`] (with `image_size` set, or once every
//! crop size has been seen), preprocessing, LocNet's input, peaks and decoding
//! allocate nothing; the two ONNX Runtime calls allocate a little on the Rust side
//! (`ort`'s binding and output bookkeeping: names, small vectors) and whatever
//! ONNX Runtime does inside, which is outside Rust's allocator. A test counts it.

mod bound_model;
mod candidates;
pub mod card;
mod card_json;
pub mod contract;
mod error;
mod image;
pub mod library;
mod locnet_input;
mod peaks;
mod pipeline;
mod preprocess;
mod resample;
mod runtime;
mod session;
mod session_check;

pub use candidates::{DropReason, DroppedCandidate, GraspCandidate};
pub use card::{card_path, DenseCard, LocNetCard, TensorCard};
pub use contract::{Variant, MAX_CANDIDATES};
pub use error::{CardMismatch, InferenceError};
pub use image::{CropRect, DepthChannel, RgbImage};
pub use library::{find_onnxruntime, FoundLibrary, ORT_DYLIB_PATH};
pub use peaks::{Peak, PeakFinder, PeakSettings};
pub use pipeline::{Detections, GraspPipeline, PipelineOptions, StageTimings};
pub use preprocess::Preprocessor;
pub use resample::pil_bilinear_resize;
pub use runtime::Runtime;
pub use session::{ExecutionProvider, SessionOptions};
