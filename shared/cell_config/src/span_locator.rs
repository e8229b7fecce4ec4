//! Maps between places in the TOML text and key paths, using the spans that
//! `toml_edit`'s [`ImDocument`] keeps.
//!
//! * forward: key path (`camera.rate_hz`, `holding.q_default[3]`, `process[1].name`)
//!   -> 1-based line, for errors found by validation;
//! * reverse: byte span of a deserialization error -> key path, plus the byte ranges
//!   that would have to be blanked to remove the offending statement (so the loader can
//!   carry on and report further errors without shifting any other span).

use std::fmt::Write as _;
use std::ops::Range;

use toml_edit::{ImDocument, Item, Table, TableLike, Value};

/// One step of a key path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

/// Formats a path as `a.b[2].c`; keys that are not bare TOML keys are quoted.
pub(crate) fn format_path(segs: &[Seg]) -> String {
    let mut out = String::new();
    for seg in segs {
        match seg {
            Seg::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                let bare = !k.is_empty()
                    && k.chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
                if bare {
                    out.push_str(k);
                } else {
                    let _ = write!(out, "{k:?}");
                }
            }
            Seg::Index(i) => {
                let _ = write!(out, "[{i}]");
            }
        }
    }
    out
}

/// Parses a path produced by [`format_path`] for bare keys (`a.b[2].c`, `x[0][1]`).
pub(crate) fn parse_path(path: &str) -> Vec<Seg> {
    let mut segs = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            segs.push(Seg::Key(name.to_string()));
        }
        while let Some(stripped) = rest.strip_prefix('[') {
            let Some(end) = stripped.find(']') else { break };
            match stripped[..end].parse::<usize>() {
                Ok(i) => segs.push(Seg::Index(i)),
                Err(_) => break,
            }
            rest = &stripped[end + 1..];
        }
    }
    segs
}

/// What a reverse lookup found at an error span.
#[derive(Debug, Clone)]
pub(crate) struct Hit {
    /// Key path of the key or value at the span.
    pub path: Vec<Seg>,
    /// Byte ranges whose blanking removes the whole statement(s) holding the hit.
    pub removal: Vec<Range<usize>>,
    /// Path of what [`Hit::removal`] removes (the hit itself, or the enclosing
    /// statement when the hit sits inside an array or inline table).
    pub removal_path: Vec<Seg>,
    /// The span of the value, where the hit is a value (for in-place substitution).
    pub value_span: Option<Range<usize>>,
}

/// A parsed document together with its text and line index.
pub(crate) struct SourceMap<'a> {
    text: &'a str,
    doc: ImDocument<&'a str>,
    line_starts: Vec<usize>,
}

impl<'a> SourceMap<'a> {
    pub(crate) fn parse(text: &'a str) -> Result<Self, toml_edit::TomlError> {
        let doc = ImDocument::parse(text)?;
        Ok(Self {
            text,
            doc,
            line_starts: line_starts(text),
        })
    }

    /// 1-based line of a byte offset.
    pub(crate) fn line_of_offset(&self, offset: usize) -> usize {
        line_of_offset(&self.line_starts, offset)
    }

    /// The source text of a span, shortened to its first line and at most 60 chars.
    pub(crate) fn snippet(&self, span: &Range<usize>) -> String {
        snippet(self.text, span)
    }

    /// 1-based line of a key path: the line of its key (or of the array element), or
    /// of the deepest part of the path that exists in the text (e.g. the `[[process]]`
    /// header for a key that was left at its default).
    pub(crate) fn line_of_path(&self, path: &str) -> Option<usize> {
        self.span_of_path(&parse_path(path))
            .map(|s| self.line_of_offset(s.start))
    }

