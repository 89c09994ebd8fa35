//! The JSON form of the scene description: the same schema as the TOML form, read by
//! translating the JSON text into equivalent TOML text and parsing that, with a map from
//! every byte of the TOML text back to the JSON value (or key) it came from. Every later
//! error — unknown key, wrong type, bad value, missing key, undefined variable — is thus
//! located in the JSON file through [`crate::error::Source`], like a variable's value is
//! located at its `"$key"` (see `crate::vars`; the two maps compose: variables are
//! substituted in the translated TOML, then its offsets map to the JSON file).
//!
//! The translation: the root object's objects become `[table]`s (`"vars"` → `[vars]`), its
//! non-empty arrays of objects become arrays of tables (`"object": [{…}, {…}]` →
//! `[[object]]` twice, so error key paths count them as in TOML), every other root member a
//! root key; nested objects are inline tables, arrays inline arrays; strings are re-escaped
//! as TOML basic strings; numbers are copied as written (JSON's number grammar is a subset
//! of TOML's decimal integers and floats, so integers stay integers and floats floats);
//! `null`, which TOML has no form of, is a located error, as is a key given twice.
//!
//! The reader is a small recursive descent over RFC 8259's grammar (sections 2 to 7)
//! rather than a crate: the translation needs the byte range of every key and value and
//! each number's text as written, which `serde_json` does not keep, and the grammar is
//! short enough to check here line by line.

use crate::SceneError;
use crate::error::{Shift, Source};
use std::fmt::Write;
use std::ops::Range;

/// Deeper nesting is an error (it is no scene, and it bounds the reader's recursion).
const MAX_DEPTH: usize = 64;

/// Whether the file `file` names is read as JSON (by its `.json` extension).
pub(crate) fn is_json(file: &str) -> bool {
    std::path::Path::new(file)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
}

/// A JSON scene as TOML text, with the map from the TOML back to the JSON.
#[derive(Debug)]
pub(crate) struct Translation {
    /// The TOML text.
    pub toml: String,
    /// Covers every byte of `toml`: each emitted piece and the JSON bytes it stands for.
    pub map: Vec<Shift>,
}

impl Translation {
    /// The TOML to parse, locating into the JSON `text` of `file`.
    pub fn source<'a>(&'a self, file: &'a str, text: &'a str) -> Source<'a> {
        Source {
            text: &self.toml,
            translated: Some((text, &self.map)),
            ..Source::new(file, text)
        }
    }
}

/// Translates the JSON scene `text` of `file` into TOML.
pub(crate) fn to_toml(text: &str, file: &str) -> Result<Translation, SceneError> {
    let src = Source::new(file, text);
    let mut reader = Reader {
        src,
        b: text.as_bytes(),
        i: 0,
    };
    // RFC 8259 section 8.1: a parser may ignore a leading byte order mark.
    if text.starts_with('\u{feff}') {
        reader.i = '\u{feff}'.len_utf8();
    }
    reader.ws();
    let root = reader.value(0)?;
    reader.ws();
    if reader.i < reader.b.len() {
        return Err(reader.syntax("unexpected text after the scene object"));
    }
    let Kind::Object(members) = &root.kind else {
        return Err(syntax(
            &src,
            root.span.start,
            "a scene is a JSON object (`{ … }`)",
        ));
    };
    let mut w = Writer {
        src,
        out: String::with_capacity(text.len() * 2),
        map: Vec::new(),
    };
    // Offset 0 of the TOML, where a missing root key is reported, stands for the root object.
    let open = root.span.start..root.span.start + 1;
    w.piece("\n", open);
    let table_array = |v: &Value| match &v.kind {
        Kind::Array(items) => {
            !items.is_empty() && items.iter().all(|i| matches!(i.kind, Kind::Object(_)))
        }
        _ => false,
    };
    // Root keys first: in TOML, keys after a `[table]` header belong to that table.
    for m in members {
        if !matches!(m.value.kind, Kind::Object(_)) && !table_array(&m.value) {
            w.member(m, None)?;
            w.piece("\n", m.value.span.clone());
        }
    }
    for m in members {
        match &m.value.kind {
            Kind::Object(inner) => {
                w.header("[", m, &m.value, "]\n");
                w.members_as_lines(inner, &path_key(&m.key))?;
            }
            Kind::Array(items) if table_array(&m.value) => {
                for (k, item) in items.iter().enumerate() {
                    let Kind::Object(inner) = &item.kind else {
                        continue;
                    };
                    w.header("[[", m, item, "]]\n");
                    w.members_as_lines(inner, &format!("{}[{k}]", path_key(&m.key)))?;
                }
            }
            _ => {}
        }
    }
    let end = root.span.end.saturating_sub(1)..root.span.end;
    w.piece("\n", end);
    Ok(Translation {
        toml: w.out,
        map: w.map,
    })
}

