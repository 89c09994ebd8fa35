//! The spanned value tree every scene file is read into, and the serde deserializer that
//! reads the description's structs from it.
//!
//! A [`Node`] is a value (boolean, integer, float, string, array or table with its keys in
//! the file's order) with the byte range it came from; table keys keep their own ranges.
//! TOML is parsed by `toml`'s [`DeTable::parse`](toml::de::DeTable::parse) and copied into
//! this tree ([`Node::from_toml`]); variables are substituted on the tree (`crate::vars`);
//! then [`decode`] deserializes any `Deserialize` type from a node. Its errors
//! ([`DeError`]) carry the byte range and the key path they are about (`object[2].radius`),
//! found as the deserializer walks down, so no error has to be located after the fact.
//! [`toml::Spanned`] fields get the range of their value, as they do from `toml` itself.

use serde::de::{self, DeserializeSeed, Expected, IntoDeserializer, Unexpected, Visitor};
use std::borrow::Cow;
use std::fmt;
use std::ops::Range;

/// A value and the bytes it came from.
#[derive(Clone, Debug)]
pub(crate) struct Node<'a> {
    pub span: Range<usize>,
    pub value: Value<'a>,
}

/// What a [`Node`] holds.
#[derive(Clone, Debug)]
pub(crate) enum Value<'a> {
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(Cow<'a, str>),
    /// A TOML date or time, as written; no key takes one.
    Datetime(String),
    Array(Vec<Node<'a>>),
    /// Entries in the file's order.
    Table(Vec<Entry<'a>>),
}

/// `key = value` in a table, with the key's bytes.
#[derive(Clone, Debug)]
pub(crate) struct Entry<'a> {
    pub key: Cow<'a, str>,
    pub key_span: Range<usize>,
    pub value: Node<'a>,
}

impl<'a> Node<'a> {
    /// The tree of a parsed TOML value; an integer beyond `i64` is an error at its bytes.
    pub fn from_toml(v: toml::Spanned<toml::de::DeValue<'a>>) -> Result<Self, DeError> {
        use toml::de::DeValue;
        let span = v.span();
        let value = match v.into_inner() {
            DeValue::String(s) => Value::Str(s),
            DeValue::Integer(i) => Value::Int(
                i64::from_str_radix(i.as_str(), i.radix())
                    .map_err(|_| DeError::at(span.clone(), "integer number overflowed"))?,
            ),
            DeValue::Float(f) => {
                let x: f64 = f
                    .as_str()
                    .parse()
                    .map_err(|_| DeError::at(span.clone(), "invalid floating-point number"))?;
                if x.is_infinite() && !f.as_str().contains("inf") {
                    return Err(DeError::at(span, "floating-point number overflowed"));
                }
                Value::Float(x)
            }
            DeValue::Boolean(b) => Value::Bool(b),
            DeValue::Datetime(d) => Value::Datetime(d.to_string()),
            DeValue::Array(items) => Value::Array(
                items
                    .into_iter()
                    .map(Self::from_toml)
                    .collect::<Result<_, _>>()?,
            ),
            DeValue::Table(t) => Value::Table(Self::entries(t)?),
        };
        Ok(Self { span, value })
    }

    /// The entries of a parsed TOML table.
    pub fn entries(t: toml::de::DeTable<'a>) -> Result<Vec<Entry<'a>>, DeError> {
        t.into_iter()
            .map(|(k, v)| {
                Ok(Entry {
                    key_span: k.span(),
                    key: k.into_inner(),
                    value: Self::from_toml(v)?,
                })
            })
            .collect()
    }

    /// The same tree, borrowing nothing.
    pub fn into_owned(self) -> Node<'static> {
        let value = match self.value {
            Value::Bool(b) => Value::Bool(b),
            Value::Int(i) => Value::Int(i),
            Value::Float(x) => Value::Float(x),
            Value::Str(s) => Value::Str(Cow::Owned(s.into_owned())),
            Value::Datetime(d) => Value::Datetime(d),
            Value::Array(items) => Value::Array(items.into_iter().map(Self::into_owned).collect()),
            Value::Table(entries) => Value::Table(
                entries
                    .into_iter()
                    .map(|e| Entry {
                        key: Cow::Owned(e.key.into_owned()),
                        key_span: e.key_span,
                        value: e.value.into_owned(),
                    })
                    .collect(),
            ),
        };
        Node {
            span: self.span,
            value,
        }
    }

    /// The entries, when this is a table.
    pub fn table(&self) -> Option<&[Entry<'a>]> {
        match &self.value {
            Value::Table(t) => Some(t),
            _ => None,
        }
    }

    /// The entry `key` of this table.
    pub fn entry(&self, key: &str) -> Option<&Entry<'a>> {
        self.table()?.iter().find(|e| e.key == key)
    }

    /// The value of `key` in this table.
    pub fn get(&self, key: &str) -> Option<&Node<'a>> {
        self.entry(key).map(|e| &e.value)
    }

    /// The string this node holds.
    pub fn as_str(&self) -> Option<&str> {
        match &self.value {
            Value::Str(s) => Some(s),
            _ => None,
        }
    }

    /// What this value is, for messages (serde's words).
    fn unexpected(&self) -> Unexpected<'_> {
        match &self.value {
            Value::Bool(b) => Unexpected::Bool(*b),
            Value::Int(i) => Unexpected::Signed(*i),
            Value::Float(x) => Unexpected::Float(*x),
            Value::Str(s) => Unexpected::Str(s),
            Value::Datetime(_) => Unexpected::Other("datetime"),
            Value::Array(_) => Unexpected::Seq,
            Value::Table(_) => Unexpected::Map,
        }
    }

    /// A type error about this node: it is not `what`.
    pub fn not_a(&self, what: &str) -> DeError {
        de::Error::invalid_type(self.unexpected(), &what)
    }
}

