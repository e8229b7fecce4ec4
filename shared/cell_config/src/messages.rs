//! Turns the messages of serde / toml deserialization errors into the loader's
//! wording (`expected a float, got a string`, `unknown key `camera.rat_hz`; expected
//! one of: ...`), and proposes a same-type placeholder for a wrong value so that
//! loading can continue and report later errors too.

use crate::error::ErrorKind;

/// A deserialization error, reworded.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Described {
    pub kind: ErrorKind,
    /// Key path the error is about.
    pub key: String,
    pub message: String,
    /// A TOML value of the expected type, to put in place of the wrong one.
    pub placeholder: Option<String>,
}

/// `path`: key path of the key or value at the error's span (for a missing field: of
/// the table that lacks it); `snippet`: the source text at the span.
pub(crate) fn describe(raw: &str, path: &str, snippet: &str) -> Described {
    let join = |parent: &str, child: &str| {
        if parent.is_empty() {
            child.to_string()
        } else {
            format!("{parent}.{child}")
        }
    };
    let shown_path = if path.is_empty() { "<top level>" } else { path };

    if let Some(rest) = raw.strip_prefix("unknown field ") {
        let (_field, tail) = split_backticked(rest);
        let expected = if tail.contains("there are no fields") {
            "this table takes no keys".to_string()
        } else {
            let names: Vec<String> = backticked(tail).iter().map(|n| format!("`{n}`")).collect();
            format!("expected one of: {}", names.join(", "))
        };
        return Described {
            kind: ErrorKind::UnknownKey,
            key: path.to_string(),
            message: format!("unknown key `{path}`; {expected}"),
            placeholder: None,
        };
    }
    if let Some(rest) = raw.strip_prefix("missing field ") {
        let (field, _) = split_backticked(rest);
        let key = join(path, &field);
        let place = if path.is_empty() {
            String::new()
        } else {
            format!(" (in `{path}`)")
        };
        return Described {
            kind: ErrorKind::MissingKey,
            key: key.clone(),
            message: format!("missing required key `{key}`{place}"),
            placeholder: None,
        };
    }
    if let Some(rest) = raw.strip_prefix("unknown variant ") {
        let (_variant, tail) = split_backticked(rest);
        let variants = backticked(tail);
        let shown: Vec<String> = variants.iter().map(|v| format!("\"{v}\"")).collect();
        return Described {
            kind: ErrorKind::WrongType,
            key: path.to_string(),
            message: format!(
                "{shown_path} = {snippet}: expected one of: {}",
                shown.join(", ")
            ),
            placeholder: variants.first().map(|v| format!("\"{v}\"")),
        };
    }
    if let Some(rest) = raw.strip_prefix("invalid type: ") {
        if let Some((got, expected)) = rest.split_once(", expected ") {
            return Described {
                kind: ErrorKind::WrongType,
                key: path.to_string(),
                message: format!(
                    "{shown_path} = {snippet}: expected {}, got {}",
                    expected_text(expected),
                    got_text(got)
                ),
                placeholder: placeholder_for(expected),
            };
        }
    }
    if let Some(rest) = raw.strip_prefix("invalid value: ") {
        if let Some((_got, expected)) = rest.split_once(", expected ") {
            return Described {
                kind: ErrorKind::WrongType,
                key: path.to_string(),
                message: format!(
                    "{shown_path} = {snippet}: expected {}",
                    integer_range_text(expected).unwrap_or_else(|| expected_text(expected))
                ),
                placeholder: placeholder_for(expected),
            };
        }
    }
    if let Some(rest) = raw.strip_prefix("invalid length ") {
        if let Some((n, expected)) = rest.split_once(", expected ") {
            let unit = if n.trim() == "1" {
                "element"
            } else {
                "elements"
            };
            return Described {
                kind: ErrorKind::WrongType,
                key: path.to_string(),
                message: format!(
                    "{shown_path} = {snippet}: expected {}, got {} {unit}",
                    expected_text(expected),
                    n.trim()
                ),
                placeholder: None,
            };
        }
    }
    Described {
        kind: ErrorKind::WrongType,
        key: path.to_string(),
        message: format!("{shown_path} = {snippet}: {raw}"),
        placeholder: None,
    }
}

/// Splits "`name`, rest" into ("name", ", rest").
fn split_backticked(s: &str) -> (String, &str) {
    let s = s.trim_start();
    if let Some(body) = s.strip_prefix('`') {
        if let Some(end) = body.find('`') {
            return (body[..end].to_string(), &body[end + 1..]);
        }
    }
    (String::new(), s)
}

