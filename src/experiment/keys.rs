//! Every key an experiment file may hold, read off the types it is read into (the serde
//! derive of [`ExperimentFile`] and of each test's configuration, less the fields a file may
//! not set), so that the reference page `docs/EXPERIMENTS.md` is tested against them and
//! cannot drift from them.
//!
//! The walk is a serde deserializer that answers every request with a placeholder and
//! notes the path: a struct tells its field names, an option is taken as given, a list
//! holds one element, an enum tells its variants.

use std::cell::RefCell;

use serde::de::{self, DeserializeSeed, IntoDeserializer, Visitor};
use serde::Deserialize;

use super::file::ExperimentFile;
use crate::lab::{dispatch, LabTest, TestKind, TestVisitor};

/// What a key holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum KeyKind {
    /// A number.
    Number,
    /// An integer count.
    Integer,
    /// `true` or `false`.
    Boolean,
    /// Text.
    Text,
    /// One of these names.
    OneOf(Vec<&'static str>),
    /// A list of what the key's `[]` entries hold.
    List,
    /// A table of its own keys.
    Table,
    /// A table of free keys (the sweep).
    FreeTable,
}

/// One key of the schema: its dotted path (a list's elements as `key[]`) and what it holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SchemaKey {
    /// The dotted path, e.g. `soilbag.loading.strain_rate`.
    pub path: String,
    /// What it holds.
    pub kind: KeyKind,
}

/// Every key of an experiment file: the top level's, then each test's section.
pub fn schema_keys() -> Vec<SchemaKey> {
    struct Section;
    impl TestVisitor for Section {
        type Output = Vec<SchemaKey>;
        fn visit<T: LabTest>(self) -> Vec<SchemaKey> {
            let mut keys = vec![SchemaKey { path: T::NAME.into(), kind: KeyKind::Table }];
            keys.extend(
                section_keys::<T>()
                    .into_iter()
                    .map(|k| SchemaKey { path: format!("{}.{}", T::NAME, k.path), kind: k.kind }),
            );
            keys
        }
    }
    let mut keys = walk::<ExperimentFile>();
    for &t in TestKind::ALL {
        keys.extend(dispatch(t, Section));
    }
    keys
}

/// The keys of test `T`'s section, relative to it: its configuration's fields, less those a
/// file may not set ([`LabTest::FIXED_KEYS`], `preset`, `engine`), a renamed field under its
/// key ([`LabTest::RENAMED_KEYS`]).
pub fn section_keys<T: LabTest>() -> Vec<SchemaKey> {
    let under = |path: &str, key: &str| {
        path == key || path.starts_with(&format!("{key}.")) || path.starts_with(&format!("{key}["))
    };
    let fixed = T::FIXED_KEYS.iter().map(|f| f.0).chain(["preset", "engine"]);
    let fixed: Vec<&str> = fixed.collect();
    let mut out = Vec::new();
    for k in walk::<T::Config>() {
        if fixed.iter().any(|f| under(&k.path, f)) {
            continue;
        }
        match T::RENAMED_KEYS.iter().find(|(_, field)| under(&k.path, field)) {
            Some((key, field)) => out.push(SchemaKey { path: k.path.replacen(field, key, 1), kind: k.kind }),
            None => out.push(k),
        }
    }
    out
}

/// The keys of `T` as serde reads it, in its order.
fn walk<'de, T: Deserialize<'de>>() -> Vec<SchemaKey> {
    let out = RefCell::new(Vec::new());
    // The walk cannot fail: every request is answered.
    let _ = T::deserialize(Walker { path: String::new(), out: &out });
    out.into_inner()
}

struct Walker<'a> {
    path: String,
    out: &'a RefCell<Vec<SchemaKey>>,
}

impl Walker<'_> {
    fn note(&self, kind: KeyKind) {
        if !self.path.is_empty() {
            self.out.borrow_mut().push(SchemaKey { path: self.path.clone(), kind });
        }
    }

    fn child(&self, name: &str) -> Self {
        let path = if self.path.is_empty() { name.to_string() } else { format!("{}.{name}", self.path) };
        Walker { path, out: self.out }
    }
}

/// The walk's error type (never produced by the walk itself).
#[derive(Debug)]
struct WalkError(String);

impl std::fmt::Display for WalkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for WalkError {}

impl de::Error for WalkError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        WalkError(msg.to_string())
    }
}

macro_rules! leaf {
    ($($method:ident => $kind:expr, $visit:ident($value:expr);)*) => {
        $(fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, WalkError> {
            self.note($kind);
            visitor.$visit($value)
        })*
    };
}