/// Where a node sits: the key path of messages (`object[2].transform.scale`), built only
/// when an error needs it.
#[derive(Clone, Copy, Debug)]
pub(crate) enum At<'p> {
    Root,
    Key(&'p At<'p>, &'p str),
    Index(&'p At<'p>, usize),
}

impl fmt::Display for At<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Root => Ok(()),
            Self::Key(Self::Root, k) => f.write_str(&one_line(k)),
            Self::Key(p, k) => write!(f, "{p}.{}", one_line(k)),
            Self::Index(p, i) => write!(f, "{p}[{i}]"),
        }
    }
}

/// `s` with its control characters escaped, so a key path stays on one line.
fn one_line(s: &str) -> Cow<'_, str> {
    if s.chars().any(char::is_control) {
        Cow::Owned(s.escape_debug().to_string())
    } else {
        Cow::Borrowed(s)
    }
}

/// What went wrong, for the callers that reword it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Problem {
    /// A key the struct does not take; the struct's keys.
    UnknownKey(String, &'static [&'static str]),
    /// A key the struct needs is absent.
    MissingKey(&'static str),
    Other,
}

/// A deserialization error: the message, and (once known) the bytes and key path it is
/// about.
#[derive(Clone, Debug)]
pub(crate) struct DeError {
    pub span: Option<Range<usize>>,
    pub key: Option<String>,
    pub problem: Problem,
    pub message: String,
}

impl DeError {
    /// An error at `span` (key path still to come).
    pub fn at(span: Range<usize>, message: impl Into<String>) -> Self {
        Self {
            span: Some(span),
            key: None,
            problem: Problem::Other,
            message: message.into(),
        }
    }

    /// Fills in the location of an error raised while reading the node at `at`, `span`: a
    /// missing key is the table's key path and that key.
    fn locate(mut self, span: &Range<usize>, at: &At<'_>) -> Self {
        if self.key.is_none() {
            self.key = Some(match (&self.problem, at) {
                (Problem::MissingKey(k), At::Root) => (*k).to_owned(),
                (Problem::MissingKey(k), at) => format!("{at}.{k}"),
                _ => at.to_string(),
            });
        }
        if self.span.is_none() {
            self.span = Some(span.clone());
        }
        self
    }
}

