//! The error type of the loader: one [`ConfigError`] per problem, collected in
//! [`ConfigErrors`].
//!
//! Every error names the file it came from and, where the problem can be tied to a
//! place in the text, the 1-based line. The `message` is the complete human-readable
//! text after the `FILE:LINE: ` prefix and already contains the key path, e.g.
//! `camera.rate_hz = 500: expected 0.1..=120 (frames per second)`.

use std::fmt;

/// What kind of problem an error reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The file could not be read.
    Io,
    /// The text is not valid TOML (including duplicate keys).
    Syntax,
    /// A key that the schema does not know.
    UnknownKey,
    /// A required key is absent.
    MissingKey,
    /// A value of the wrong type (or shape, e.g. array length, or enum variant).
    WrongType,
    /// A value of the right type that violates a range or a cross-field rule.
    Invalid,
}

/// One problem in a cell description.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}{}: {message}", LineSuffix(*.line))]
pub struct ConfigError {
    /// The file (or `<embedded rt_config/cell.toml>`, or whatever name the caller gave).
    pub file: String,
    /// 1-based line number, where the problem can be located in the text.
    pub line: Option<usize>,
    /// Key path such as `camera.rate_hz`, `holding.q_default[3]`, `process[1].name`;
    /// empty where no key is involved (I/O or syntax errors).
    pub key: String,
    /// The complete message (contains the key path where there is one).
    pub message: String,
    /// Classification, handy for callers and tests.
    pub kind: ErrorKind,
}

struct LineSuffix(Option<usize>);

impl fmt::Display for LineSuffix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(line) => write!(f, ":{line}"),
            None => Ok(()),
        }
    }
}

/// All problems found in one cell description (never empty when returned as an error).
/// Displays as one error per line.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigErrors {
    pub errors: Vec<ConfigError>,
}

impl ConfigErrors {
    pub fn new(errors: Vec<ConfigError>) -> Self {
        Self { errors }
    }

    pub fn single(error: ConfigError) -> Self {
        Self {
            errors: vec![error],
        }
    }

    pub fn len(&self) -> usize {
        self.errors.len()
    }

    pub fn is_empty(&self) -> bool {
        self.errors.is_empty()
    }

    pub fn iter(&self) -> std::slice::Iter<'_, ConfigError> {
        self.errors.iter()
    }

    /// The first error about exactly this key path, if any.
    pub fn find_key(&self, key: &str) -> Option<&ConfigError> {
        self.errors.iter().find(|e| e.key == key)
    }
}

impl fmt::Display for ConfigErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.errors.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ConfigErrors {}

impl IntoIterator for ConfigErrors {
    type Item = ConfigError;
    type IntoIter = std::vec::IntoIter<ConfigError>;
    fn into_iter(self) -> Self::IntoIter {
        self.errors.into_iter()
    }
}

impl<'a> IntoIterator for &'a ConfigErrors {
    type Item = &'a ConfigError;
    type IntoIter = std::slice::Iter<'a, ConfigError>;
    fn into_iter(self) -> Self::IntoIter {
        self.errors.iter()
    }
}
