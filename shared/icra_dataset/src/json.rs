//! Field-by-field access to the dataset's small JSON files.
//!
//! Typed serde structs would reject a file on the first problem with a message
//! that names a line and column; operators fixing a dataset want the dotted
//! field name and the offending value instead, so values are pulled out of a
//! `serde_json::Value` one field at a time.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::error::DatasetError;

/// Marks a non-finite number in the sanitised text. The NUL makes a collision
/// with a real string in the dataset impossible.
const NON_FINITE_MARK: &str = "\u{0}non-finite:";

pub(crate) struct JsonDoc {
    path: PathBuf,
    root: Value,
}

impl JsonDoc {
    /// `what` says what the file is for, used when it does not exist.
    pub(crate) fn read(path: &Path, what: &str) -> Result<JsonDoc, DatasetError> {
        let bytes = std::fs::read(path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                DatasetError::MissingFile {
                    path: path.to_path_buf(),
                    what: format!("expected {what}"),
                }
            } else {
                DatasetError::io(path, e)
            }
        })?;
        let text = std::str::from_utf8(&bytes).map_err(|e| DatasetError::Json {
            path: path.to_path_buf(),
            message: format!("not UTF-8 text ({e})"),
        })?;
        let sanitised = mark_non_finite_numbers(text);
        let root: Value = serde_json::from_str(&sanitised).map_err(|e| DatasetError::Json {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Ok(JsonDoc {
            path: path.to_path_buf(),
            root,
        })
    }

    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    fn missing(&self, field: &str, expected: &str) -> DatasetError {
        DatasetError::MissingField {
            path: self.path.clone(),
            field: field.to_owned(),
            expected: expected.to_owned(),
        }
    }

    pub(crate) fn invalid(&self, field: &str, expected: &str, got: &Value) -> DatasetError {
        DatasetError::InvalidField {
            path: self.path.clone(),
            field: field.to_owned(),
            expected: expected.to_owned(),
            got: describe(got),
        }
    }

    /// Looks up a dotted path such as `position_in_meters.x`. A JSON `null`
    /// counts as absent, which is how Python writers emit `None`.
    pub(crate) fn lookup(&self, field: &str) -> Result<Option<&Value>, DatasetError> {
        let mut node = &self.root;
        let mut walked = String::new();
        for part in field.split('.') {
            let Value::Object(map) = node else {
                let parent = if walked.is_empty() { "<root>" } else { walked.as_str() };
                return Err(self.invalid(parent, "a JSON object", node));
            };
            match map.get(part) {
                None | Some(Value::Null) => return Ok(None),
                Some(v) => node = v,
            }
            if !walked.is_empty() {
                walked.push('.');
            }
            walked.push_str(part);
        }
        Ok(Some(node))
    }

    pub(crate) fn get(&self, field: &str, expected: &str) -> Result<&Value, DatasetError> {
        self.lookup(field)?
            .ok_or_else(|| self.missing(field, expected))
    }

    /// A finite number accepted by `ok`; `expected` describes the constraint.
    pub(crate) fn number_where(
        &self,
        field: &str,
        expected: &str,
        ok: impl Fn(f64) -> bool,
    ) -> Result<f64, DatasetError> {
        let value = self.get(field, expected)?;
        self.number_value(field, expected, value, ok)
    }

    pub(crate) fn finite(&self, field: &str) -> Result<f64, DatasetError> {
        self.number_where(field, "a finite number", |_| true)
    }

    fn number_value(
        &self,
        field: &str,
        expected: &str,
        value: &Value,
        ok: impl Fn(f64) -> bool,
    ) -> Result<f64, DatasetError> {
        match value.as_f64() {
            Some(x) if x.is_finite() && ok(x) => Ok(x),
            _ => Err(self.invalid(field, expected, value)),
        }
    }

    /// A positive integer that fits in `u32`; `2208.0` is accepted because some
    /// writers emit integers as floats.
    pub(crate) fn positive_u32(&self, field: &str) -> Result<u32, DatasetError> {
        const EXPECTED: &str = "a positive integer";
        let value = self.get(field, EXPECTED)?;
        let as_int = value.as_u64().or_else(|| {
            value
                .as_f64()
                .filter(|x| x.fract() == 0.0 && *x >= 0.0 && *x <= u32::MAX as f64)
                .map(|x| x as u64)
        });
        match as_int.and_then(|n| u32::try_from(n).ok()) {
            Some(n) if n > 0 => Ok(n),
            _ => Err(self.invalid(field, EXPECTED, value)),
        }
    }

    /// An array of finite numbers, of exactly `len` entries when given.
    pub(crate) fn number_array(
        &self,
        field: &str,
        len: Option<usize>,
    ) -> Result<Option<Vec<f64>>, DatasetError> {
        let expected = match len {
            Some(n) => format!("an array of {n} finite numbers"),
            None => "a non-empty array of finite numbers".to_owned(),
        };
        let Some(value) = self.lookup(field)? else {
            return Ok(None);
        };
        let Value::Array(items) = value else {
            return Err(self.invalid(field, &expected, value));
        };
        let length_ok = match len {
            Some(n) => items.len() == n,
            None => !items.is_empty(),
        };
        if !length_ok {
            return Err(self.invalid(field, &expected, value));
        }
        items
            .iter()
            .enumerate()
            .map(|(i, item)| {
                self.number_value(&format!("{field}[{i}]"), "a finite number", item, |_| true)
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some)
    }

    pub(crate) fn required_number_array(&self, field: &str, len: usize) -> Result<Vec<f64>, DatasetError> {
        self.number_array(field, Some(len))?
            .ok_or_else(|| self.missing(field, &format!("an array of {len} finite numbers")))
    }
}

/// Renders a value for an error message: numbers and strings as written,
/// containers abbreviated so a huge array does not flood the log.
fn describe(value: &Value) -> String {
    if let Value::String(s) = value {
        if let Some(token) = s.strip_prefix(NON_FINITE_MARK) {
            return token.to_owned();
        }
    }
    let kind = match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    };
    let mut text = value.to_string();
    const MAX: usize = 80;
    if text.len() > MAX {
        let mut cut = MAX;
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        text.truncate(cut);
        text.push_str("...");
    }
    if kind.is_empty() || kind == "null" {
        text
    } else {
        format!("{kind} {text}")
    }
}