/// A JSON value and its byte range.
#[derive(Debug)]
struct Value {
    span: Range<usize>,
    kind: Kind,
}

#[derive(Debug)]
enum Kind {
    Null,
    Bool(bool),
    /// The text is the span's.
    Number,
    String(String),
    Array(Vec<Value>),
    Object(Vec<Member>),
}

/// `"key": value`, with the key's range (quotes included).
#[derive(Debug)]
struct Member {
    key: String,
    key_span: Range<usize>,
    value: Value,
}

fn syntax(src: &Source<'_>, at: usize, problem: &str) -> SceneError {
    let (line, col) = src.line_col(at);
    SceneError::Syntax {
        file: src.file.to_owned(),
        line,
        col,
        problem: problem.to_owned(),
    }
}

/// RFC 8259's grammar over the bytes of the file.
struct Reader<'a> {
    src: Source<'a>,
    b: &'a [u8],
    i: usize,
}

impl Reader<'_> {
    fn syntax(&self, problem: &str) -> SceneError {
        syntax(&self.src, self.i, problem)
    }

    /// What the byte at the cursor is, for messages.
    fn found(&self) -> String {
        match self.src.text.get(self.i..).and_then(|r| r.chars().next()) {
            None => "the end of the file".to_owned(),
            Some(c) => format!("`{}`", one_line(&c.to_string())),
        }
    }

    /// Section 2: insignificant whitespace.
    fn ws(&mut self) {
        while matches!(self.b.get(self.i), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.i += 1;
        }
    }

    fn literal(&mut self, word: &str) -> bool {
        if self.b[self.i..].starts_with(word.as_bytes()) {
            self.i += word.len();
            true
        } else {
            false
        }
    }

    /// Section 3: a value (the cursor on its first byte).
    fn value(&mut self, depth: usize) -> Result<Value, SceneError> {
        if depth > MAX_DEPTH {
            return Err(self.syntax(&format!("nested deeper than {MAX_DEPTH} levels")));
        }
        let start = self.i;
        let kind = match self.b.get(self.i) {
            Some(b'{') => self.object(depth)?,
            Some(b'[') => self.array(depth)?,
            Some(b'"') => Kind::String(self.string()?),
            Some(b'-' | b'0'..=b'9') => self.number()?,
            _ if self.literal("true") => Kind::Bool(true),
            _ if self.literal("false") => Kind::Bool(false),
            _ if self.literal("null") => Kind::Null,
            _ => {
                return Err(self.syntax(&format!("expected a value, found {}", self.found())));
            }
        };
        Ok(Value {
            span: start..self.i,
            kind,
        })
    }

    /// Section 4: an object; a key given twice is an error (the RFC leaves it open).
    fn object(&mut self, depth: usize) -> Result<Kind, SceneError> {
        self.i += 1;
        let mut members: Vec<Member> = Vec::new();
        self.ws();
        if self.b.get(self.i) == Some(&b'}') {
            self.i += 1;
            return Ok(Kind::Object(members));
        }
        loop {
            if self.b.get(self.i) != Some(&b'"') {
                return Err(self.syntax(&format!(
                    "expected a key (a string), found {}",
                    self.found()
                )));
            }
            let key_start = self.i;
            let key = self.string()?;
            let key_span = key_start..self.i;
            if members.iter().any(|m| m.key == key) {
                return Err(syntax(
                    &self.src,
                    key_start,
                    &format!("duplicate key `{}`", one_line(&key)),
                ));
            }
            self.ws();
            if self.b.get(self.i) != Some(&b':') {
                return Err(self.syntax(&format!(
                    "expected `:` after the key, found {}",
                    self.found()
                )));
            }
            self.i += 1;
            self.ws();
            let value = self.value(depth + 1)?;
            members.push(Member {
                key,
                key_span,
                value,
            });
            if self.separator_or_close(b'}', "`,` or `}` after a member")? {
                return Ok(Kind::Object(members));
            }
        }
    }

    /// After an element of an array or a member of an object: a `,` (and the blanks after
    /// it, false) or the closing byte `close` (true); anything else is a syntax error
    /// saying `expected {what}`.
    fn separator_or_close(&mut self, close: u8, what: &str) -> Result<bool, SceneError> {
        self.ws();
        match self.b.get(self.i) {
            Some(b',') => {
                self.i += 1;
                self.ws();
                Ok(false)
            }
            Some(&b) if b == close => {
                self.i += 1;
                Ok(true)
            }
            _ => Err(self.syntax(&format!("expected {what}, found {}", self.found()))),
        }
    }

    /// Section 5: an array.
    fn array(&mut self, depth: usize) -> Result<Kind, SceneError> {
        self.i += 1;
        let mut items = Vec::new();
        self.ws();
        if self.b.get(self.i) == Some(&b']') {
            self.i += 1;
            return Ok(Kind::Array(items));
        }
        loop {
            items.push(self.value(depth + 1)?);
            if self.separator_or_close(b']', "`,` or `]` after an element")? {
                return Ok(Kind::Array(items));
            }
        }
    }

    fn digits(&mut self) -> usize {
        let start = self.i;
        while self.b.get(self.i).is_some_and(u8::is_ascii_digit) {
            self.i += 1;
        }
        self.i - start
    }

    /// Section 6: `-? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?`.
    fn number(&mut self) -> Result<Kind, SceneError> {
        let start = self.i;
        if self.b[self.i] == b'-' {
            self.i += 1;
        }
        let int_start = self.i;
        match self.digits() {
            0 => return Err(self.syntax("expected digits in a number")),
            n if n > 1 && self.b[int_start] == b'0' => {
                return Err(syntax(
                    &self.src,
                    int_start,
                    "a number must not start with a leading zero",
                ));
            }
            _ => {}
        }
        if self.b.get(self.i) == Some(&b'.') {
            self.i += 1;
            if self.digits() == 0 {
                return Err(self.syntax("expected digits after the decimal point"));
            }
        }
        if matches!(self.b.get(self.i), Some(b'e' | b'E')) {
            self.i += 1;
            if matches!(self.b.get(self.i), Some(b'+' | b'-')) {
                self.i += 1;
            }
            if self.digits() == 0 {
                return Err(self.syntax("expected digits in the exponent"));
            }
        }
        debug_assert!(self.i > start);
        Ok(Kind::Number)
    }

    fn hex4(&mut self) -> Result<u32, SceneError> {
        let digits = self
            .src
            .text
            .get(self.i..self.i + 4)
            .filter(|h| h.bytes().all(|c| c.is_ascii_hexdigit()));
        let Some(h) = digits else {
            return Err(self.syntax("expected four hex digits after `\\u`"));
        };
        self.i += 4;
        u32::from_str_radix(h, 16).map_err(|_| self.syntax("expected four hex digits"))
    }

    /// Section 7: a string (the cursor on its opening quote), unescaped.
    fn string(&mut self) -> Result<String, SceneError> {
        let open = self.i;
        self.i += 1;
        let mut out = String::new();
        loop {
            let run = self.i;
            while self
                .b
                .get(self.i)
                .is_some_and(|&c| c != b'"' && c != b'\\' && c >= 0x20)
            {
                self.i += 1;
            }
            // Runs end at ASCII bytes, so they are whole characters.
            out.push_str(&self.src.text[run..self.i]);
            match self.b.get(self.i) {
                None => return Err(syntax(&self.src, open, "unterminated string")),
                Some(b'"') => {
                    self.i += 1;
                    return Ok(out);
                }
                Some(b'\\') => {
                    let at = self.i;
                    self.i += 1;
                    let c = match self.b.get(self.i) {
                        Some(b'"') => '"',
                        Some(b'\\') => '\\',
                        Some(b'/') => '/',
                        Some(b'b') => '\u{8}',
                        Some(b'f') => '\u{c}',
                        Some(b'n') => '\n',
                        Some(b'r') => '\r',
                        Some(b't') => '\t',
                        Some(b'u') => {
                            self.i += 1;
                            let hi = self.hex4()?;
                            let code = if (0xd800..0xdc00).contains(&hi) {
                                // A surrogate pair: `\uD83D\uDE00`.
                                if !self.literal("\\u") {
                                    return Err(syntax(&self.src, at, "unpaired surrogate escape"));
                                }
                                let lo = self.hex4()?;
                                if !(0xdc00..0xe000).contains(&lo) {
                                    return Err(syntax(&self.src, at, "unpaired surrogate escape"));
                                }
                                0x10000 + ((hi - 0xd800) << 10) + (lo - 0xdc00)
                            } else {
                                hi
                            };
                            let c = char::from_u32(code).ok_or_else(|| {
                                syntax(&self.src, at, "unpaired surrogate escape")
                            })?;
                            out.push(c);
                            continue;
                        }
                        None => return Err(syntax(&self.src, open, "unterminated string")),
                        Some(_) => {
                            let c = self.src.text[self.i..].chars().next().unwrap_or('?');
                            let problem =
                                format!("unknown escape `\\{}`", one_line(&c.to_string()));
                            return Err(syntax(&self.src, at, &problem));
                        }
                    };
                    self.i += 1;
                    out.push(c);
                }
                Some(_) => {
                    return Err(self.syntax(
                        "control character in a string (write it as an escape such as `\\n`)",
                    ));
                }
            }
        }
    }
}

