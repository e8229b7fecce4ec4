//! One ONNX model with its input and output tensors allocated once and bound to the
//! session (IoBinding), so a frame writes the input in place, ONNX Runtime writes the
//! output in place, and neither is allocated per frame.

use std::path::{Path, PathBuf};

use ort::memory::Allocator;
use ort::session::{IoBinding, Session};
use ort::value::Tensor;

use crate::error::InferenceError;

pub(crate) struct BoundModel {
    path: PathBuf,
    session: Session,
    binding: IoBinding,
    input_name: String,
    input: Tensor<f32>,
    output: Tensor<f32>,
}

impl BoundModel {
    pub fn new(
        path: &Path,
        session: Session,
        input_name: &str,
        input_shape: [usize; 4],
        output_name: &str,
        output_shape: [usize; 4],
    ) -> Result<BoundModel, InferenceError> {
        let run_err = |e: ort::Error| InferenceError::Run { model: path.to_path_buf(), message: e.to_string() };
        let allocator = Allocator::default();
        let mut input = Tensor::<f32>::new(&allocator, input_shape).map_err(run_err)?;
        input.extract_tensor_mut().1.fill(0.0);
        let mut output = Tensor::<f32>::new(&allocator, output_shape).map_err(run_err)?;
        let mut binding = session.create_binding().map_err(run_err)?;
        binding.bind_output(output_name, &mut output).map_err(run_err)?;
        Ok(BoundModel { path: path.to_path_buf(), session, binding, input_name: input_name.to_string(), input, output })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn input_mut(&mut self) -> &mut [f32] {
        self.input.extract_tensor_mut().1
    }

    pub fn input(&self) -> &[f32] {
        self.input.extract_tensor().1
    }

    pub fn output(&self) -> &[f32] {
        self.output.extract_tensor().1
    }

    /// Runs the model on the current input; the result is in [`output`](Self::output).
    pub fn run(&mut self) -> Result<(), InferenceError> {
        let run_err = |e: ort::Error| InferenceError::Run { model: self.path.clone(), message: e.to_string() };
        // Bound again every frame: for a CPU session the tensor is used in place, but a
        // CUDA session copies a host input to the device at binding time.
        self.binding.bind_input(self.input_name.as_str(), &self.input).map_err(run_err)?;
        let outputs = self.session.run_binding(&self.binding).map_err(run_err)?;
        drop(outputs);
        Ok(())
    }
}
