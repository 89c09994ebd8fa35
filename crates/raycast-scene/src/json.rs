//! The JSON form of the scene description: the same schema as the TOML form, read by
//! `jsonc-parser` (its strict options: RFC 8259 without comments, trailing or missing
//! commas, unquoted keys, single-quoted strings, hexadecimal or `+` numbers; nesting
//! bounded) into the same value tree (`crate::tree`) as TOML, so every later error —
//! unknown key, wrong type, bad value, missing key, undefined variable — is located in the
//! JSON file at the bytes of its key or value.
//!
//! The tree: objects are tables and arrays arrays, in the file's order; numbers keep their
//! kind as written (an integer has no `.` and no exponent, as in TOML); strings are
//! unescaped. What TOML has no form of is a located error: `null`, a key given twice in
//! one object, a raw control character in a string (RFC 8259 §7 asks for an escape).

use crate::tree::{At, DeError, Entry, Node, Value};
use jsonc_parser::ast;
use jsonc_parser::common::Ranged;
use std::borrow::Cow;

/// Whether the file `file` names is read as JSON (by its `.json` extension).
pub(crate) fn is_json(file: &str) -> bool {
    std::path::Path::new(file)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
}

/// The parser's options: JSON as RFC 8259 writes it, nothing of JSONC or JSON5.
fn strict() -> jsonc_parser::ParseOptions {
    jsonc_parser::ParseOptions {
        allow_comments: false,
        allow_loose_object_property_names: false,
        allow_trailing_commas: false,
        allow_missing_commas: false,
        allow_single_quoted_strings: false,
        allow_hexadecimal_numbers: false,
        allow_unary_plus_numbers: false,
    }
}

/// The tree of the JSON scene `text`. A syntax error has bytes and no key; a value TOML
/// has no form of has its key path.
pub(crate) fn parse(text: &str) -> Result<Node<'_>, DeError> {
    // RFC 8259 section 8.1: a parser may ignore a leading byte order mark.
    let skip = if text.starts_with('\u{feff}') {
        '\u{feff}'.len_utf8()
    } else {
        0
    };
    let body = &text[skip..];
    let parsed = jsonc_parser::parse_to_ast(body, &Default::default(), &strict()).map_err(|e| {
        let at = skip + e.range().start;
        let message = e.kind().to_string();
        let mut chars = message.chars();
        let message = chars.next().map_or_else(String::new, |c| {
            c.to_lowercase().chain(chars).collect::<String>()
        });
        DeError::at(at..at, message)
    })?;
    let Some(root) = parsed.value else {
        return Err(DeError::at(
            skip..skip,
            "expected a value, found the end of the file",
        ));
    };
    let reader = Reader { text, skip };
    if !matches!(root, ast::Value::Object(_)) {
        let at = reader.range(root.range());
        return Err(DeError::at(at, "a scene is a JSON object (`{ … }`)"));
    }
    reader.value(root, &At::Root)
}

/// Turns the parser's tree into the value tree, with byte ranges into the file.
struct Reader<'t> {
    text: &'t str,
    /// Bytes before what the parser read (a byte order mark).
    skip: usize,
}

impl<'t> Reader<'t> {
    fn range(&self, r: jsonc_parser::common::Range) -> std::ops::Range<usize> {
        self.skip + r.start..self.skip + r.end
    }

