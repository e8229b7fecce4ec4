//! Models and cards that must not load, each with a message that names the file, the
//! field, what was found and what was expected; and NaN outputs, which must not panic.

mod common;

use std::path::{Path, PathBuf};

use common::{copy_model, edit_card, fixture, load_png, runtime};
use grasp_inference::{CropRect, ExecutionProvider, GraspPipeline, InferenceError, PipelineOptions, RgbImage, SessionOptions};
use serde_json::json;

fn load(dense: &Path, locnet: &Path) -> Result<GraspPipeline, InferenceError> {
    GraspPipeline::load(&runtime(), dense, locnet, &PipelineOptions::default())
}

/// The error of loading with the dense copy edited by `edit`.
fn dense_error(edit: impl FnOnce(&mut serde_json::Value)) -> (PathBuf, String) {
    let dir = tempfile::tempdir().unwrap();
    let dense = copy_model("dense_6dof.onnx", dir.path());
    edit_card(&dense, edit);
    let err = load(&dense, &fixture("locnet.onnx")).err().expect("must not load").to_string();
    (dense, err)
}

fn assert_mentions(err: &str, parts: &[&str]) {
    eprintln!("{err}");
    for p in parts {
        assert!(err.contains(p), "`{p}` missing in: {err}");
    }
}

#[test]
fn output_name_differs_from_the_model() {
    let (dense, err) = dense_error(|c| c["outputs"][0]["name"] = json!("heat_map"));
    assert_mentions(&err, &[dense.to_str().unwrap(), "dense_6dof.card.json", "output name", "`fields`", "`heat_map`", "outputs[0].name"]);
}

#[test]
fn input_name_differs_from_the_model() {
    let (_, err) = dense_error(|c| c["inputs"][0]["name"] = json!("rgb"));
    assert_mentions(&err, &["input name", "is `image`", "says `rgb`", "inputs[0].name"]);
}

#[test]
fn wrong_channel_list() {
    let (_, err) = dense_error(|c| c["outputs"][0]["channels"] = json!(["C_cos", "C_sin", "R", "S", "Dx_sin", "Dx_cos", "Dy_sin", "Dy_cos", "Dz_sin", "Dz_cos"]));
    assert_mentions(&err, &["dense_6dof.card.json", "outputs[0].channels", "expected [\"C_sin\", \"C_cos\"", "found [\"C_cos\",\"C_sin\"", "6dof"]);
    // A 3-DoF list on a card that says 6dof.
    let (_, err) = dense_error(|c| c["outputs"][0]["channels"] = json!(["C_sin", "C_cos", "R", "S", "Dz_sin", "Dz_cos"]));
    assert_mentions(&err, &["outputs[0].channels", "6dof layout"]);
}

#[test]
fn card_shape_differs_from_the_model() {
    let (_, err) = dense_error(|c| {
        c["inputs"][0]["shape"] = json!([1, 3, 64, 64]);
        c["outputs"][0]["shape"] = json!([1, 10, 64, 64]);
    });
    assert_mentions(&err, &["input `image` shape", "is [1, 3, 48, 64]", "says [1, 3, 64, 64]", "inputs[0].shape"]);
}

