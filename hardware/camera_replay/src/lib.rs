//! The replay camera: ICRA 2024 sample directories played back as a live RGB-D
//! camera. Decoding (tens of ms per 2K PNG) runs on a loader thread, ahead of the
//! publishing loop, so the frame rate does not depend on the decoder.

mod decoded_frame;
mod replay_source;

pub use decoded_frame::DecodedFrame;
pub use replay_source::{ReplayError, ReplayOptions, ReplaySource};