/// All names between backticks in `s`, in order, without the backticks.
fn backticked(s: &str) -> Vec<String> {
    s.split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, name)| name.to_string())
        .collect()
}

fn expected_text(expected: &str) -> String {
    let e = expected.trim();
    match e {
        "f64" | "f32" => "a float".into(),
        "u8" | "u16" | "u32" | "u64" | "u128" | "usize" => "a non-negative integer".into(),
        "i8" | "i16" | "i32" | "i64" | "i128" | "isize" => "an integer".into(),
        "a boolean" => "a boolean (true or false)".into(),
        "a string" | "a borrowed string" => "a string".into(),
        "path string" => "a string (a path)".into(),
        "a sequence" => "an array".into(),
        _ if e.starts_with("struct ") || e == "a map" => "a table".into(),
        _ if e.starts_with("an array of length ") => e.into(),
        _ => e.into(),
    }
}

/// The representable range of an integer type, for values that do not fit it.
fn integer_range_text(expected: &str) -> Option<String> {
    let (lo, hi): (i128, i128) = match expected.trim() {
        "u8" => (0, u8::MAX.into()),
        "u16" => (0, u16::MAX.into()),
        "u32" => (0, u32::MAX.into()),
        "u64" => (0, u64::MAX.into()),
        "i8" => (i8::MIN.into(), i8::MAX.into()),
        "i16" => (i16::MIN.into(), i16::MAX.into()),
        "i32" => (i32::MIN.into(), i32::MAX.into()),
        "i64" => (i64::MIN.into(), i64::MAX.into()),
        _ => return None,
    };
    Some(format!("an integer in {lo}..={hi}"))
}

fn got_text(got: &str) -> String {
    let g = got.trim();
    let kind = g.split([' ', '`']).next().unwrap_or(g);
    match kind {
        "string" => "a string".into(),
        "integer" => "an integer".into(),
        "floating" => "a float".into(),
        "boolean" => "a boolean".into(),
        "sequence" => "an array".into(),
        "map" => "a table".into(),
        _ => g.into(),
    }
}

fn placeholder_for(expected: &str) -> Option<String> {
    match expected.trim() {
        "f64" | "f32" | "u8" | "u16" | "u32" | "u64" | "u128" | "usize" | "i8" | "i16" | "i32"
        | "i64" | "i128" | "isize" => Some("0".into()),
        "a boolean" => Some("false".into()),
        "a string" | "a borrowed string" | "path string" => Some("\"\"".into()),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_field() {
        let d = describe(
            "unknown field `rat_hz`, expected one of `source`, `rate_hz`",
            "camera.rat_hz",
            "rat_hz",
        );
        assert_eq!(d.kind, ErrorKind::UnknownKey);
        assert_eq!(
            d.message,
            "unknown key `camera.rat_hz`; expected one of: `source`, `rate_hz`"
        );
        let d = describe("unknown field `z`, expected `a` or `b`", "x.z", "z");
        assert_eq!(d.message, "unknown key `x.z`; expected one of: `a`, `b`");
    }

    #[test]
    fn wrong_type() {
        let d = describe(
            "invalid type: string \"fast\", expected f64",
            "camera.rate_hz",
            "\"fast\"",
        );
        assert_eq!(
            d.message,
            "camera.rate_hz = \"fast\": expected a float, got a string"
        );
        assert_eq!(d.placeholder.as_deref(), Some("0"));
        let d = describe(
            "invalid value: integer `-1`, expected u32",
            "camera.width",
            "-1",
        );
        assert_eq!(
            d.message,
            "camera.width = -1: expected an integer in 0..=4294967295"
        );
    }

    #[test]
    fn missing_and_variant() {
        let d = describe(
            "missing field `fy`",
            "camera.intrinsics",
            "[camera.intrinsics]",
        );
        assert_eq!(d.kind, ErrorKind::MissingKey);
        assert_eq!(d.key, "camera.intrinsics.fy");
        let d = describe(
            "unknown variant `zed`, expected `replay` or `sim`",
            "camera.source",
            "\"zed\"",
        );
        assert_eq!(
            d.message,
            "camera.source = \"zed\": expected one of: \"replay\", \"sim\""
        );
        assert_eq!(d.placeholder.as_deref(), Some("\"replay\""));
    }
}
