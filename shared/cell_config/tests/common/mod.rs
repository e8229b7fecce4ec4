//! Helpers shared by the config tests: edit the shipped text, find lines, collect errors.
#![allow(dead_code)]

use std::path::Path;

use cell_config::{parse_str, ConfigError, ConfigErrors, EMBEDDED_DEFAULT};

pub const FILE: &str = "rt_config/cell.toml";

/// The default text with `from` replaced by `to` (exactly once).
pub fn edited(from: &str, to: &str) -> String {
    assert_eq!(
        EMBEDDED_DEFAULT.matches(from).count(),
        1,
        "test setup: `{from}` must occur exactly once in the default"
    );
    EMBEDDED_DEFAULT.replacen(from, to, 1)
}

/// 1-based line of the (unique) occurrence of `needle` in `text`.
pub fn line_of(text: &str, needle: &str) -> usize {
    assert_eq!(
        text.matches(needle).count(),
        1,
        "test setup: `{needle}` not unique"
    );
    let at = text.find(needle).unwrap();
    text[..at].matches('\n').count() + 1
}

pub fn errors_of(text: &str) -> ConfigErrors {
    match parse_str(text, FILE, Path::new("/cell/rt_config")) {
        Ok(_) => panic!("expected the text to be rejected"),
        Err(e) => e,
    }
}

pub fn only_error(text: &str) -> ConfigError {
    let errs = errors_of(text);
    assert_eq!(errs.len(), 1, "expected exactly one error, got:\n{errs}");
    errs.errors[0].clone()
}


/// The error for `key` among `errs` (the test fails naming all of them otherwise).
#[allow(dead_code)]
pub fn error_for<'a>(errs: &'a cell_config::ConfigErrors, key: &str) -> &'a cell_config::ConfigError {
    errs.find_key(key).unwrap_or_else(|| panic!("no error for `{key}` in:\n{errs}"))
}