impl<'de> de::Deserializer<'de> for Walker<'_> {
    type Error = WalkError;

    leaf! {
        deserialize_f64 => KeyKind::Number, visit_f64(1.0);
        deserialize_f32 => KeyKind::Number, visit_f32(1.0);
        deserialize_u64 => KeyKind::Integer, visit_u64(1);
        deserialize_u32 => KeyKind::Integer, visit_u32(1);
        deserialize_u16 => KeyKind::Integer, visit_u16(1);
        deserialize_u8 => KeyKind::Integer, visit_u8(1);
        deserialize_i64 => KeyKind::Integer, visit_i64(1);
        deserialize_i32 => KeyKind::Integer, visit_i32(1);
        deserialize_i16 => KeyKind::Integer, visit_i16(1);
        deserialize_i8 => KeyKind::Integer, visit_i8(1);
        deserialize_bool => KeyKind::Boolean, visit_bool(true);
        deserialize_str => KeyKind::Text, visit_str("text");
        deserialize_string => KeyKind::Text, visit_str("text");
        deserialize_char => KeyKind::Text, visit_char('x');
    }

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, WalkError> {
        self.note(KeyKind::Text);
        visitor.visit_str("text")
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, WalkError> {
        visitor.visit_some(self)
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, WalkError> {
        self.note(KeyKind::List);
        let element = Walker { path: format!("{}[]", self.path), out: self.out };
        visitor.visit_seq(OneElement(Some(element)))
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, WalkError> {
        self.note(KeyKind::FreeTable);
        visitor.visit_map(de::value::MapDeserializer::<std::iter::Empty<((), ())>, WalkError>::new(std::iter::empty()))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, WalkError> {
        self.note(KeyKind::Table);
        visitor.visit_map(Fields { walker: self, fields, next: 0 })
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, WalkError> {
        self.note(KeyKind::OneOf(variants.to_vec()));
        let first = variants.first().copied().unwrap_or("");
        visitor.visit_enum(first.into_deserializer())
    }

    serde::forward_to_deserialize_any! {
        i128 u128 bytes byte_buf unit unit_struct newtype_struct tuple tuple_struct identifier ignored_any
    }
}

/// A list of one element, walked.
struct OneElement<'a>(Option<Walker<'a>>);

impl<'de> de::SeqAccess<'de> for OneElement<'_> {
    type Error = WalkError;

    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<Option<T::Value>, WalkError> {
        self.0.take().map(|w| seed.deserialize(w)).transpose()
    }
}

/// A struct's fields, each walked.
struct Fields<'a> {
    walker: Walker<'a>,
    fields: &'static [&'static str],
    next: usize,
}

impl<'de> de::MapAccess<'de> for Fields<'_> {
    type Error = WalkError;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, WalkError> {
        match self.fields.get(self.next) {
            Some(&f) => seed.deserialize(f.into_deserializer()).map(Some),
            None => Ok(None),
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, WalkError> {
        let f = self.fields[self.next];
        self.next += 1;
        seed.deserialize(self.walker.child(f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_walk_finds_the_top_keys_the_sections_and_their_nested_keys() {
        let keys = schema_keys();
        let kind = |p: &str| keys.iter().find(|k| k.path == p).map(|k| k.kind.clone());
        assert_eq!(
            kind("test"),
            Some(KeyKind::OneOf(vec![
                "soil_biaxial",
                "bag_tensile",
                "bag_friction",
                "soilbag",
                "stacked_shear",
                "soilbag_wall"
            ]))
        );
        assert_eq!(kind("seed"), Some(KeyKind::Integer));
        assert_eq!(kind("parallel"), Some(KeyKind::Boolean));
        assert_eq!(kind("sweep"), Some(KeyKind::FreeTable));
        assert_eq!(kind("soilbag"), Some(KeyKind::Table));
        assert_eq!(kind("soilbag.loading.strain_rate"), Some(KeyKind::Number));
        assert_eq!(kind("soilbag.soil.grading.dmin"), Some(KeyKind::Number));
        assert_eq!(kind("soilbag.confining_kpa"), Some(KeyKind::List));
        assert_eq!(kind("soilbag.confining_kpa[]"), Some(KeyKind::Number));
        assert_eq!(kind("bag_friction.bag_types[]"), Some(KeyKind::OneOf(vec!["overlapping", "non_overlapping"])));
        assert_eq!(kind("stacked_shear.bag.soil.grading.dmax"), Some(KeyKind::Number));
        // No key twice.
        let mut paths: Vec<&str> = keys.iter().map(|k| k.path.as_str()).collect();
        paths.sort_unstable();
        let n = paths.len();
        paths.dedup();
        assert_eq!(paths.len(), n);
    }
}
