//! docs/EXPERIMENTS.md against the experiment schema: every key of the schema is in the
//! page, with what it holds as the schema says, and the page has no key the schema lacks.

use std::collections::BTreeMap;

use soilbag::experiment::keys::{schema_keys, KeyKind, SchemaKey};

/// What a key holds, as the page writes it.
fn holds(key: &SchemaKey, all: &[SchemaKey]) -> String {
    let names = |v: &[&str]| v.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ");
    match &key.kind {
        KeyKind::Number => "number".into(),
        KeyKind::Integer => "integer".into(),
        KeyKind::Boolean => "true/false".into(),
        KeyKind::Text => "text".into(),
        KeyKind::OneOf(v) => format!("one of {}", names(v)),
        KeyKind::Table => "table".into(),
        KeyKind::FreeTable => "table of free keys".into(),
        KeyKind::List => {
            let element = all.iter().find(|k| k.path == format!("{}[]", key.path)).expect("a list has its element");
            let of = match &element.kind {
                KeyKind::Number => "numbers".to_string(),
                KeyKind::Integer => "integers".to_string(),
                KeyKind::Text => "texts".to_string(),
                KeyKind::OneOf(v) => format!("names ({})", names(v)),
                KeyKind::Table => "tables".to_string(),
                other => panic!("{}: a list of {other:?}", key.path),
            };
            format!("list of {of}")
        }
    }
}

/// The page's keys (dotted, list elements' keys under `key[]`) and what each holds.
fn page_keys(text: &str) -> BTreeMap<String, String> {
    let mut keys = BTreeMap::new();
    let mut sections: Vec<String> = Vec::new();
    for line in text.lines() {
        if line.starts_with('#') {
            sections = if line.contains("Top level") { vec![String::new()] } else { Vec::new() };
            // Every `[a.b]` or `[[a.b]]` of the heading.
            let mut rest = line;
            while let Some(k) = rest.find("`[") {
                let after = &rest[k + 1..];
                let end = after.find("]`").expect("a section name ends with ]`");
                let name = &after[..end + 1];
                let path = match name.strip_prefix("[[") {
                    Some(inner) => format!("{}[]", inner.trim_end_matches(']')),
                    None => name.trim_start_matches('[').trim_end_matches(']').to_string(),
                };
                sections.push(path);
                rest = &after[end + 2..];
            }
            continue;
        }
        let Some(row) = line.strip_prefix("| `") else { continue };
        let key = &row[..row.find('`').unwrap()];
        let cells: Vec<&str> = line.split(" | ").collect();
        assert!(cells.len() >= 4, "a row has key, holds, unit, meaning: {line}");
        assert!(!sections.is_empty(), "row `{key}` is under no section");
        for s in &sections {
            let path = if s.is_empty() { key.to_string() } else { format!("{s}.{key}") };
            assert!(keys.insert(path.clone(), cells[1].trim().to_string()).is_none(), "{path} twice in the page");
        }
    }
    keys
}

#[test]
fn the_experiment_reference_page_lists_every_key_of_the_schema_and_no_other() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/EXPERIMENTS.md")).unwrap();
    let page = page_keys(&text);
    let all = schema_keys();
    // A list's scalar elements are described by the list's own row.
    let schema: Vec<&SchemaKey> =
        all.iter().filter(|k| !k.path.ends_with("[]") || matches!(k.kind, KeyKind::Table)).collect();
    let mut missing = Vec::new();
    for k in schema.iter().filter(|k| !k.path.ends_with("[]")) {
        match page.get(&k.path) {
            None => missing.push(k.path.clone()),
            Some(h) => assert_eq!(h, &holds(k, &all), "{}: the page says it holds {h}", k.path),
        }
    }
    assert!(missing.is_empty(), "keys of the schema missing from docs/EXPERIMENTS.md: {missing:?}");
    let known: Vec<&str> = all.iter().map(|k| k.path.as_str()).collect();
    let stale: Vec<&String> = page.keys().filter(|p| !known.contains(&p.as_str())).collect();
    assert!(stale.is_empty(), "keys in docs/EXPERIMENTS.md the schema does not have: {stale:?}");
    assert!(page.len() > 100, "the page lists {} keys", page.len());
}