    fn span_of_path(&self, segs: &[Seg]) -> Option<Range<usize>> {
        let mut node = Node::Table(self.doc.as_table());
        let mut best: Option<Range<usize>> = None;
        for seg in segs {
            let next: Option<(Option<Range<usize>>, Node<'_>)> = match seg {
                Seg::Key(k) => node
                    .table_like()
                    .and_then(|t| t.get_key_value(k))
                    .map(|(key, it)| (key.span().or_else(|| it.span()), Node::Item(it))),
                Seg::Index(i) => match node {
                    Node::Item(Item::ArrayOfTables(a)) => {
                        a.get(*i).map(|t| (t.span(), Node::Table(t)))
                    }
                    Node::Item(Item::Value(Value::Array(a))) | Node::Value(Value::Array(a)) => {
                        a.get(*i).map(|v| (v.span(), Node::Value(v)))
                    }
                    _ => None,
                },
            };
            let Some((span, n)) = next else { break };
            if span.is_some() {
                best = span;
            }
            node = n;
        }
        best
    }

    /// Finds the key or value whose span is exactly `target` (the span of a
    /// deserialization error). Keys win over values; among values the deepest wins
    /// (an array of tables has the same span as its first table). `None` as target, or
    /// the root table's own span, stand for the root.
    pub(crate) fn locate_span(&self, target: Option<&Range<usize>>) -> Option<Hit> {
        let root = self.doc.as_table();
        let Some(target) = target else {
            return Some(Hit::root());
        };
        if root.span().as_ref() == Some(target) {
            return Some(Hit::root());
        }
        let mut finder = Finder {
            sm: self,
            target: target.clone(),
            key_hit: None,
            item_hits: Vec::new(),
        };
        finder.table(root, &mut Vec::new());
        finder
            .key_hit
            .or_else(|| finder.item_hits.into_iter().max_by_key(|h| h.path.len()))
    }

    /// Byte ranges covering whole lines from the line of `span.start` to the end of
    /// the line of `span.end` (excluding the final newline).
    fn whole_lines(&self, span: Range<usize>) -> Range<usize> {
        let start = self.text[..span.start.min(self.text.len())]
            .rfind('\n')
            .map_or(0, |i| i + 1);
        let end_from = span.end.max(span.start).min(self.text.len());
        let end = self.text[end_from..]
            .find('\n')
            .map_or(self.text.len(), |i| end_from + i);
        start..end
    }

    /// Ranges that remove an item stored under a key of a (non-inline) table.
    fn removal_of(&self, key_span: Option<Range<usize>>, item: &Item, out: &mut Vec<Range<usize>>) {
        match item {
            Item::None => {}
            Item::Value(v) => {
                if let (Some(k), Some(vs)) = (key_span, v.span()) {
                    out.push(self.whole_lines(k.start..vs.end));
                }
            }
            Item::Table(t) => self.removal_of_table(t, out),
            Item::ArrayOfTables(a) => {
                for t in a.iter() {
                    self.removal_of_table(t, out);
                }
            }
        }
    }

    fn removal_of_table(&self, t: &Table, out: &mut Vec<Range<usize>>) {
        if !t.is_implicit() && !t.is_dotted() {
            if let Some(s) = t.span() {
                // The header `[a.b]` / `[[a]]` is on the line where the span starts.
                out.push(self.whole_lines(s.start..s.start));
            }
        }
        for (name, _) in t.iter() {
            if let Some((k, it)) = t.get_key_value(name) {
                self.removal_of(k.span(), it, out);
            }
        }
    }
}

