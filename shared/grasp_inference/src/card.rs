//! Model cards (`NAME.onnx` -> `NAME.card.json`, written by `cedirnet.export` and
//! `cedirnet.train_locnet`): what each model takes and gives, checked against the
//! contract of SPEC §2 before any session exists.

use std::path::{Path, PathBuf};

use crate::card_json::{At, CardDoc};
use crate::contract::{self, Variant, LOCNET_INPUT_CHANNELS, RGBD_CHANNELS, RGB_CHANNELS};
use crate::error::{CardMismatch, InferenceError};
use crate::peaks::PeakSettings;

/// `dir/name.onnx` -> `dir/name.card.json` (as `cedirnet.onnx_export.card_path`).
pub fn card_path(model: &Path) -> PathBuf {
    let name = model.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if name.ends_with(".card.json") {
        return model.to_path_buf();
    }
    let stem = model.file_stem().and_then(|s| s.to_str()).filter(|_| model.extension().is_some()).unwrap_or(name);
    model.with_file_name(format!("{stem}.card.json"))
}

/// One input or output as the card describes it (NCHW, batch 1).
#[derive(Clone, Debug, PartialEq)]
pub struct TensorCard {
    pub name: String,
    pub shape: [usize; 4],
    /// Channel names; empty where the card lists none (LocNet's heat).
    pub channels: Vec<String>,
    /// Card field of this tensor (`inputs[0]`), for messages.
    pub field: String,
}

impl TensorCard {
    pub fn height(&self) -> usize {
        self.shape[2]
    }
    pub fn width(&self) -> usize {
        self.shape[3]
    }
}

/// The dense CeDiRNet model's card.
#[derive(Clone, Debug)]
pub struct DenseCard {
    pub path: PathBuf,
    pub variant: Variant,
    pub input: TensorCard,
    /// ImageNet normalisation of R, G, B after /255.
    pub mean: [f32; 3],
    pub std: [f32; 3],
    /// The RGB-D variant: a fourth input channel, the depth encoding of SPEC §2.
    pub depth_input: bool,
    pub output: TensorCard,
}

/// LocNet's card.
#[derive(Clone, Debug)]
pub struct LocNetCard {
    pub path: PathBuf,
    pub input: TensorCard,
    pub output: TensorCard,
    /// H and W are free (`dynamic_axes`); `input.shape` is then the traced size.
    pub dynamic: bool,
    /// H and W must be multiples of this (16 for the architecture of SPEC §2).
    pub size_multiple: usize,
    pub peaks: PeakSettings,
    /// Size of the model file the card was written for, when it says.
    pub file_bytes: Option<u64>,
}

impl DenseCard {
    /// Reads and checks the card of the dense model at `model`.
    pub fn read(model: &Path) -> Result<DenseCard, InferenceError> {
        let doc = CardDoc::read(&card_path(model), &format!("model card of {}", model.display()))?;
        let root = doc.at();
        check_header(&root, model, "cedirnet")?;
        let variant_at = root.key("variant", "\"6dof\" or \"3dof\"")?;
        let variant = Variant::parse(variant_at.str()?).ok_or_else(|| variant_at.invalid("\"6dof\" or \"3dof\""))?;

        let input_at = single(&root, "inputs")?;
        let input = tensor(&input_at)?;
        let depth_input = input.channels == RGBD_CHANNELS;
        if depth_input {
            expect_channels(&input_at, &input, &RGBD_CHANNELS, "the RGB-D input of SPEC §2")?;
        } else {
            expect_channels(&input_at, &input, &RGB_CHANNELS, "the RGB input of SPEC §2, or R, G, B, D")?;
        }
        let norm = input_at.key("normalisation", "{\"mean\": [r, g, b], \"std\": [r, g, b]}")?;
        let mean = triple(&norm.key("mean", "3 numbers (R, G, B)")?, false)?;
        let std = triple(&norm.key("std", "3 numbers (R, G, B)")?, true)?;

        let output_at = single(&root, "outputs")?;
        let output = tensor(&output_at)?;
        expect_channels(&output_at, &output, variant.channels(), &format!("the {} layout of SPEC §2", variant.name()))?;
        if output.shape[2..] != input.shape[2..] {
            return Err(InferenceError::invalid(
                &doc.path,
                &format!("{}.shape", output.field),
                format!("H, W of the input ({} x {}): the fields are at the input's size", input.height(), input.width()),
                format!("{:?}", output.shape),
            ));
        }
        Ok(DenseCard { path: doc.path, variant, input, mean, std, depth_input, output })
    }
}

