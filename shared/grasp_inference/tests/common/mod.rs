//! Fixtures of `tests/fixtures` (written by `make_fixtures.py`) and the runtime.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use grasp_inference::Runtime;
use serde_json::Value;

pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// The real sample image of `shared/data` (read-only material every checkout has).
pub fn real_image_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/icra2024/sample_000005/observation_start/image_left.png")
}

/// ONNX Runtime as the cell finds it (`ORT_DYLIB_PATH` or the Python environment).
pub fn runtime() -> Runtime {
    static RUNTIME: OnceLock<Runtime> = OnceLock::new();
    RUNTIME.get_or_init(|| Runtime::load(None).unwrap_or_else(|e| panic!("{e}"))).clone()
}

pub fn reference() -> &'static Value {
    static REFERENCE: OnceLock<Value> = OnceLock::new();
    REFERENCE.get_or_init(|| serde_json::from_str(&std::fs::read_to_string(fixture("reference.json")).unwrap()).unwrap())
}

/// An RGB8 PNG as (width, height, bytes).
pub fn load_png(path: &Path) -> (usize, usize, Vec<u8>) {
    let image = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).into_rgb8();
    (image.width() as usize, image.height() as usize, image.into_raw())
}

pub fn usizes(v: &Value) -> Vec<usize> {
    v.as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as usize).collect()
}

pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// Copies the fixture `model` (and its card) into `dir`, returning the copy's path.
pub fn copy_model(model: &str, dir: &Path) -> PathBuf {
    let card = grasp_inference::card_path(Path::new(model));
    std::fs::copy(fixture(model), dir.join(model)).unwrap();
    std::fs::copy(fixture(card.to_str().unwrap()), dir.join(&card)).unwrap();
    dir.join(model)
}

/// Rewrites the card of `model` (a copy in a temporary folder) with `edit`.
pub fn edit_card(model: &Path, edit: impl FnOnce(&mut Value)) {
    let path = grasp_inference::card_path(model);
    let mut card: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut card);
    std::fs::write(&path, serde_json::to_string_pretty(&card).unwrap()).unwrap();
}