/// Emits TOML and the map back to the JSON.
struct Writer<'a> {
    src: Source<'a>,
    out: String,
    map: Vec<Shift>,
}

impl Writer<'_> {
    /// Appends `toml`, standing for the JSON bytes `json`.
    fn piece(&mut self, toml: &str, json: Range<usize>) {
        if toml.is_empty() {
            return;
        }
        self.map.push(Shift {
            at: self.out.len(),
            new_len: toml.len(),
            old_at: json.start,
            old_len: json.len(),
        });
        self.out.push_str(toml);
    }

    /// A table header (`[key]` or `[[key]]`) for the object `table`, a member of `m`: the
    /// brackets stand for the object (where a table's missing keys are reported), the key
    /// for the JSON key.
    fn header(&mut self, open: &str, m: &Member, table: &Value, close: &str) {
        let brace = table.span.start..table.span.start + 1;
        self.piece(open, brace.clone());
        self.piece(&toml_key(&m.key), m.key_span.clone());
        self.piece(close, brace);
    }

    /// The members of a table, one `key = value` line each; `path` is the table's key path.
    fn members_as_lines(&mut self, members: &[Member], path: &str) -> Result<(), SceneError> {
        for m in members {
            self.member(m, Some(path))?;
            self.piece("\n", m.value.span.clone());
        }
        Ok(())
    }

    /// `key = value`; `table` is the enclosing table's key path (none at the root).
    fn member(&mut self, m: &Member, table: Option<&str>) -> Result<(), SceneError> {
        let key = path_key(&m.key);
        let at = table.map_or_else(|| key.clone(), |t| format!("{t}.{key}"));
        self.piece(&toml_key(&m.key), m.key_span.clone());
        self.piece(" = ", m.key_span.clone());
        self.value(&m.value, &at)
    }

    /// An inline value; `at` is its key path.
    fn value(&mut self, v: &Value, at: &str) -> Result<(), SceneError> {
        let span = v.span.clone();
        let first = span.start..span.start + 1;
        let last = span.end - 1..span.end;
        match &v.kind {
            Kind::Null => {
                return Err(self.src.invalid(
                    span,
                    at,
                    "`null` is not a value (leave the key out for its default)",
                ));
            }
            Kind::Bool(b) => self.piece(if *b { "true" } else { "false" }, span),
            Kind::Number => {
                let text = &self.src.text[span.clone()];
                self.piece(text, span);
            }
            Kind::String(s) => self.piece(&toml_string(s), span),
            Kind::Array(items) => {
                self.piece("[", first);
                for (k, item) in items.iter().enumerate() {
                    if k > 0 {
                        self.piece(", ", item.span.clone());
                    }
                    self.value(item, &format!("{at}[{k}]"))?;
                }
                self.piece("]", last);
            }
            Kind::Object(members) => {
                self.piece("{ ", first);
                for (k, m) in members.iter().enumerate() {
                    if k > 0 {
                        self.piece(", ", m.key_span.clone());
                    }
                    self.piece(&toml_key(&m.key), m.key_span.clone());
                    self.piece(" = ", m.key_span.clone());
                    self.value(&m.value, &format!("{at}.{}", path_key(&m.key)))?;
                }
                self.piece(" }", last);
            }
        }
        Ok(())
    }
}