impl fmt::Display for DeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for DeError {}

/// A user's word for what a Rust type expects (`f32` is "a number").
fn plain(expected: &dyn Expected) -> String {
    let e = expected.to_string();
    match e.as_str() {
        "f32" | "f64" => "a number".to_owned(),
        "u8" | "u16" | "u32" | "u64" | "usize" => "a whole number ≥ 0".to_owned(),
        "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number".to_owned(),
        "a borrowed string" => "a string".to_owned(),
        "a boolean" => "`true` or `false`".to_owned(),
        _ => e,
    }
}

impl de::Error for DeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Self {
            span: None,
            key: None,
            problem: Problem::Other,
            message: msg.to_string(),
        }
    }

    fn invalid_type(unexp: Unexpected<'_>, exp: &dyn Expected) -> Self {
        Self::custom(format_args!(
            "invalid type: {unexp}, expected {}",
            plain(exp)
        ))
    }

    fn invalid_value(unexp: Unexpected<'_>, exp: &dyn Expected) -> Self {
        Self::custom(format_args!(
            "invalid value: {unexp}, expected {}",
            plain(exp)
        ))
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        Self {
            problem: Problem::UnknownKey(field.to_owned(), expected),
            ..Self::custom(format_args!(
                "unknown field `{field}`, {}{}",
                one_of(expected),
                did_you_mean(field, expected)
            ))
        }
    }

    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        Self::custom(format_args!(
            "unknown variant `{variant}`, {}{}",
            one_of(expected),
            did_you_mean(variant, expected)
        ))
    }

    fn missing_field(field: &'static str) -> Self {
        Self {
            problem: Problem::MissingKey(field),
            ..Self::custom(format_args!("missing field `{field}`"))
        }
    }
}

/// serde's wording of a list of names: "expected `a`", "expected `a` or `b`", "expected one
/// of `a`, `b`, `c`".
pub(crate) fn one_of(names: &[&str]) -> String {
    match names {
        [] => "there are none".to_owned(),
        [a] => format!("expected `{a}`"),
        [a, b] => format!("expected `{a}` or `{b}`"),
        _ => format!(
            "expected one of {}",
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The name of `names` closest to `word`, when it is close enough to be a misspelling: at
/// most a third of its letters edited (at least one), by the optimal-string-alignment
/// distance of `strsim` (transposed letters count as one edit).
pub(crate) fn nearest<'n>(word: &str, names: &[&'n str]) -> Option<&'n str> {
    let limit = (word.chars().count() / 3).max(1);
    names
        .iter()
        .map(|n| (strsim::osa_distance(word, n), *n))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, n)| n)
}

/// `" (did you mean `x`?)"` for the nearest name, or nothing.
pub(crate) fn did_you_mean(word: &str, names: &[&str]) -> String {
    nearest(word, names).map_or_else(String::new, |n| format!(" (did you mean `{n}`?)"))
}

/// Deserializes a `T` from `node`, which sits at `at`.
pub(crate) fn decode<'de, T: de::Deserialize<'de>>(
    node: &Node<'_>,
    at: &At<'_>,
) -> Result<T, DeError> {
    T::deserialize(De {
        node,
        at: *at,
        skip: &[],
    })
}

/// Deserializes a `T` from the table `node` (at `at`) without its keys in `skip` (read
/// separately), so `T`'s unknown-key errors list `T`'s own keys only.
pub(crate) fn decode_without<'de, T: de::Deserialize<'de>>(
    node: &Node<'_>,
    at: &At<'_>,
    skip: &'static [&'static str],
) -> Result<T, DeError> {
    T::deserialize(De {
        node,
        at: *at,
        skip,
    })
}