/// Python's `json.dump` writes `NaN`, `Infinity` and `-Infinity` bare, and a
/// literal such as `1e400` overflows to infinity; serde_json rejects the first
/// with a bare line/column and the second as "out of range". Rewriting those
/// tokens as marked strings lets the field reader report
/// "field `x`: expected a finite number, got NaN" instead.
fn mark_non_finite_numbers(text: &str) -> std::borrow::Cow<'_, str> {
    let bytes = text.as_bytes();
    let mut out: Option<String> = None;
    let mut copied_up_to = 0;
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        if b == b'"' {
            // Skip the string, honouring escapes, so that "NaN" inside a string
            // is left alone.
            i += 1;
            while i < bytes.len() && bytes[i] != b'"' {
                i += if bytes[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            continue;
        }
        let starts_token = b == b'-' || b == b'N' || b == b'I' || b.is_ascii_digit();
        let at_boundary = i == 0 || !is_token_byte(bytes[i - 1]);
        if !(starts_token && at_boundary) {
            i += 1;
            continue;
        }
        let end = (i..bytes.len())
            .find(|&j| !is_token_byte(bytes[j]))
            .unwrap_or(bytes.len());
        let token = &text[i..end];
        let non_finite = match token {
            "NaN" | "-NaN" | "Infinity" | "-Infinity" => true,
            _ => token.parse::<f64>().is_ok_and(f64::is_infinite),
        };
        if non_finite {
            let buf = out.get_or_insert_with(|| String::with_capacity(text.len() + 32));
            buf.push_str(&text[copied_up_to..i]);
            buf.push('"');
            buf.push_str(&NON_FINITE_MARK.replace('\u{0}', "\\u0000"));
            buf.push_str(token);
            buf.push('"');
            copied_up_to = end;
        }
        i = end.max(i + 1);
    }
    match out {
        None => std::borrow::Cow::Borrowed(text),
        Some(mut buf) => {
            buf.push_str(&text[copied_up_to..]);
            std::borrow::Cow::Owned(buf)
        }
    }
}

fn is_token_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || matches!(b, b'-' | b'+' | b'.')
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(text: &str) -> Result<JsonDoc, DatasetError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.json");
        std::fs::write(&path, text).unwrap();
        JsonDoc::read(&path, "a test file")
    }

    #[test]
    fn bare_nan_and_overflow_name_the_field() {
        let d = doc(r#"{"a": {"b": NaN, "c": -Infinity, "d": 1e400, "e": 1.5, "s": "NaN"}}"#).unwrap();
        let err = d.finite("a.b").unwrap_err().to_string();
        assert!(err.ends_with("field `a.b`: expected a finite number, got NaN"), "{err}");
        let err = d.finite("a.c").unwrap_err().to_string();
        assert!(err.ends_with("got -Infinity"), "{err}");
        let err = d.finite("a.d").unwrap_err().to_string();
        assert!(err.ends_with("got 1e400"), "{err}");
        assert_eq!(d.finite("a.e").unwrap(), 1.5);
        let err = d.finite("a.s").unwrap_err().to_string();
        assert!(err.ends_with("got a string \"NaN\""), "{err}");
    }

    #[test]
    fn missing_and_mistyped_fields() {
        let d = doc(r#"{"a": 3, "arr": [1, "x"], "w": 2208.0, "neg": -3}"#).unwrap();
        let err = d.finite("b.c").unwrap_err();
        assert!(matches!(err, DatasetError::MissingField { ref field, .. } if field == "b.c"));
        let err = d.finite("a.c").unwrap_err().to_string();
        assert!(err.contains("field `a`: expected a JSON object, got 3"), "{err}");
        let err = d.number_array("arr", Some(2)).unwrap_err().to_string();
        assert!(err.contains("field `arr[1]`: expected a finite number, got a string \"x\""), "{err}");
        assert_eq!(d.positive_u32("w").unwrap(), 2208);
        let err = d
            .number_where("neg", "a finite number > 0", |x| x > 0.0)
            .unwrap_err()
            .to_string();
        assert!(err.ends_with("field `neg`: expected a finite number > 0, got -3"), "{err}");
    }

    #[test]
    fn sanitiser_leaves_ordinary_json_untouched() {
        let text = r#"{"x": -1.5e-3, "y": [1, 2], "s": "Infinity \" NaN"}"#;
        assert!(matches!(mark_non_finite_numbers(text), std::borrow::Cow::Borrowed(_)));
    }
}