/// `key` in a key path of a message (which is one line).
fn path_key(key: &str) -> String {
    one_line(key)
}

/// `s` with its control characters escaped, so a message stays on one line.
fn one_line(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// `key` as a TOML key: bare when it can be, else a basic string.
fn toml_key(key: &str) -> String {
    let bare = !key.is_empty()
        && key
            .bytes()
            .all(|c| c.is_ascii_alphanumeric() || c == b'_' || c == b'-');
    if bare {
        key.to_owned()
    } else {
        toml_string(key)
    }
}

/// `s` as a TOML basic string (TOML 1.0, "String"): `"` and `\` escaped, and every control
/// character (U+0000 to U+001F and U+007F, which TOML does not allow raw).
fn toml_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c < ' ' || c == '\u{7f}' => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn toml(json: &str) -> Result<String, String> {
        to_toml(json, "t.json")
            .map(|t| t.toml)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn tables_arrays_of_tables_and_inline_values() {
        let json = r#"{"object": [{"shape": "sphere", "radius": 1, "transform": {"scale": [1.5, 2e0, 3]}},
                       {"shape": "plane"}], "camera": {"eye": [0, 1, 5]}, "list": [], "b": true}"#;
        assert_eq!(
            toml(json).unwrap(),
            "\nlist = []\nb = true\n\
             [[object]]\nshape = \"sphere\"\nradius = 1\ntransform = { scale = [1.5, 2e0, 3] }\n\
             [[object]]\nshape = \"plane\"\n[camera]\neye = [0, 1, 5]\n\n"
        );
    }

    #[test]
    fn strings_and_keys_are_escaped_for_toml() {
        let json = r#"{"a b": "q\"\\\/\n\t\u0001\u007f\u00e9\ud83d\ude00", "$x": "$x"}"#;
        assert_eq!(
            toml(json).unwrap(),
            "\n\"a b\" = \"q\\\"\\\\/\\n\\t\\u0001\\u007Fé😀\"\n\"$x\" = \"$x\"\n\n"
        );
        // What TOML reads back is what JSON said.
        let t: toml::Table = toml::from_str(&toml(json).unwrap()).unwrap();
        assert_eq!(t["a b"].as_str(), Some("q\"\\/\n\t\u{1}\u{7f}é😀"));
    }

    #[test]
    fn every_toml_byte_maps_into_the_json() {
        let json = "{\n  \"object\": [\n    {\"shape\": \"sphere\", \"radius\": 2}\n  ]\n}\n";
        let t = to_toml(json, "t.json").unwrap();
        let mut end = 0;
        for s in &t.map {
            assert_eq!(s.at, end, "contiguous");
            end += s.new_len;
            assert!(s.old_at + s.old_len <= json.len());
        }
        assert_eq!(end, t.toml.len());
        let value = t.toml.find("2\n").unwrap();
        assert_eq!(
            crate::error::to_file(&t.map, value),
            json.find('2').unwrap()
        );
        let header = t.toml.find("[[object]]").unwrap();
        assert_eq!(
            crate::error::to_file(&t.map, header),
            json.find("{\"shape").unwrap()
        );
        let key = t.toml.find("radius").unwrap();
        assert_eq!(
            crate::error::to_file(&t.map, key + 2),
            json.find("\"radius").unwrap()
        );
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
        /// Any JSON object translates to TOML that reads back as the same data, and its
        /// map covers the TOML and stays inside the JSON.
        #[test]
        fn translations_read_back_as_the_json_data(
            members in proptest::collection::btree_map(text(), j(), 0..6),
        ) {
            let root = J::Obj(members.into_iter().collect());
            let json = json_text(&root);
            let t = to_toml(&json, "t.json").map_err(|e| e.to_string()).unwrap();
            let back: toml::Table = toml::from_str(&t.toml).unwrap();
            proptest::prop_assert_eq!(toml::Value::Table(back), toml_value(&root));
            let covered: usize = t.map.iter().map(|s| s.new_len).sum();
            proptest::prop_assert_eq!(covered, t.toml.len());
            proptest::prop_assert!(t.map.iter().all(|s| s.old_at + s.old_len <= json.len()));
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
            (
                "{\"a\": 1,}",
                "t.json:1:9: expected a key (a string), found `}`",
            ),
            (
                "{\"a\" 1}",
                "t.json:1:6: expected `:` after the key, found `1`",
            ),
            (
                "{\"a\": [1 2]}",
                "t.json:1:10: expected `,` or `]` after an element, found `2`",
            ),
            (
                "{\"a\": 1 \"b\": 2}",
                "t.json:1:9: expected `,` or `}` after a member, found `\"`",
            ),
            (
                "{\"a\": 01}",
                "t.json:1:7: a number must not start with a leading zero",
            ),
            (
                "{\"a\": 1.}",
                "t.json:1:9: expected digits after the decimal point",
            ),
            ("{\"a\": -}", "t.json:1:8: expected digits in a number"),
            ("{\"a\": 1e}", "t.json:1:9: expected digits in the exponent"),
            ("{\"a\": nul}", "t.json:1:7: expected a value, found `n`"),
            ("{\"a\": \"x}", "t.json:1:7: unterminated string"),
            ("{\"a\": \"\\q\"}", "t.json:1:8: unknown escape `\\q`"),
            (
                "{\"a\": \"\\ud800\"}",
                "t.json:1:8: unpaired surrogate escape",
            ),
            (
                "{\"a\": \"\\u12\"}",
                "t.json:1:10: expected four hex digits after `\\u`",
            ),
            (
                "{\"a\": \"a\tb\"}",
                "t.json:1:9: control character in a string (write it as an escape such as `\\n`)",
            ),
            (
                "{\"a\": 1} x",
                "t.json:1:10: unexpected text after the scene object",
            ),
            ("{\n\"a\": 1,\n\"a\": 2}", "t.json:3:1: duplicate key `a`"),
            (
                "{\"é\": [ null]}",
                "t.json:1:9: key `é[0]`: `null` is not a value (leave the key out for its default)",
            ),
        ];
        for (json, want) in cases {
            assert_eq!(toml(json).unwrap_err(), want, "{json:?}");
        }
        let deep = format!("{{\"a\": {}{}}}", "[".repeat(100), "]".repeat(100));
        assert!(
            toml(&deep)
                .unwrap_err()
                .contains("nested deeper than 64 levels")
        );
    }
}