/// The fields a struct takes, as its derived `Deserialize` names them.
pub(crate) fn fields_of<'de, T: de::Deserialize<'de>>() -> &'static [&'static str] {
    struct Probe;
    #[derive(Debug)]
    struct Found(&'static [&'static str]);
    impl fmt::Display for Found {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("fields")
        }
    }
    impl std::error::Error for Found {}
    impl de::Error for Found {
        fn custom<M: fmt::Display>(_: M) -> Self {
            Self(&[])
        }
    }
    impl<'de> de::Deserializer<'de> for Probe {
        type Error = Found;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Found> {
            Err(Found(&[]))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Found> {
            Err(Found(fields))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
            byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map enum
            identifier ignored_any
        }
    }
    match T::deserialize(Probe) {
        Err(Found(fields)) => fields,
        Ok(_) => &[],
    }
}

/// The deserializer over one node.
struct De<'n, 'a, 'p> {
    node: &'n Node<'a>,
    at: At<'p>,
    /// Keys of a table left out (read by the caller).
    skip: &'static [&'static str],
}

impl De<'_, '_, '_> {
    fn located<T>(&self, r: Result<T, DeError>) -> Result<T, DeError> {
        r.map_err(|e| e.locate(&self.node.span, &self.at))
    }
}

impl<'de> IntoDeserializer<'de, DeError> for De<'_, '_, '_> {
    type Deserializer = Self;
    fn into_deserializer(self) -> Self {
        self
    }
}

impl<'de> de::Deserializer<'de> for De<'_, '_, '_> {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let r = match &self.node.value {
            Value::Bool(b) => visitor.visit_bool(*b),
            Value::Int(i) => visitor.visit_i64(*i),
            Value::Float(x) => visitor.visit_f64(*x),
            Value::Str(s) => visitor.visit_str(s),
            Value::Datetime(_) => Err(self.node.not_a(&plain(&visitor))),
            Value::Array(items) => visitor.visit_seq(Seq {
                items,
                next: 0,
                at: &self.at,
            }),
            Value::Table(entries) => visitor.visit_map(Map {
                entries,
                next: 0,
                at: &self.at,
                skip: self.skip,
            }),
        };
        self.located(r)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_some(self)
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, DeError> {
        // serde's arrays read `len` elements and leave the rest: more is an error here.
        if let Value::Array(items) = &self.node.value
            && items.len() > len
        {
            let want = plain(&visitor);
            let e = de::Error::invalid_length(items.len(), &want.as_str());
            return self.located(Err(e));
        }
        self.deserialize_any(visitor)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        _: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        if serde_spanned::de::is_spanned(name) {
            let span = self.node.span.clone();
            return visitor.visit_map(serde_spanned::de::SpannedDeserializer::new(self, span));
        }
        self.deserialize_any(visitor)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _: &'static str,
        _: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        let r = match &self.node.value {
            Value::Str(s) => visitor.visit_enum(s.as_ref().into_deserializer()),
            _ => Err(self.node.not_a("a string")),
        };
        self.located(r)
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_unit()
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
        byte_buf unit unit_struct seq tuple_struct map identifier
    }
}

struct Seq<'n, 'a, 'p> {
    items: &'n [Node<'a>],
    next: usize,
    at: &'p At<'p>,
}

impl<'de> de::SeqAccess<'de> for Seq<'_, '_, '_> {
    type Error = DeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, DeError> {
        let Some(node) = self.items.get(self.next) else {
            return Ok(None);
        };
        let at = At::Index(self.at, self.next);
        self.next += 1;
        seed.deserialize(De {
            node,
            at,
            skip: &[],
        })
        .map(Some)
        .map_err(|e| e.locate(&node.span, &at))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.items.len() - self.next)
    }
}

struct Map<'n, 'a, 'p> {
    entries: &'n [Entry<'a>],
    next: usize,
    at: &'p At<'p>,
    skip: &'static [&'static str],
}

