//! One run's configuration from an experiment file, the same way for every test: the
//! preset serialised, the file's section merged onto it key by key, and the whole read back
//! as the test's configuration, refusing unknown keys and naming the failing key's path;
//! then the test's own checks. A key's name is the configuration's field name.

use super::file::ExperimentFile;
use super::{plain_words, InputError, Source, SweepKey};
use crate::engine::EngineKind;
use crate::lab::{LabTest, Preset, TestKind, TestVisitor};

/// The keys of every test's section that the file's top level sets.
const TOP_LEVEL_KEYS: [(&str, &str); 2] =
    [("preset", "the top-level key preset sets it"), ("engine", "the top-level key engine sets it")];

/// An error about `key`, at its line: the sweep entry's if the key is swept, else the
/// key's own (or its table's) in the file.
pub(super) fn at(source: &Source, sweep: &[SweepKey], key: &str, message: String) -> InputError {
    let line = sweep.iter().find(|s| s.key == key).map(|s| s.line).or_else(|| source.key_line(key).map(|l| l.0));
    InputError { file: source.file.clone(), line, key: Some(key.into()), message }
}

/// The top level of `table` (a whole file, a sweep point's values set), checked: its keys,
/// and no section of another test than its own.
pub(super) fn read_file(
    source: &Source,
    table: &toml::Table,
    sweep: &[SweepKey],
) -> Result<ExperimentFile, InputError> {
    let mut top = table.clone();
    top.retain(|k, _| TestKind::parse(k).is_err());
    let file: ExperimentFile = serde_path_to_error::deserialize(toml::Value::Table(top)).map_err(|e| {
        let path = path_of(e.path());
        let message = plain_words(e.inner().message().trim());
        match path.is_empty() {
            true => InputError { file: source.file.clone(), line: None, key: None, message },
            false => at(source, sweep, &path, format!("{path}: {message}")),
        }
    })?;
    let section = file.test.name();
    for &other in TestKind::ALL {
        if other != file.test && table.contains_key(other.name()) {
            let line = source.key_line(other.name()).map(|l| l.0);
            return Err(InputError {
                file: source.file.clone(),
                line,
                key: Some(other.name().into()),
                message: format!(
                    "[{}] is the section of test \"{}\", but this file has test = \"{section}\": its keys go in [{section}]",
                    other.name(),
                    other.name()
                ),
            });
        }
    }
    if let Some(o) = &file.output {
        if let Some(s) = o.checkpoint_seconds {
            if !(s.is_finite() && s >= 0.0) {
                let key = "output.checkpoint_seconds";
                return Err(at(source, sweep, key, format!("{key} = {s}: allowed a finite number >= 0")));
            }
        }
        if o.dir.as_ref().is_some_and(|d| d.trim().is_empty()) {
            return Err(at(source, sweep, "output.dir", "output.dir = \"\": allowed a folder name".into()));
        }
    }
    Ok(file)
}

/// A path as serde_path_to_error gives it, as a dotted key (`bond.kn`, `confining_kpa[1]`);
/// empty at the top.
fn path_of(p: &serde_path_to_error::Path) -> String {
    let s = p.to_string();
    if s == "." {
        String::new()
    } else {
        s
    }
}

/// A path as serde_ignored gives it, as a dotted key.
fn ignored_key(p: &serde_ignored::Path) -> String {
    use serde_ignored::Path;
    match p {
        Path::Root => String::new(),
        Path::Seq { parent, index } => format!("{}[{index}]", ignored_key(parent)),
        Path::Map { parent, key } => match ignored_key(parent) {
            up if up.is_empty() => key.clone(),
            up => format!("{up}.{key}"),
        },
        Path::Some { parent } | Path::NewtypeStruct { parent } | Path::NewtypeVariant { parent } => ignored_key(parent),
    }
}

/// The value at the dotted `path` of `table`, if there.
fn get<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let (head, rest) = match path.split_once('.') {
        Some((h, r)) => (h, Some(r)),
        None => (path, None),
    };
    match (table.get(head)?, rest) {
        (v, None) => Some(v),
        (toml::Value::Table(t), Some(r)) => get(t, r),
        _ => None,
    }
}

/// Takes the value at the dotted `path` out of `table`.
fn take(table: &mut toml::Table, path: &str) -> Option<toml::Value> {
    match path.split_once('.') {
        None => table.remove(path),
        Some((head, rest)) => match table.get_mut(head)? {
            toml::Value::Table(t) => take(t, rest),
            _ => None,
        },
    }
}

