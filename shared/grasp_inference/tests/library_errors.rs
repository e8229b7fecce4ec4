//! A missing or unloadable ONNX Runtime library. A test binary of its own: this
//! process never loads the real library, so the failure paths are the first load.

use grasp_inference::library::find_with;
use grasp_inference::Runtime;

#[test]
fn a_missing_library_path_says_how_to_fix_it() {
    let err = Runtime::load(Some("/nonexistent/onnxruntime/libonnxruntime.so.1.32.0".as_ref())).unwrap_err().to_string();
    assert!(err.contains("/nonexistent/onnxruntime/libonnxruntime.so.1.32.0"), "{err}");
    assert!(err.contains("does not exist") && err.contains("training/run env-path"), "{err}");
}

#[test]
fn no_library_anywhere_says_how_to_fix_it() {
    let home = tempfile::tempdir().unwrap();
    let err = find_with(None, None, None, Some(home.path().into())).unwrap_err().to_string();
    assert!(err.contains("ONNX Runtime library not found") && err.contains("training/run env-path") && err.contains("ORT_DYLIB_PATH"), "{err}");
}

#[test]
fn a_file_that_is_not_a_library_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let fake = dir.path().join("libonnxruntime.so.1.32.0");
    std::fs::write(&fake, b"not an ELF file").unwrap();
    let err = Runtime::load(Some(&fake)).unwrap_err().to_string();
    assert!(err.contains("libonnxruntime.so.1.32.0") && err.contains("cannot load ONNX Runtime"), "{err}");
}
