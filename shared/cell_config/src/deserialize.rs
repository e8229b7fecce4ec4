//! The structural stage: TOML syntax, unknown keys, missing keys and wrong types,
//! via serde (`deny_unknown_fields`) and the toml crate.
//!
//! serde stops at the first error. To report several at once, the loader repairs the
//! text without moving any byte and tries again: an unknown key's statement is blanked
//! out (replaced by spaces, newlines kept), a wrong value is replaced by a value of the
//! expected type padded with spaces. Every span, and so every line number, stays that
//! of the original text. A missing key cannot be repaired that way and ends the stage.

use std::ops::Range;

use crate::error::{ConfigError, ErrorKind};
use crate::messages::describe;
use crate::schema::CellConfig;
use crate::span_locator::{format_path, line_of_offset_in, Hit, SourceMap};

/// At most this many structural errors are reported for one file.
const MAX_ROUNDS: usize = 64;

/// Result of the structural stage.
pub(crate) struct Structural {
    /// The deserialized config, where the (possibly repaired) text deserialized.
    pub config: Option<CellConfig>,
    pub errors: Vec<ConfigError>,
    /// Whether a wrong value was replaced by a placeholder: then `config` holds
    /// placeholder values and must not be validated.
    pub patched: bool,
}

pub(crate) fn deserialize(text: &str, file: &str) -> Structural {
    let error = |line: Option<usize>, key: String, message: String, kind: ErrorKind| ConfigError {
        file: file.to_string(),
        line,
        key,
        message,
        kind,
    };

    let mut out = Structural {
        config: None,
        errors: Vec::new(),
        patched: false,
    };
    let mut work = text.to_string();
    let mut removed_paths: Vec<String> = Vec::new();

    for _ in 0..MAX_ROUNDS {
        let sm = match SourceMap::parse(&work) {
            Ok(sm) => sm,
            Err(e) => {
                // Only possible on the original text: repairs keep the syntax valid.
                if out.errors.is_empty() {
                    let line = e.span().map(|s| line_of_offset_in(&work, s.start));
                    let msg = e.message().trim().replace('\n', "; ");
                    out.errors.push(error(
                        line,
                        String::new(),
                        format!("invalid TOML: {msg}"),
                        ErrorKind::Syntax,
                    ));
                }
                return out;
            }
        };
        let err = match toml::from_str::<CellConfig>(&work) {
            Ok(config) => {
                out.config = Some(config);
                return out;
            }
            Err(e) => e,
        };

        let span = err.span();
        let Some(hit) = sm.locate_span(span.as_ref()) else {
            // Cannot tie the error to a key: report it as is and stop.
            let line = span.map(|s| sm.line_of_offset(s.start));
            out.errors.push(error(
                line,
                String::new(),
                err.message().to_string(),
                ErrorKind::WrongType,
            ));
            return out;
        };
        let path = format_path(&hit.path);
        let snippet = span.as_ref().map(|s| sm.snippet(s)).unwrap_or_default();
        let d = describe(err.message(), &path, &snippet);
        let line = if hit.path.is_empty() {
            None // a key missing at the top level has no line of its own
        } else {
            span.as_ref().map(|s| sm.line_of_offset(s.start))
        };

        if d.kind == ErrorKind::MissingKey {
            // A consequence of an earlier repair is not a new problem.
            if !removed_paths.contains(&d.key) {
                out.errors.push(error(line, d.key, d.message, d.kind));
            }
            return out;
        }
        if out
            .errors
            .iter()
            .any(|e| e.key == d.key && e.kind == d.kind)
        {
            return out; // no progress; never loop on the same error
        }
        out.errors
            .push(error(line, d.key.clone(), d.message, d.kind));

        let repaired = match (&d.placeholder, &hit.value_span) {
            (Some(p), Some(vs)) if d.kind == ErrorKind::WrongType => {
                out.patched = true;
                substitute(&work, vs, p).or_else(|| remove(&work, &hit, &mut removed_paths))
            }
            _ => remove(&work, &hit, &mut removed_paths),
        };
        match repaired {
            Some(next) if next != work => work = next,
            _ => return out,
        }
    }
    out
}

/// Blanks the statement(s) of a hit; records what was removed.
fn remove(text: &str, hit: &Hit, removed_paths: &mut Vec<String>) -> Option<String> {
    if hit.removal.is_empty() {
        return None;
    }
    removed_paths.push(format_path(&hit.removal_path));
    let mut bytes = text.as_bytes().to_vec();
    for r in &hit.removal {
        for b in bytes.get_mut(r.clone())? {
            if *b != b'\n' && *b != b'\r' {
                *b = b' ';
            }
        }
    }
    String::from_utf8(bytes).ok()
}

/// Replaces a single-line value by `placeholder`, padded with spaces to the same length.
fn substitute(text: &str, span: &Range<usize>, placeholder: &str) -> Option<String> {
    let old = text.get(span.clone())?;
    if old.contains('\n') || old.len() < placeholder.len() {
        return None;
    }
    let mut s = String::with_capacity(text.len());
    s.push_str(&text[..span.start]);
    s.push_str(placeholder);
    s.extend(std::iter::repeat_n(' ', old.len() - placeholder.len()));
    s.push_str(&text[span.end..]);
    Some(s)
}
