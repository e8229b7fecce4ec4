//! Reading a model card's JSON with errors that name the card, the field (as a path,
//! `inputs[0].shape`), what was found and what was expected.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::error::InferenceError;

/// A card read from disk.
pub(crate) struct CardDoc {
    pub path: PathBuf,
    pub root: Value,
}

impl CardDoc {
    pub fn read(path: &Path, what: &str) -> Result<CardDoc, InferenceError> {
        let text = std::fs::read_to_string(path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => InferenceError::MissingFile { path: path.to_path_buf(), what: what.to_string() },
            _ => InferenceError::io(path, e),
        })?;
        let root = serde_json::from_str(&text).map_err(|e| InferenceError::Json { path: path.to_path_buf(), message: e.to_string() })?;
        Ok(CardDoc { path: path.to_path_buf(), root })
    }

    pub fn at(&self) -> At<'_> {
        At { path: &self.path, field: String::new(), value: &self.root }
    }
}

/// One value of the card and where it is.
#[derive(Clone)]
pub(crate) struct At<'a> {
    path: &'a Path,
    field: String,
    value: &'a Value,
}

impl<'a> At<'a> {
    pub fn field(&self) -> &str {
        &self.field
    }

    fn child(&self, name: &str) -> String {
        if self.field.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.field)
        }
    }

    /// The member `name`; missing (or null) is an error that says what was expected.
    pub fn key(&self, name: &str, expected: &str) -> Result<At<'a>, InferenceError> {
        self.opt_key(name).ok_or_else(|| InferenceError::MissingField {
            path: self.path.to_path_buf(),
            field: self.child(name),
            expected: expected.to_string(),
        })
    }

    /// The member `name`, `None` when absent or null.
    pub fn opt_key(&self, name: &str) -> Option<At<'a>> {
        match self.value.get(name) {
            None | Some(Value::Null) => None,
            Some(value) => Some(At { path: self.path, field: self.child(name), value }),
        }
    }

    pub fn items(&self, expected: &str) -> Result<Vec<At<'a>>, InferenceError> {
        let Value::Array(items) = self.value else { return Err(self.invalid(expected)) };
        Ok(items
            .iter()
            .enumerate()
            .map(|(i, value)| At { path: self.path, field: format!("{}[{i}]", self.field), value })
            .collect())
    }

    /// The member names of an object (`None` for anything else).
    pub fn keys(&self) -> Option<Vec<&'a str>> {
        self.value.as_object().map(|o| o.keys().map(String::as_str).collect())
    }

    pub fn str(&self) -> Result<&'a str, InferenceError> {
        self.value.as_str().ok_or_else(|| self.invalid("a string"))
    }

    pub fn f64(&self) -> Result<f64, InferenceError> {
        self.value.as_f64().ok_or_else(|| self.invalid("a number"))
    }

    /// A non-negative integer.
    pub fn u64(&self) -> Result<u64, InferenceError> {
        self.value.as_u64().ok_or_else(|| self.invalid("a non-negative integer"))
    }

    pub fn strings(&self) -> Result<Vec<String>, InferenceError> {
        let items = self.items("a list of strings")?;
        items.iter().map(|i| i.str().map(str::to_string)).collect()
    }

    /// A tensor shape: positive integers.
    pub fn shape(&self) -> Result<Vec<i64>, InferenceError> {
        let items = self.items("a shape (a list of positive integers)")?;
        items
            .iter()
            .map(|i| match i.value.as_i64() {
                Some(d) if d > 0 => Ok(d),
                _ => Err(i.invalid("a positive integer")),
            })
            .collect()
    }

    /// The value as compact JSON, for messages.
    pub fn found(&self) -> String {
        let text = self.value.to_string();
        if text.len() > 200 {
            format!("{}...", &text[..text.char_indices().nth(200).map_or(text.len(), |(i, _)| i)])
        } else {
            text
        }
    }

    pub fn invalid(&self, expected: &str) -> InferenceError {
        InferenceError::invalid(self.path, &self.field, expected, self.found())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(text: &str) -> CardDoc {
        CardDoc { path: PathBuf::from("m.card.json"), root: serde_json::from_str(text).unwrap() }
    }

    #[test]
    fn fields_are_named_as_paths() {
        let d = doc(r#"{"inputs":[{"name":"image","shape":[1,3,0,4]}]}"#);
        let inputs = d.at().key("inputs", "a list").unwrap().items("a list").unwrap();
        let err = inputs[0].key("shape", "a shape").unwrap().shape().unwrap_err().to_string();
        assert_eq!(err, "m.card.json: field `inputs[0].shape[2]`: expected a positive integer, found 0");
        let err = inputs[0].key("dtype", "\"float32\"").err().unwrap().to_string();
        assert_eq!(err, "m.card.json: field `inputs[0].dtype` is missing (expected \"float32\")");
    }
}