    /// A string's value, refusing raw control characters.
    fn string(&self, s: ast::StringLit<'t>) -> Result<Cow<'t, str>, DeError> {
        let span = self.range(s.range);
        let raw = &self.text[span.clone()];
        if let Some(k) = raw.find(|c: char| c < ' ') {
            let at = span.start + k;
            return Err(DeError::at(
                at..at,
                "control character in a string (write it as an escape such as `\\n`)",
            ));
        }
        Ok(s.value)
    }

    fn value(&self, v: ast::Value<'t>, at: &At<'_>) -> Result<Node<'t>, DeError> {
        let span = self.range(v.range());
        let value = match v {
            ast::Value::NullKeyword(_) => {
                return Err(DeError {
                    key: Some(at.to_string()),
                    ..DeError::at(
                        span,
                        "`null` is not a value (leave the key out for its default)",
                    )
                });
            }
            ast::Value::BooleanLit(b) => Value::Bool(b.value),
            ast::Value::NumberLit(n) => {
                if n.value.contains(['.', 'e', 'E']) {
                    let x: f64 = n
                        .value
                        .parse()
                        .map_err(|_| DeError::at(span.clone(), "invalid floating-point number"))?;
                    Value::Float(x)
                } else {
                    let i: i64 = n
                        .value
                        .parse()
                        .map_err(|_| DeError::at(span.clone(), "integer number overflowed"))?;
                    Value::Int(i)
                }
            }
            ast::Value::StringLit(s) => Value::Str(self.string(s)?),
            ast::Value::Array(a) => {
                // The parser reads `[1 2]` as `[1, 2]` whatever its options: elements need
                // a comma between them.
                for w in a.elements.windows(2) {
                    let (end, next) = (self.skip + w[0].end(), self.skip + w[1].start());
                    if !self.text[end..next].contains(',') {
                        return Err(DeError::at(end..end, "expected comma"));
                    }
                }
                Value::Array(
                    (a.elements.into_iter().enumerate())
                        .map(|(k, e)| self.value(e, &At::Index(at, k)))
                        .collect::<Result<_, _>>()?,
                )
            }
            ast::Value::Object(o) => {
                let mut entries: Vec<Entry<'t>> = Vec::with_capacity(o.properties.len());
                for p in o.properties {
                    let (key, key_range) = match p.name {
                        ast::ObjectPropName::String(s) => {
                            let r = s.range;
                            (self.string(s)?, r)
                        }
                        ast::ObjectPropName::Word(w) => (Cow::Borrowed(w.value), w.range),
                    };
                    let key_span = self.range(key_range);
                    if entries.iter().any(|e| e.key == key) {
                        let at = key_span.start;
                        return Err(DeError::at(
                            at..at,
                            format!("duplicate key `{}`", key.escape_debug()),
                        ));
                    }
                    let value = self.value(p.value, &At::Key(at, &key))?;
                    entries.push(Entry {
                        key,
                        key_span,
                        value,
                    });
                }
                Value::Table(entries)
            }
        };
        Ok(Node { span, value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The tree as a `toml::Value`, to compare with what was written.
    fn data(n: &Node<'_>) -> toml::Value {
        match &n.value {
            Value::Bool(b) => toml::Value::Boolean(*b),
            Value::Int(i) => toml::Value::Integer(*i),
            Value::Float(x) => toml::Value::Float(*x),
            Value::Str(s) => toml::Value::String(s.to_string()),
            Value::Datetime(d) => toml::Value::String(d.clone()),
            Value::Array(items) => toml::Value::Array(items.iter().map(data).collect()),
            Value::Table(entries) => toml::Value::Table(
                entries
                    .iter()
                    .map(|e| (e.key.to_string(), data(&e.value)))
                    .collect(),
            ),
        }
    }

    fn error(json: &str) -> String {
        let e = parse(json).unwrap_err();
        let src = crate::error::Source::new("t.json", json);
        src.de_error(e).to_string()
    }

    #[test]
    fn keys_and_values_keep_their_bytes() {
        let json = "{\n  \"object\": [\n    {\"shape\": \"sphere\", \"radius\": 2}\n  ]\n}\n";
        let root = parse(json).unwrap();
        let object = &root.get("object").unwrap();
        let Value::Array(items) = &object.value else {
            panic!("{object:?}")
        };
        let sphere = &items[0];
        assert_eq!(
            &json[sphere.span.clone()],
            "{\"shape\": \"sphere\", \"radius\": 2}"
        );
        let radius = sphere.entry("radius").unwrap();
        assert_eq!(&json[radius.key_span.clone()], "\"radius\"");
        assert_eq!(&json[radius.value.span.clone()], "2");
        assert!(matches!(radius.value.value, Value::Int(2)));
        // Numbers keep their kind; strings are unescaped.
        let t = parse(r#"{"a": 2.0, "b": 2e0, "c": "q\"\\\/\n\u00e9\ud83d\ude00"}"#).unwrap();
        assert!(matches!(t.get("a").unwrap().value, Value::Float(2.0)));
        assert!(matches!(t.get("b").unwrap().value, Value::Float(2.0)));
        assert_eq!(t.get("c").unwrap().as_str(), Some("q\"\\/\né😀"));
    }

    /// A JSON value, to generate.
    #[derive(Clone, Debug)]
    enum J {
        Bool(bool),
        Int(i64),
        Float(f64),
        Str(String),
        Arr(Vec<J>),
        Obj(Vec<(String, J)>),
    }

    /// Any characters, often those that need escapes or mean something to TOML (proptest's
    /// own `String`s leave control characters out).
    fn text() -> impl Strategy<Value = String> {
        let special = proptest::sample::select(vec![
            '"', '\\', '\n', '\r', '\t', '\u{0}', '\u{1f}', '\u{7f}', '$', '.', '=', '#', '\'',
            '[', ' ', 'é', '😀',
        ]);
        proptest::collection::vec(prop_oneof![any::<char>(), special], 0..8)
            .prop_map(String::from_iter)
    }

    fn j() -> impl Strategy<Value = J> {
        let leaf = prop_oneof![
            any::<bool>().prop_map(J::Bool),
            any::<i64>().prop_map(J::Int),
            any::<f64>()
                .prop_filter("finite", |x| x.is_finite())
                .prop_map(J::Float),
            text().prop_map(J::Str),
        ];
        leaf.prop_recursive(4, 32, 5, |inner| {
            prop_oneof![
                proptest::collection::vec(inner.clone(), 0..5).prop_map(J::Arr),
                proptest::collection::btree_map(text(), inner, 0..5)
                    .prop_map(|m| J::Obj(m.into_iter().collect())),
            ]
        })
    }

    /// `s` as a JSON string, characters past U+FFFF as surrogate-pair escapes.
    fn json_string(s: &str) -> String {
        let mut out = "\"".to_owned();
        for c in s.chars() {
            match c {
                '"' => out.push_str("\\\""),
                '\\' => out.push_str("\\\\"),
                c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
                c if (c as u32) > 0xffff => {
                    let mut units = [0; 2];
                    for u in c.encode_utf16(&mut units) {
                        out.push_str(&format!("\\u{u:04X}"));
                    }
                }
                c => out.push(c),
            }
        }
        out + "\""
    }

    fn json_text(v: &J) -> String {
        match v {
            J::Bool(b) => b.to_string(),
            J::Int(i) => i.to_string(),
            J::Float(x) => format!("{x:?}"),
            J::Str(s) => json_string(s),
            J::Arr(items) => format!(
                "[{}]",
                items.iter().map(json_text).collect::<Vec<_>>().join(",")
            ),
            J::Obj(members) => format!(
                "{{ {} }}",
                members
                    .iter()
                    .map(|(k, v)| format!("{}: {}", json_string(k), json_text(v)))
                    .collect::<Vec<_>>()
                    .join(",\n")
            ),
        }
    }

    fn toml_value(v: &J) -> toml::Value {
        match v {
            J::Bool(b) => toml::Value::Boolean(*b),
            J::Int(i) => toml::Value::Integer(*i),
            J::Float(x) => toml::Value::Float(*x),
            J::Str(s) => toml::Value::String(s.clone()),
            J::Arr(items) => toml::Value::Array(items.iter().map(toml_value).collect()),
            J::Obj(members) => toml::Value::Table(
                members
                    .iter()
                    .map(|(k, v)| (k.clone(), toml_value(v)))
                    .collect(),
            ),
        }
    }

    proptest::proptest! {
        /// Any JSON object reads into a tree holding the same data.
        #[test]
        fn json_reads_back_as_its_data(
            members in proptest::collection::btree_map(text(), j(), 0..6),
        ) {
            let root = J::Obj(members.into_iter().collect());
            let json = json_text(&root);
            let tree = parse(&json).map_err(|e| e.message).unwrap();
            proptest::prop_assert_eq!(data(&tree), toml_value(&root));
        }
    }

    #[test]
    fn syntax_errors_are_located() {
        let cases = [
            (
                "",
                "t.json:1:1: expected a value, found the end of the file",
            ),
            ("[1]", "t.json:1:1: a scene is a JSON object (`{ … }`)"),
            ("{\"a\": 1,}", "t.json:1:8: trailing commas are not allowed"),
            (
                "{\"a\" 1}",
                "t.json:1:6: expected colon after the string or word in object property",
            ),
            ("{\"a\": [1 2]}", "t.json:1:9: expected comma"),
            ("{\"a\": 01}", "t.json:1:8: expected comma"),
            ("{\"a\": 1.}", "t.json:1:9: expected digit"),
            (
                "{\"a\": -}",
                "t.json:1:8: expected digit following negative sign",
            ),
            ("{\"a\": nul}", "t.json:1:7: unexpected token"),
            ("{\"a\": \"x}", "t.json:1:7: unterminated string literal"),
            ("{\"a\": \"\\q\"}", "t.json:1:8: invalid escape"),
            (
                "{\"a\": 'x'}",
                "t.json:1:7: single-quoted strings are not allowed",
            ),
            ("{a: 1}", "t.json:1:2: expected string for object property"),
            ("{\"a\": 1 // c\n}", "t.json:1:9: comments are not allowed"),
            (
                "{\"a\": 0x1}",
                "t.json:1:7: hexadecimal numbers are not allowed",
            ),
            (
                "{\"a\": \"a\tb\"}",
                "t.json:1:9: control character in a string (write it as an escape such as `\\n`)",
            ),
            (
                "{\"a\": 1} x",
                "t.json:1:10: text cannot contain more than one JSON value",
            ),
            ("{\n\"a\": 1,\n\"a\": 2}", "t.json:3:1: duplicate key `a`"),
            (
                "{\"é\": [ null]}",
                "t.json:1:9: key `é[0]`: `null` is not a value (leave the key out for its default)",
            ),
            (
                "{\"a\": 99999999999999999999}",
                "t.json:1:7: integer number overflowed",
            ),
        ];
        let wrong: Vec<String> = cases
            .iter()
            .filter_map(|(json, want)| {
                let got = error(json);
                (got != *want).then(|| format!("{json:?}\n  got:  {got}\n  want: {want}"))
            })
            .collect();
        assert!(wrong.is_empty(), "{}", wrong.join("\n"));
        let deep = format!("{{\"a\": {}{}}}", "[".repeat(10_000), "]".repeat(10_000));
        assert!(error(&deep).contains("nesting depth"), "{}", error(&deep));
        // A byte order mark is skipped, and locations still count it.
        assert_eq!(
            error("\u{feff}{\"a\" 1}"),
            "t.json:1:7: expected colon after the string or word in object property"
        );
    }
}