/// Merges `over` onto `base`: tables key by key, anything else replaced.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Reads the configuration of the test for one run ([`configure`]): the file's top level
/// `file`, the whole `table` (a sweep point's values set), and the swept keys.
pub struct Configure<'a> {
    /// The file, for messages.
    pub source: &'a Source,
    /// Its top level.
    pub file: &'a ExperimentFile,
    /// All its keys.
    pub table: &'a toml::Table,
    /// The swept keys, whose errors are located at their sweep entry.
    pub sweep: &'a [SweepKey],
}

/// The configuration of one run, checked, as its TOML section.
pub(super) fn configure<T: LabTest>(
    source: &Source,
    file: &ExperimentFile,
    table: &toml::Table,
    sweep: &[SweepKey],
) -> Result<toml::Value, InputError> {
    let name = T::NAME;
    let at = |key: &str, message: String| at(source, sweep, key, message);
    let mut section = match table.get(name) {
        None => toml::Table::new(),
        Some(toml::Value::Table(t)) => t.clone(),
        Some(other) => return Err(at(name, format!("{name} = {other}: allowed a table of the test's keys"))),
    };
    for (old, field) in T::RENAMED_KEYS {
        if let Some(v) = take(&mut section, old) {
            super::sweep::set_path(&mut section, field, v).map_err(|m| at(&format!("{name}.{old}"), m))?;
        }
    }
    for (key, why) in TOP_LEVEL_KEYS.iter().chain(T::FIXED_KEYS) {
        if get(&section, key).is_some() {
            let k = format!("{name}.{key}");
            return Err(at(&k, format!("{k}: not a key of the {} test: {why}", name.replace('_', " "))));
        }
    }
    let preset = T::preset(file.preset.unwrap_or(Preset::Paper), file.engine.unwrap_or(EngineKind::DEFAULT));
    let internal = |e: String| InputError {
        file: source.file.clone(),
        line: None,
        key: None,
        message: format!("the {name} preset as TOML: {e}"),
    };
    let mut value = toml::Table::try_from(&preset).map_err(|e| internal(e.to_string()))?;
    merge(&mut value, section);
    let mut unknown: Vec<String> = Vec::new();
    let mut note = |p: serde_ignored::Path| unknown.push(ignored_key(&p));
    let read = serde_ignored::Deserializer::new(toml::Value::Table(value), &mut note);
    let read: Result<T::Config, _> = serde_path_to_error::deserialize(read);
    let mut cfg = read.map_err(|e| {
        let key = format!("{name}.{}", path_of(e.path()));
        at(&plain_key(&key), format!("{key}: {}", plain_words(e.inner().message().trim())))
    })?;
    let first = unknown.iter().map(|u| format!("{name}.{u}")).min_by_key(|k| source.key_line(&plain_key(k)));
    if let Some(key) = first {
        let (parent, last) = key.rsplit_once('.').unwrap_or(("", &key));
        let parent = plain_key(parent).replacen(name, "", 1);
        let parent = parent.strip_prefix('.').unwrap_or(&parent);
        let names: Vec<String> = super::keys::section_keys::<T>()
            .into_iter()
            .filter_map(|k| match k.path.rsplit_once('.') {
                Some((up, leaf)) if up == parent && !leaf.contains('[') => Some(format!("`{leaf}`")),
                None if parent.is_empty() && !k.path.contains('[') => Some(format!("`{}`", k.path)),
                _ => None,
            })
            .collect();
        return Err(at(&plain_key(&key), format!("{key}: unknown key `{last}`; allowed: {}", names.join(", "))));
    }
    if let Some(seed) = file.seed {
        T::set_seed(&mut cfg, seed).map_err(|why| at("seed", format!("seed: {why}; allowed only for soil tests")))?;
    }
    T::check(&cfg).map_err(|e| {
        super::locate(source, file.test, sweep, &e).unwrap_or_else(|| InputError {
            file: source.file.clone(),
            line: None,
            key: None,
            message: e.to_string(),
        })
    })?;
    for (key, message) in T::warnings(&cfg) {
        let full = format!("{name}.{key}");
        let at = source.key_line(&full).map_or(String::new(), |(line, _)| format!("{line}:"));
        crate::errln!("warning: {}:{at} {}", source.file, message.replace(&key, &full));
    }
    toml::Value::try_from(&cfg).map_err(|e| internal(e.to_string()))
}

/// A dotted key without its list indices (`soil_phi[1].confining_kpa` is
/// `soil_phi.confining_kpa`), as the file's lines are found by.
pub(super) fn plain_key(key: &str) -> String {
    let mut out = String::with_capacity(key.len());
    let mut depth = 0;
    for c in key.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            c if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

impl TestVisitor for Configure<'_> {
    type Output = Result<toml::Value, InputError>;
    fn visit<T: LabTest>(self) -> Self::Output {
        configure::<T>(self.source, self.file, self.table, self.sweep)
    }
}