impl LocNetCard {
    /// Reads and checks the card of the LocNet model at `model`.
    pub fn read(model: &Path) -> Result<LocNetCard, InferenceError> {
        let doc = CardDoc::read(&card_path(model), &format!("model card of {}", model.display()))?;
        let root = doc.at();
        check_header(&root, model, "locnet")?;
        let input_at = single(&root, "inputs")?;
        let input = tensor(&input_at)?;
        expect_channels(&input_at, &input, &LOCNET_INPUT_CHANNELS, "LocNet's input of SPEC §2 (C_cos first)")?;
        let output_at = single(&root, "outputs")?;
        let output = tensor(&output_at)?;
        if output.shape[1] != 1 {
            return Err(InferenceError::invalid(&doc.path, &format!("{}.shape", output.field), "[1, 1, H, W] (one heat map)", format!("{:?}", output.shape)));
        }
        let dynamic = dynamic_hw(&input_at)?;
        if dynamic_hw(&output_at)? != dynamic {
            return Err(InferenceError::invalid(
                &doc.path,
                &format!("{}.dynamic_axes", output.field),
                format!("the same as `{}.dynamic_axes` (H and W {})", input.field, if dynamic { "dynamic" } else { "fixed" }),
                output_at.opt_key("dynamic_axes").map_or("none".into(), |a| a.found()),
            ));
        }
        if !dynamic && output.shape[2..] != input.shape[2..] {
            return Err(InferenceError::invalid(
                &doc.path,
                &format!("{}.shape", output.field),
                format!("H, W of the input ({} x {})", input.height(), input.width()),
                format!("{:?}", output.shape),
            ));
        }
        let size_multiple = match input_at.opt_key("size_multiple") {
            Some(m) => match m.u64()? {
                0 => return Err(m.invalid("a positive integer")),
                n => n as usize,
            },
            None => 16,
        };
        let peaks = match root.opt_key("peaks") {
            Some(p) => peak_settings(&p)?,
            None => PeakSettings::default(),
        };
        let file_bytes = root.opt_key("file_bytes").map(|b| b.u64()).transpose()?;
        Ok(LocNetCard { path: doc.path, input, output, dynamic, size_multiple, peaks, file_bytes })
    }

    /// The model file against the card's `file_bytes` (a card copied next to another model).
    pub fn check_file(&self, model: &Path) -> Result<(), InferenceError> {
        let Some(expected) = self.file_bytes else { return Ok(()) };
        let found = std::fs::metadata(model).map_err(|e| InferenceError::io(model, e))?.len();
        if found != expected {
            return Err(InferenceError::CardMismatch(Box::new(CardMismatch {
                model: model.to_path_buf(),
                card: self.path.clone(),
                what: "file size".into(),
                field: "file_bytes".into(),
                found: format!("{found} bytes"),
                expected: format!("{expected} bytes"),
            })));
        }
        Ok(())
    }
}

/// `model`, `format` and `file` of either card.
fn check_header(root: &At<'_>, model: &Path, kind: &str) -> Result<(), InferenceError> {
    let model_at = root.key("model", &format!("\"{kind}\""))?;
    if model_at.str()? != kind {
        return Err(model_at.invalid(&format!("\"{kind}\"")));
    }
    if let Some(format) = root.opt_key("format") {
        if format.str()? != "onnx" {
            return Err(format.invalid("\"onnx\""));
        }
    }
    // The card names the file it was written for: a card beside another model (a
    // copied or renamed file) must not vouch for it.
    if let Some(file) = root.opt_key("file") {
        let name = model.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if file.str()? != name {
            return Err(file.invalid(&format!("\"{name}\" (the model file beside the card)")));
        }
    }
    Ok(())
}

/// The only element of the list `key` (the contract has one input and one output).
fn single<'a>(root: &At<'a>, key: &str) -> Result<At<'a>, InferenceError> {
    let list = root.key(key, "a list with one tensor")?;
    let mut items = list.items("a list with one tensor")?;
    if items.len() != 1 {
        return Err(list.invalid("a list with one tensor"));
    }
    Ok(items.remove(0))
}

fn tensor(at: &At<'_>) -> Result<TensorCard, InferenceError> {
    let name = at.key("name", "the tensor's name in the ONNX graph")?.str()?.to_string();
    let dtype = at.key("dtype", "\"float32\"")?;
    if dtype.str()? != "float32" {
        return Err(dtype.invalid("\"float32\""));
    }
    let shape_at = at.key("shape", "[1, C, H, W]")?;
    let shape = shape_at.shape()?;
    let shape: [usize; 4] = match shape[..] {
        [1, c, h, w] => [1, c as usize, h as usize, w as usize],
        _ => return Err(shape_at.invalid("[1, C, H, W] (batch 1, NCHW)")),
    };
    let channels = match at.opt_key("channels") {
        Some(c) => c.strings()?,
        None => Vec::new(),
    };
    Ok(TensorCard { name, shape, channels, field: at.field().to_string() })
}

