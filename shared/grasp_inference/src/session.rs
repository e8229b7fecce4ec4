//! Opening an ONNX Runtime session on a model file with the chosen execution provider.

use std::path::Path;

use ort::ep::ExecutionProvider as _;
use ort::session::Session;

use crate::error::InferenceError;
use crate::runtime::Runtime;

/// Where the models run. CPU is the default; CUDA and TensorRT need an ONNX Runtime
/// built with them (the PyPI `onnxruntime` wheel of the Python environment is
/// CPU-only; `onnxruntime-gpu` ships them) and fail at load, never silently on CPU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ExecutionProvider {
    #[default]
    Cpu,
    Cuda { device_id: i32 },
    /// TensorRT, with CUDA for the operators TensorRT does not take.
    TensorRt { device_id: i32 },
}

impl ExecutionProvider {
    pub fn name(&self) -> &'static str {
        match self {
            ExecutionProvider::Cpu => "CPU",
            ExecutionProvider::Cuda { .. } => "CUDA",
            ExecutionProvider::TensorRt { .. } => "TensorRT",
        }
    }
}

impl std::str::FromStr for ExecutionProvider {
    type Err = InferenceError;

    /// `cpu`, `cuda`, `cuda:1`, `tensorrt`, `tensorrt:0`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (name, device) = s.split_once(':').unwrap_or((s, "0"));
        let device_id: i32 = device
            .parse()
            .map_err(|_| InferenceError::argument("execution provider", "a device number after `:`", s))?;
        match name.to_ascii_lowercase().as_str() {
            "cpu" => Ok(ExecutionProvider::Cpu),
            "cuda" => Ok(ExecutionProvider::Cuda { device_id }),
            "tensorrt" | "trt" => Ok(ExecutionProvider::TensorRt { device_id }),
            _ => Err(InferenceError::argument("execution provider", "cpu, cuda[:N] or tensorrt[:N]", s)),
        }
    }
}

/// How the sessions are built.
#[derive(Clone, Debug, Default)]
pub struct SessionOptions {
    pub execution_provider: ExecutionProvider,
    /// Threads within one operator; `None`: ONNX Runtime's default (one per core).
    pub intra_threads: Option<usize>,
}

/// A session on `path`. A missing file or one ONNX Runtime cannot parse is an error
/// naming the file.
pub(crate) fn open_session(runtime: &Runtime, path: &Path, options: &SessionOptions) -> Result<Session, InferenceError> {
    if !path.is_file() {
        return Err(InferenceError::MissingFile { path: path.to_path_buf(), what: "ONNX model".into() });
    }
    let runtime_error = |e: ort::Error<ort::session::builder::SessionBuilder>| InferenceError::Runtime { message: e.to_string() };
    let mut builder = Session::builder(runtime.environment()).map_err(|e| InferenceError::Runtime { message: e.to_string() })?;
    if let Some(threads) = options.intra_threads {
        builder = builder.with_intra_threads(threads).map_err(runtime_error)?;
    }
    builder = with_provider(builder, options.execution_provider, runtime)?;
    builder
        .commit_from_file(path)
        .map_err(|e| InferenceError::CorruptModel { path: path.to_path_buf(), message: e.to_string() })
}

fn with_provider(
    builder: ort::session::builder::SessionBuilder,
    provider: ExecutionProvider,
    runtime: &Runtime,
) -> Result<ort::session::builder::SessionBuilder, InferenceError> {
    let fail = |message: String| InferenceError::ExecutionProvider { provider: provider.name().into(), message };
    let not_built = |name: &str| {
        fail(format!(
            "the ONNX Runtime library {} was built without {name} (the PyPI `onnxruntime` wheel is CPU-only; \
             point ORT_DYLIB_PATH at the library of `onnxruntime-gpu`, or use the CPU provider)",
            runtime.library().display()
        ))
    };
    let dispatch = match provider {
        ExecutionProvider::Cpu => return Ok(builder),
        ExecutionProvider::Cuda { device_id } => {
            if !ort::ep::CUDA::is_available().map_err(|e| fail(e.to_string()))? {
                return Err(not_built("CUDA"));
            }
            vec![ort::ep::CUDA::default().with_device_id(device_id).build().error_on_failure()]
        }
        ExecutionProvider::TensorRt { device_id } => {
            if !ort::ep::TensorRT::is_available().map_err(|e| fail(e.to_string()))? {
                return Err(not_built("TensorRT"));
            }
            vec![
                ort::ep::TensorRT::default().with_device_id(device_id).build().error_on_failure(),
                ort::ep::CUDA::default().with_device_id(device_id).build(),
            ]
        }
    };
    // `error_on_failure`: a GPU that is absent or a CUDA library that does not load is
    // an error at start, not a silent fall-back to the CPU at a tenth of the speed.
    builder.with_execution_providers(dispatch).map_err(|e| fail(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn providers_parse() {
        assert_eq!("cpu".parse::<ExecutionProvider>().unwrap(), ExecutionProvider::Cpu);
        assert_eq!("CUDA:1".parse::<ExecutionProvider>().unwrap(), ExecutionProvider::Cuda { device_id: 1 });
        assert_eq!("tensorrt".parse::<ExecutionProvider>().unwrap(), ExecutionProvider::TensorRt { device_id: 0 });
        let err = "vulkan".parse::<ExecutionProvider>().unwrap_err().to_string();
        assert!(err.contains("vulkan") && err.contains("cpu, cuda"), "{err}");
    }
}