impl<'de> de::MapAccess<'de> for Map<'_, '_, '_> {
    type Error = DeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, DeError> {
        while self
            .entries
            .get(self.next)
            .is_some_and(|e| self.skip.contains(&e.key.as_ref()))
        {
            self.next += 1;
        }
        let Some(e) = self.entries.get(self.next) else {
            return Ok(None);
        };
        let key: de::value::StrDeserializer<'_, DeError> = e.key.as_ref().into_deserializer();
        seed.deserialize(key)
            .map(Some)
            .map_err(|err| err.locate(&e.key_span, &At::Key(self.at, &e.key)))
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, DeError> {
        let e = &self.entries[self.next];
        self.next += 1;
        let at = At::Key(self.at, &e.key);
        seed.deserialize(De {
            node: &e.value,
            at,
            skip: &[],
        })
        .map_err(|err| err.locate(&e.value.span, &at))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;
    use toml::Spanned;

    fn tree(text: &str) -> Node<'_> {
        let t = toml::de::DeTable::parse(text).unwrap();
        let span = t.span();
        Node {
            span,
            value: Value::Table(Node::entries(t.into_inner()).unwrap()),
        }
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Ball {
        radius: Spanned<f32>,
        center: Option<[f32; 3]>,
        sheets: Option<u8>,
    }

    #[test]
    fn errors_carry_the_key_path_and_the_bytes() {
        let text = "[[ball]]\nradius = 1\n[[ball]]\nradius = \"big\"\n";
        let t = tree(text);
        let balls = t.get("ball").unwrap();
        let e = decode::<Vec<Ball>>(balls, &At::Key(&At::Root, "ball")).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("ball[1].radius"));
        assert_eq!(&text[e.span.unwrap()], "\"big\"");
        assert_eq!(e.message, "invalid type: string \"big\", expected a number");
        let t = tree("radius = 2\ncentre = [0, 0, 0]\n");
        let e = decode::<Ball>(&t, &At::Root).unwrap_err();
        assert_eq!(
            (e.key.as_deref(), e.message.as_str()),
            (
                Some("centre"),
                "unknown field `centre`, expected one of `radius`, `center`, `sheets` (did you mean `center`?)"
            )
        );
        let t = tree("center = [0, 0, 0, 0]\n");
        let e = decode::<Ball>(&t, &At::Root).unwrap_err();
        assert_eq!(
            (e.key.as_deref(), e.message.as_str()),
            (
                Some("center"),
                "invalid length 4, expected an array of length 3"
            )
        );
        let t = tree("sheets = -1\n");
        let e = decode::<Ball>(&t, &At::Root).unwrap_err();
        assert_eq!(
            e.message,
            "invalid value: integer `-1`, expected a whole number ≥ 0"
        );
        let t = tree("center = [0, 0, 0]\n");
        let e = decode::<Ball>(&t, &At::Root).unwrap_err();
        assert_eq!(
            (e.key.as_deref(), e.problem),
            (Some("radius"), Problem::MissingKey("radius"))
        );
        let ok = decode::<Ball>(&tree("radius = 2.5\n"), &At::Root).unwrap();
        assert_eq!((ok.radius.span(), *ok.radius.get_ref()), (9..12, 2.5));
    }

    #[test]
    fn fields_are_read_from_the_derive() {
        assert_eq!(fields_of::<Ball>(), ["radius", "center", "sheets"]);
    }

    #[test]
    fn the_nearest_name_is_a_close_one() {
        let keys = ["center", "radius", "z_min", "z_max", "phi_max"];
        assert_eq!(nearest("centre", &keys), Some("center"));
        assert_eq!(nearest("raduis", &keys), Some("radius"));
        assert_eq!(nearest("radiuss", &keys), Some("radius"));
        assert_eq!(nearest("zmin", &keys), Some("z_min"));
        assert_eq!(nearest("colour", &keys), None);
        assert_eq!(nearest("x", &keys), None);
    }
}
