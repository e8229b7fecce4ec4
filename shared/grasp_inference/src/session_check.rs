//! The session's actual inputs and outputs against the card: a card that does not
//! describe its model is worse than none, so any difference stops the load.

use std::path::Path;

use ort::session::Session;
use ort::value::{Outlet, TensorElementType};

use crate::card::TensorCard;
use crate::error::{CardMismatch, InferenceError};

/// Checks the one input and one output of `session` against the card's. `dynamic_hw`:
/// the card declares H and W free, so the model must have them free too.
pub(crate) fn check_session(
    model: &Path,
    card: &Path,
    session: &Session,
    input: &TensorCard,
    output: &TensorCard,
    dynamic_hw: bool,
) -> Result<(), InferenceError> {
    let mismatch = |what: String, field: String, found: String, expected: String| {
        InferenceError::CardMismatch(Box::new(CardMismatch { model: model.to_path_buf(), card: card.to_path_buf(), what, field, found, expected }))
    };
    for (kind, outlets, spec, list) in [("input", session.inputs(), input, "inputs"), ("output", session.outputs(), output, "outputs")] {
        if outlets.len() != 1 {
            let names: Vec<&str> = outlets.iter().map(Outlet::name).collect();
            return Err(mismatch(format!("number of {kind}s"), list.into(), format!("{} ({names:?})", outlets.len()), "1".into()));
        }
        let outlet = &outlets[0];
        if outlet.name() != spec.name {
            return Err(mismatch(format!("{kind} name"), format!("{}.name", spec.field), format!("`{}`", outlet.name()), format!("`{}`", spec.name)));
        }
        let ty = outlet.dtype().tensor_type();
        if ty != Some(TensorElementType::Float32) {
            let found = ty.map_or_else(|| format!("{:?} (not a tensor)", outlet.dtype()), |t| format!("{t:?}"));
            return Err(mismatch(format!("{kind} `{}` element type", spec.name), format!("{}.dtype", spec.field), found, "float32".into()));
        }
        let shape: Vec<i64> = outlet.dtype().tensor_shape().map(|s| s.to_vec()).unwrap_or_default();
        let describe = |s: &[i64]| {
            let dims: Vec<String> = s.iter().map(|&d| if d < 0 { "?".to_string() } else { d.to_string() }).collect();
            format!("[{}]", dims.join(", "))
        };
        let card_shape: Vec<i64> = spec.shape.iter().map(|&d| d as i64).collect();
        let expected_desc = if dynamic_hw {
            format!("[{}, {}, ?, ?] (H and W dynamic)", card_shape[0], card_shape[1])
        } else {
            describe(&card_shape)
        };
        let fits = shape.len() == 4
            && shape.iter().zip(&card_shape).enumerate().all(|(axis, (&d, &c))| {
                if dynamic_hw && axis >= 2 {
                    d < 0
                } else {
                    // A free axis in the model runs at the card's size.
                    d < 0 || d == c
                }
            });
        if !fits {
            return Err(mismatch(format!("{kind} `{}` shape", spec.name), format!("{}.shape", spec.field), describe(&shape), expected_desc));
        }
    }
    Ok(())
}