#[test]
fn dtype_variant_and_kind_are_checked() {
    let (_, err) = dense_error(|c| c["inputs"][0]["dtype"] = json!("float16"));
    assert_mentions(&err, &["inputs[0].dtype", "expected \"float32\"", "found \"float16\""]);
    let (_, err) = dense_error(|c| c["variant"] = json!("5dof"));
    assert_mentions(&err, &["`variant`", "\"6dof\" or \"3dof\"", "\"5dof\""]);
    let (_, err) = dense_error(|c| c["model"] = json!("locnet"));
    assert_mentions(&err, &["`model`", "expected \"cedirnet\"", "found \"locnet\""]);
    let (_, err) = dense_error(|c| c["file"] = json!("other.onnx"));
    assert_mentions(&err, &["`file`", "\"dense_6dof.onnx\"", "\"other.onnx\""]);
    let (_, err) = dense_error(|c| c["inputs"][0]["normalisation"]["std"] = json!([0.229, 0.0, 0.225]));
    assert_mentions(&err, &["inputs[0].normalisation.std[1]", "positive", "found 0.0"]);
    let (_, err) = dense_error(|c| {
        c["inputs"][0]["channels"] = json!(["R", "G", "B", "D"]);
        c["inputs"][0]["shape"] = json!([1, 4, 48, 64]);
    });
    // An RGB-D card on an RGB model: the session says what differs.
    assert_mentions(&err, &["input `image` shape is [1, 3, 48, 64]", "says [1, 4, 48, 64]", "inputs[0].shape"]);
    let (_, err) = dense_error(|c| c["inputs"][0]["channels"] = json!(["R", "G", "B", "D"]));
    assert_mentions(&err, &["inputs[0].shape", "[1, 4, H, W]"]);
    let (_, err) = dense_error(|c| c["inputs"][0]["channels"] = json!(["B", "G", "R"]));
    assert_mentions(&err, &["inputs[0].channels", "R, G, B, D"]);
}

#[test]
fn missing_and_invalid_cards() {
    let dir = tempfile::tempdir().unwrap();
    let dense = copy_model("dense_6dof.onnx", dir.path());
    std::fs::remove_file(grasp_inference::card_path(&dense)).unwrap();
    let err = load(&dense, &fixture("locnet.onnx")).err().unwrap().to_string();
    assert_mentions(&err, &["dense_6dof.card.json", "file is missing", "model card of"]);
    std::fs::write(grasp_inference::card_path(&dense), "{\"model\": ").unwrap();
    let err = load(&dense, &fixture("locnet.onnx")).err().unwrap().to_string();
    assert_mentions(&err, &["dense_6dof.card.json", "not valid JSON"]);
}

#[test]
fn corrupt_model_file() {
    let dir = tempfile::tempdir().unwrap();
    let dense = copy_model("dense_6dof.onnx", dir.path());
    let bytes = std::fs::read(&dense).unwrap();
    std::fs::write(&dense, &bytes[..bytes.len() / 3]).unwrap();
    let err = load(&dense, &fixture("locnet.onnx")).err().unwrap().to_string();
    assert_mentions(&err, &[dense.to_str().unwrap(), "not a loadable ONNX model"]);
    std::fs::write(&dense, b"not a model at all").unwrap();
    let err = load(&dense, &fixture("locnet.onnx")).err().unwrap().to_string();
    assert_mentions(&err, &[dense.to_str().unwrap(), "not a loadable ONNX model"]);
    let err = load(&dir.path().join("absent.onnx"), &fixture("locnet.onnx")).err().unwrap().to_string();
    assert_mentions(&err, &["absent.card.json", "file is missing"]);
}

#[test]
fn locnet_channel_order_size_and_dynamic_axes() {
    let dir = tempfile::tempdir().unwrap();
    let locnet = copy_model("locnet.onnx", dir.path());
    edit_card(&locnet, |c| c["inputs"][0]["channels"] = json!(["C_sin", "C_cos"]));
    let err = load(&fixture("dense_6dof.onnx"), &locnet).err().unwrap().to_string();
    assert_mentions(&err, &["locnet.card.json", "inputs[0].channels", "C_cos first", "found [\"C_sin\",\"C_cos\"]"]);

    // The dynamic card beside a fixed-size model of the same name.
    let dir = tempfile::tempdir().unwrap();
    let locnet = copy_model("locnet.onnx", dir.path());
    std::fs::copy(fixture("locnet_fixed32.onnx"), &locnet).unwrap();
    let err = load(&fixture("dense_6dof.onnx"), &locnet).err().unwrap().to_string();
    assert_mentions(&err, &["file size", "58940 bytes", "58962 bytes", "file_bytes"]);
    edit_card(&locnet, |c| c.as_object_mut().unwrap().remove("file_bytes").map(drop).unwrap_or(()));
    let err = load(&fixture("dense_6dof.onnx"), &locnet).err().unwrap().to_string();
    assert_mentions(&err, &["input `fields` shape", "is [1, 2, 32, 32]", "[1, 2, ?, ?] (H and W dynamic)"]);

    let dir = tempfile::tempdir().unwrap();
    let locnet = copy_model("locnet.onnx", dir.path());
    edit_card(&locnet, |c| c["outputs"][0]["dynamic_axes"] = json!({"3": "width"}));
    let err = load(&fixture("dense_6dof.onnx"), &locnet).err().unwrap().to_string();
    assert_mentions(&err, &["outputs[0].dynamic_axes", "{\"3\":\"width\"}"]);
}