fn expect_channels(at: &At<'_>, tensor: &TensorCard, expected: &[&str], what: &str) -> Result<(), InferenceError> {
    let channels = at.key("channels", &format!("{expected:?} ({what})"))?;
    if tensor.channels != expected {
        return Err(channels.invalid(&format!("{expected:?} ({what})")));
    }
    if tensor.shape[1] != expected.len() {
        let shape = at.key("shape", "[1, C, H, W]")?;
        return Err(shape.invalid(&format!("[1, {}, H, W] (one per channel of `{}`)", expected.len(), channels.field())));
    }
    Ok(())
}

fn triple(at: &At<'_>, positive: bool) -> Result<[f32; 3], InferenceError> {
    let expected = if positive { "3 positive numbers (R, G, B)" } else { "3 numbers (R, G, B)" };
    let items = at.items(expected)?;
    if items.len() != 3 {
        return Err(at.invalid(expected));
    }
    let mut out = [0.0f32; 3];
    for (o, i) in out.iter_mut().zip(&items) {
        let v = i.f64()?;
        if !v.is_finite() || (positive && v <= 0.0) {
            return Err(i.invalid(expected));
        }
        *o = v as f32;
    }
    Ok(out)
}

/// `dynamic_axes` of a tensor: absent -> fixed; `{"2": .., "3": ..}` -> H and W free.
fn dynamic_hw(at: &At<'_>) -> Result<bool, InferenceError> {
    let Some(axes) = at.opt_key("dynamic_axes") else { return Ok(false) };
    let mut keys = axes.keys().unwrap_or_default();
    keys.sort_unstable();
    if keys != ["2", "3"] {
        return Err(axes.invalid("{\"2\": \"height\", \"3\": \"width\"} (H and W free, batch and channels fixed)"));
    }
    Ok(true)
}

/// The `peaks` block of a LocNet card (`cedirnet.peaks.PEAKS_CARD`): the rule this
/// crate implements, with the numbers the card gives.
fn peak_settings(at: &At<'_>) -> Result<PeakSettings, InferenceError> {
    let mut s = PeakSettings::default();
    let expect_str = |key: &str, value: &str| -> Result<(), InferenceError> {
        if let Some(v) = at.opt_key(key) {
            if v.str()? != value {
                return Err(v.invalid(&format!("\"{value}\" (the rule of SPEC §2 this crate implements)")));
            }
        }
        Ok(())
    };
    expect_str("heat", "relu(output)")?;
    expect_str("confidence", "raw heat at the peak")?;
    expect_str("order", "confidence descending")?;
    if let Some(t) = at.opt_key("threshold") {
        let v = t.f64()?;
        if !(v.is_finite() && v >= 0.0) {
            return Err(t.invalid("a threshold >= 0"));
        }
        s.threshold = v as f32;
    }
    if let Some(smoothing) = at.opt_key("smoothing") {
        if let Some(k) = smoothing.opt_key("kernel") {
            s.smooth_kernel = odd(&k, 31)?;
        }
        if let Some(sigma) = smoothing.opt_key("sigma") {
            let v = sigma.f64()?;
            if !(v.is_finite() && v > 0.0) {
                return Err(sigma.invalid("a sigma > 0"));
            }
            s.smooth_sigma = v;
        }
        if let Some(p) = smoothing.opt_key("padding") {
            if p.str()? != "zeros" {
                return Err(p.invalid("\"zeros\""));
            }
        }
    }
    if let Some(p) = at.opt_key("max_pool") {
        s.max_pool = odd(&p, 63)?;
    }
    if let Some(b) = at.opt_key("border_px") {
        s.border_px = b.u64()? as usize;
    }
    debug_assert_eq!(PeakSettings::default().smooth_kernel, contract::SMOOTH_KERNEL);
    Ok(s)
}

fn odd(at: &At<'_>, max: u64) -> Result<usize, InferenceError> {
    match at.u64()? {
        n if n % 2 == 1 && n <= max => Ok(n as usize),
        _ => Err(at.invalid(&format!("an odd size up to {max}"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn card_paths_follow_the_python_rule() {
        assert_eq!(card_path(Path::new("m/locnet.onnx")), Path::new("m/locnet.card.json"));
        assert_eq!(card_path(Path::new("m/locnet.card.json")), Path::new("m/locnet.card.json"));
        assert_eq!(card_path(Path::new("m/model")), Path::new("m/model.card.json"));
    }
}