#[derive(Clone, Copy)]
enum Node<'n> {
    Table(&'n Table),
    Item(&'n Item),
    Value(&'n Value),
}

impl<'n> Node<'n> {
    fn table_like(self) -> Option<&'n dyn TableLike> {
        match self {
            Node::Table(t) => Some(t as &dyn TableLike),
            Node::Item(i) => i.as_table_like(),
            Node::Value(Value::InlineTable(t)) => Some(t as &dyn TableLike),
            Node::Value(_) => None,
        }
    }
}

impl Hit {
    fn root() -> Self {
        Hit {
            path: Vec::new(),
            removal: Vec::new(),
            removal_path: Vec::new(),
            value_span: None,
        }
    }
}

struct Finder<'s, 'a> {
    sm: &'s SourceMap<'a>,
    target: Range<usize>,
    key_hit: Option<Hit>,
    item_hits: Vec<Hit>,
}

impl Finder<'_, '_> {
    fn is_target(&self, span: Option<Range<usize>>) -> bool {
        span.as_ref() == Some(&self.target)
    }

    fn table(&mut self, t: &Table, path: &mut Vec<Seg>) {
        for (name, _) in t.iter() {
            if self.key_hit.is_some() {
                return;
            }
            let Some((key, item)) = t.get_key_value(name) else {
                continue;
            };
            path.push(Seg::Key(name.to_string()));
            if self.is_target(key.span()) || self.is_target(item.span()) {
                let mut removal = Vec::new();
                self.sm.removal_of(key.span(), item, &mut removal);
                let hit = Hit {
                    path: path.clone(),
                    removal,
                    removal_path: path.clone(),
                    value_span: item.as_value().and_then(|v| v.span()),
                };
                if self.is_target(key.span()) {
                    self.key_hit = Some(hit);
                    path.pop();
                    return;
                }
                self.item_hits.push(hit);
            }
            match item {
                Item::None => {}
                Item::Value(v) => {
                    if let (Some(k), Some(vs)) = (key.span(), v.span()) {
                        let statement = self.sm.whole_lines(k.start..vs.end);
                        let stmt_path = path.clone();
                        self.value(v, path, &statement, &stmt_path);
                    }
                }
                Item::Table(sub) => self.table(sub, path),
                Item::ArrayOfTables(a) => {
                    for (i, sub) in a.iter().enumerate() {
                        path.push(Seg::Index(i));
                        if self.is_target(sub.span()) {
                            let mut removal = Vec::new();
                            self.sm.removal_of_table(sub, &mut removal);
                            self.item_hits.push(Hit {
                                path: path.clone(),
                                removal,
                                removal_path: path.clone(),
                                value_span: None,
                            });
                        }
                        self.table(sub, path);
                        path.pop();
                    }
                }
            }
            path.pop();
        }
    }

    /// A value inside a statement (array element or inline-table member): removing it
    /// means removing the whole enclosing statement.
    fn value(
        &mut self,
        v: &Value,
        path: &mut Vec<Seg>,
        statement: &Range<usize>,
        stmt_path: &[Seg],
    ) {
        let hit = |path: &Vec<Seg>, value_span: Option<Range<usize>>| Hit {
            path: path.clone(),
            removal: vec![statement.clone()],
            removal_path: stmt_path.to_vec(),
            value_span,
        };
        if path.len() > stmt_path.len() && self.is_target(v.span()) {
            self.item_hits.push(hit(path, v.span()));
        }
        match v {
            Value::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    path.push(Seg::Index(i));
                    self.value(e, path, statement, stmt_path);
                    path.pop();
                    if self.key_hit.is_some() {
                        return;
                    }
                }
            }
            Value::InlineTable(t) => {
                for (name, _) in t.iter() {
                    let Some((key, item)) = t.get_key_value(name) else {
                        continue;
                    };
                    path.push(Seg::Key(name.to_string()));
                    if self.is_target(key.span()) {
                        self.key_hit = Some(hit(path, None));
                        path.pop();
                        return;
                    }
                    if let Some(inner) = item.as_value() {
                        self.value(inner, path, statement, stmt_path);
                    }
                    path.pop();
                    if self.key_hit.is_some() {
                        return;
                    }
                }
            }
            _ => {}
        }
    }
}

fn line_starts(text: &str) -> Vec<usize> {
    let mut starts = vec![0];
    starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
    starts
}

fn line_of_offset(line_starts: &[usize], offset: usize) -> usize {
    match line_starts.binary_search(&offset) {
        Ok(i) => i + 1,
        Err(i) => i,
    }
}