#[test]
fn an_unavailable_gpu_provider_is_an_error_not_a_silent_cpu_run() {
    let options = PipelineOptions {
        session: SessionOptions { execution_provider: ExecutionProvider::Cuda { device_id: 0 }, intra_threads: Some(1) },
        ..Default::default()
    };
    match GraspPipeline::load(&runtime(), &fixture("dense_6dof.onnx"), &fixture("locnet.onnx"), &options) {
        // An ONNX Runtime with CUDA and a GPU: nothing to check here.
        Ok(_) => {}
        Err(e) => assert_mentions(&e.to_string(), &["execution provider CUDA", "ORT_DYLIB_PATH"]),
    }
}

#[test]
fn nan_orientation_drops_candidates_with_a_reason_and_all_nan_is_an_error() {
    let (w, h, rgb) = load_png(&fixture("image.png"));
    let image = RgbImage::new(w, h, &rgb).unwrap();
    let crop = CropRect::new(37, 21, 201, 170);
    let mut model = load(&fixture("dense_nan.onnx"), &fixture("locnet.onnx")).unwrap();
    let d = model.run(&image, crop).unwrap();
    // Dy_sin is NaN for model x < 32: those peaks are dropped, the others kept.
    assert!(!d.candidates.is_empty() && !d.dropped.is_empty(), "{d:#?}");
    assert!(d.candidates.iter().all(|c| c.model_pixel[0] >= 32.0), "{:#?}", d.candidates);
    for dropped in d.dropped {
        assert!(dropped.heat_pixel[0] < 32);
        assert!(dropped.reason.to_string().starts_with("Dy_sin is NaN at model pixel"), "{}", dropped.reason);
    }
    assert_eq!(d.candidates.len() + d.dropped.len(), d.peaks_total);

    let mut model = load(&fixture("dense_all_nan.onnx"), &fixture("locnet.onnx")).unwrap();
    let err = model.run(&image, crop).expect_err("all-NaN fields are an error").to_string();
    assert_mentions(&err, &["dense_all_nan.onnx", "C_sin / C_cos", "NaN everywhere"]);
}

#[test]
fn the_rgbd_model_needs_its_depth_channel_at_the_image_size() {
    let mut model = load(&fixture("dense_rgbd_6dof.onnx"), &fixture("locnet.onnx")).unwrap();
    assert!(model.needs_depth());
    let (w, h, rgb) = load_png(&fixture("image.png"));
    let image = RgbImage::new(w, h, &rgb).unwrap();
    let err = model.run(&image, CropRect::full(w, h)).err().unwrap().to_string();
    assert_mentions(&err, &["depth channel", "R, G, B, D", "none"]);
    let small = vec![0.0f32; 10 * 10];
    let depth = grasp_inference::DepthChannel::new(10, 10, &small).unwrap();
    let err = model.run_with_depth(&image, Some(&depth), CropRect::full(w, h)).err().unwrap().to_string();
    assert_mentions(&err, &["depth channel", "240 x 180", "10 x 10"]);
    assert!(grasp_inference::DepthChannel::new(10, 10, &small[..99]).is_err());
}
