//! The shipped cell description copied into a test's directory, its relative paths
//! (models, replay samples) made absolute so they still resolve there.

use std::path::{Path, PathBuf};

/// `rt_config/cell.toml` with `edit` applied, written to `dir/cell.toml`.
pub fn shipped_config(dir: &Path, edit: impl FnOnce(String) -> String) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let absolute = |p: &str| format!("{:?}", root.join(p).display().to_string());
    let text = std::fs::read_to_string(root.join("rt_config/cell.toml"))
        .expect("rt_config/cell.toml")
        .replacen("\"../models/cedirnet_atto_synthetic.onnx\"", &absolute("models/cedirnet_atto_synthetic.onnx"), 1)
        .replacen("\"../models/locnet.onnx\"", &absolute("models/locnet.onnx"), 1)
        .replacen("\"../../shared/data/icra2024\"", &absolute("../shared/data/icra2024"), 1);
    let path = dir.join("cell.toml");
    std::fs::write(&path, edit(text)).expect("writing the test config");
    path
}

/// libfranka's 20 lost commands in a row is a ~20 ms stall of the loop; this shared
/// non-RT VM stalls that long now and then, more so while the grasp model runs
/// (SPEC §6). Tests of what the cell does, not of the reflex, allow more.
pub fn tolerate_vm_stalls(text: String) -> String {
    text.replacen("max_consecutive_lost = 20", "max_consecutive_lost = 200", 1)
}

/// Trials that start with the cloth held by the left arm at `q_default`, the
/// camera replaying the shared samples from the start (no steps i-ii): for tests of
/// what the cell does with the replayed real frames.
pub fn replay_camera(text: String) -> String {
    let text = text.replacen("\nsource = \"sim\"", "\nsource = \"replay\"", 1);
    let at = text.find("[trial.pick]").expect("[trial.pick] in the shipped config");
    let (head, tail) = text.split_at(at);
    format!("{head}{}", tail.replacen("\nenabled = true\n", "\nenabled = false\n", 1))
}

/// The frame service's QoS as `rt_config/cell.toml` sets it: a test port that
/// creates the service first must not make it smaller than the cell's processes ask.
pub fn shipped_frame_qos() -> cell_contract::qos::ServiceQos {
    let loaded = cell_config::load_embedded_default().expect("the embedded default config");
    let f = &loaded.config.qos.frame;
    cell_contract::qos::ServiceQos::frame(f.max_subscribers as usize, f.subscriber_buffer as usize)
}
