//! The text of an experiment file and where its keys are: lines for messages.

use std::ops::Range;

use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// An experiment file's name (for messages) and text.
#[derive(Clone, Debug)]
pub struct Source {
    /// The file as the user named it, or `bundled:NAME`.
    pub file: String,
    /// Its text.
    pub text: String,
}

impl Source {
    /// The 1-based line of byte `offset`.
    pub fn line_of(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
    }

    /// The span of the key at the dotted `path` (e.g. `soilbag.bond.tensile_strength`), if
    /// the file gives it; else of the deepest table on the way that it gives.
    pub fn key_span(&self, path: &str) -> Option<(Range<usize>, bool)> {
        let doc = DeTable::parse(&self.text).ok()?;
        let mut table: &DeTable = doc.get_ref();
        let mut best: Option<Range<usize>> = None;
        let parts: Vec<&str> = path.split('.').collect();
        for (k, part) in parts.iter().enumerate() {
            let Some((key, value)) = table.iter().find(|(key, _)| key.get_ref().as_ref() == *part) else {
                return best.map(|s| (s, false));
            };
            best = Some(key.span());
            if k + 1 == parts.len() {
                return Some((key.span(), true));
            }
            match value.get_ref() {
                DeValue::Table(t) => table = t,
                _ => return Some((key.span(), false)),
            }
        }
        best.map(|s| (s, false))
    }

    /// The line of the key at `path`, and whether the file gives that key itself (and not
    /// just a table on its way).
    pub fn key_line(&self, path: &str) -> Option<(usize, bool)> {
        self.key_span(path).map(|(s, exact)| (self.line_of(s.start), exact))
    }

    /// The dotted path of the deepest key whose key or value contains `offset`.
    pub fn path_at(&self, offset: usize) -> Option<String> {
        let doc = DeTable::parse(&self.text).ok()?;
        let mut path = Vec::new();
        find_path(doc.get_ref(), offset, &mut path);
        if path.is_empty() {
            None
        } else {
            Some(path.join("."))
        }
    }
}

fn contains(span: &Range<usize>, offset: usize) -> bool {
    span.start <= offset && offset < span.end.max(span.start + 1)
}

fn find_path(table: &DeTable, offset: usize, path: &mut Vec<String>) {
    for (key, value) in table.iter() {
        let in_key = contains(&key.span(), offset);
        let in_value = contains(&value.span(), offset);
        if let DeValue::Table(t) = value.get_ref() {
            // Headers `[a.b]` give tables whose span is the header; look inside first.
            let mut inner = vec![key.get_ref().to_string()];
            find_path(t, offset, &mut inner);
            if inner.len() > 1 || in_key || in_value {
                path.extend(inner);
                return;
            }
        } else if in_key || in_value {
            path.push(key.get_ref().to_string());
            if let DeValue::Array(a) = value.get_ref() {
                if let Some(k) = a.iter().position(|v: &Spanned<DeValue>| contains(&v.span(), offset)) {
                    let last = path.pop().unwrap_or_default();
                    path.push(format!("{last}[{k}]"));
                }
            }
            return;
        }
    }
}