/// 1-based line of a byte offset in `text` (for errors found before a document exists).
pub(crate) fn line_of_offset_in(text: &str, offset: usize) -> usize {
    line_of_offset(&line_starts(text), offset)
}

fn snippet(text: &str, span: &Range<usize>) -> String {
    let start = span.start.min(text.len());
    let end = span.end.clamp(start, text.len());
    let raw = text.get(start..end).unwrap_or("");
    let first = raw.lines().next().unwrap_or("").trim_end();
    let mut out: String = first.chars().take(60).collect();
    if out.len() < raw.trim_end().len() {
        out.push_str(" ...");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "\
[a]
x = 1.0 # comment
b.y = [1, 2,
  3]
t = { u = 1, v = [4, 5] }

[a.c]
z = \"s\"

[[p]]
name = \"one\"

[[p]]
name = \"two\"
";

    #[test]
    fn path_round_trip() {
        let p = parse_path("process[1].subscribes[0]");
        assert_eq!(
            p,
            vec![
                Seg::Key("process".into()),
                Seg::Index(1),
                Seg::Key("subscribes".into()),
                Seg::Index(0)
            ]
        );
        assert_eq!(format_path(&p), "process[1].subscribes[0]");
        assert_eq!(format_path(&[Seg::Key("a b".into())]), "\"a b\"");
    }

    #[test]
    fn forward_lines() {
        let sm = SourceMap::parse(DOC).unwrap();
        assert_eq!(sm.line_of_path("a"), Some(1));
        assert_eq!(sm.line_of_path("a.x"), Some(2));
        assert_eq!(sm.line_of_path("a.b.y"), Some(3));
        assert_eq!(sm.line_of_path("a.b.y[2]"), Some(4));
        assert_eq!(sm.line_of_path("a.t.v[1]"), Some(5));
        assert_eq!(sm.line_of_path("a.c.z"), Some(8));
        assert_eq!(sm.line_of_path("p[1]"), Some(13));
        assert_eq!(sm.line_of_path("p[1].name"), Some(14));
        // Missing leaf: deepest existing part.
        assert_eq!(sm.line_of_path("p[1].enabled"), Some(13));
        assert_eq!(sm.line_of_path("nope"), None);
    }

    #[test]
    fn reverse_lookup_and_removal() {
        let sm = SourceMap::parse(DOC).unwrap();
        let at = |needle: &str| {
            let s = DOC.find(needle).unwrap();
            s..s + needle.len()
        };
        let hit = sm.locate_span(Some(&at("z"))).unwrap();
        assert_eq!(format_path(&hit.path), "a.c.z");
        let hit = sm.locate_span(Some(&at("\"two\""))).unwrap();
        assert_eq!(format_path(&hit.path), "p[1].name");
        let hit = sm.locate_span(Some(&at("5"))).unwrap();
        assert_eq!(format_path(&hit.path), "a.t.v[1]");
        assert_eq!(format_path(&hit.removal_path), "a.t");
        // Removing `b.y = [...]` blanks both of its lines and nothing else.
        let hit = sm.locate_span(Some(&at("y"))).unwrap();
        assert_eq!(format_path(&hit.path), "a.b.y");
        assert_eq!(hit.removal.len(), 1);
        assert_eq!(&DOC[hit.removal[0].clone()], "b.y = [1, 2,\n  3]");
        // Removing a table blanks its header and its statements.
        let header = DOC.find("[a.c]").unwrap() + 3;
        let hit = sm.locate_span(Some(&(header..header + 1))).unwrap();
        assert_eq!(format_path(&hit.path), "a.c");
        let removed: Vec<&str> = hit.removal.iter().map(|r| &DOC[r.clone()]).collect();
        assert_eq!(removed, vec!["[a.c]", "z = \"s\""]);
        assert!(sm.locate_span(None).unwrap().path.is_empty());
    }
}
