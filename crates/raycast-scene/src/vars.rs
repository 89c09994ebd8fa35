//! Scene variables (the Mitsuba 3 convention): `[vars]` in the file and `-D key=value` on
//! the command line (which wins) define values; a string that is exactly `"$key"` anywhere
//! in the file stands for the value of `key`. Substitution is textual, before the scene is
//! read, so a variable may hold any TOML value (a number, a string, an array) and is then
//! checked like the value written in its place. Locations still point into the file as
//! written: a problem with a substituted value is reported at its `"$key"`.

use crate::SceneError;
use crate::error::Source;
use std::collections::BTreeMap;

/// One substitution: `new_len` bytes at `at` in the substituted text replace `old_len`
/// bytes at `old_at` in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Shift {
    pub at: usize,
    pub new_len: usize,
    pub old_at: usize,
    pub old_len: usize,
}

/// Maps byte `offset` of the substituted text to the file: inside a substitution, the start
/// of its `"$key"`.
pub(crate) fn to_file(shifts: &[Shift], offset: usize) -> usize {
    let k = shifts.partition_point(|s| s.at <= offset);
    match k.checked_sub(1).map(|k| shifts[k]) {
        None => offset,
        Some(s) if offset < s.at + s.new_len => s.old_at,
        Some(s) => offset - (s.at + s.new_len) + s.old_at + s.old_len,
    }
}

/// The reference (`"$key"`, quotes included) that byte `offset` of the substituted text
/// came from, if it lies in a substituted value.
pub(crate) fn reference_at<'a>(
    shifts: &[Shift],
    written: &'a str,
    offset: usize,
) -> Option<&'a str> {
    let k = shifts.partition_point(|s| s.at <= offset).checked_sub(1)?;
    let s = shifts[k];
    (offset < s.at + s.new_len).then(|| &written[s.old_at..s.old_at + s.old_len])
}

/// The name in a `$name` reference, if `s` is one (`$` then a letter or `_`, then letters,
/// digits and `_`).
fn reference(s: &str) -> Option<&str> {
    let name = s.strip_prefix('$')?;
    let mut chars = name.chars();
    let first = chars.next()?;
    ((first.is_ascii_alphabetic() || first == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_'))
    .then_some(name)
}

/// A `-D key=value` value as TOML: a number, boolean, array or quoted string as written,
/// anything else as a string.
fn cli_value(text: &str) -> String {
    let parsed = toml::from_str::<toml::Table>(&format!("v = {text}"));
    match parsed.ok().and_then(|mut t| t.remove("v")) {
        Some(v) => v.to_string(),
        None => toml::Value::String(text.to_owned()).to_string(),
    }
}

/// The text with every `"$key"` replaced, and the substitutions made. `src` is the file as
/// written; `overrides` are the command line's `key=value` pairs.
pub(crate) fn substitute(
    src: &Source<'_>,
    overrides: &[(String, String)],
) -> Result<Option<(String, Vec<Shift>)>, SceneError> {
    let text = src.text;
    if overrides.is_empty() && !text.contains("\"$") {
        return Ok(None);
    }
    // The file's `[vars]` (the file must be TOML to have any).
    let table: toml::Table = toml::from_str(text).map_err(|e| src.toml_error(&e))?;
    let mut vars: BTreeMap<String, String> = BTreeMap::new();
    if let Some(v) = table.get("vars") {
        let Some(v) = v.as_table() else {
            let at = text.find("vars").unwrap_or(0);
            return Err(src.invalid(at..at, "vars", "must be a table of values"));
        };
        for (k, value) in v {
            vars.insert(k.clone(), value.to_string());
        }
    }
    for (k, v) in overrides {
        vars.insert(k.clone(), cli_value(v));
    }
    let mut out = String::with_capacity(text.len());
    let mut shifts = Vec::new();
    let mut copied = 0;
    for (start, end) in basic_strings(text) {
        let Some(name) = reference(&text[start + 1..end - 1]) else {
            continue;
        };
        // A quoted key (`"$x" = 1`) is a key, not a value.
        let after = text[end..].trim_start_matches([' ', '\t']);
        if after.starts_with('=') || after.starts_with('.') {
            continue;
        }
        let Some(value) = vars.get(name) else {
            let known: Vec<&str> = vars.keys().map(String::as_str).collect();
            let known = if known.is_empty() {
                "none are defined: add `[vars]` or `-D key=value`".to_owned()
            } else {
                known.join(", ")
            };
            return Err(src.invalid(
                start..end,
                format!("${name}"),
                format!("undefined variable (known: {known})"),
            ));
        };
        out.push_str(&text[copied..start]);
        shifts.push(Shift {
            at: out.len(),
            new_len: value.len(),
            old_at: start,
            old_len: end - start,
        });
        out.push_str(value);
        copied = end;
    }
    out.push_str(&text[copied..]);
    Ok(Some((out, shifts)))
}

/// Byte ranges (quotes included) of the single-line basic strings `"…"` of TOML `text`,
/// outside comments, literal strings and multi-line strings.
fn basic_strings(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'#' => i = text[i..].find('\n').map_or(b.len(), |n| i + n),
            b'"' | b'\'' if b[i..].starts_with(&[b[i]; 3]) => {
                let q = &text[i..i + 3];
                i = text[i + 3..].find(q).map_or(b.len(), |n| i + 3 + n + 3);
            }
            b'\'' => i = text[i + 1..].find('\'').map_or(b.len(), |n| i + 1 + n + 1),
            b'"' => {
                let start = i;
                i += 1;
                while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                if i < b.len() && b[i] == b'"' {
                    i += 1;
                    out.push((start, i));
                }
            }
            _ => i += 1,
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(text: &str, overrides: &[(&str, &str)]) -> Result<String, String> {
        let src = Source::new("v.toml", text);
        let o: Vec<(String, String)> = overrides
            .iter()
            .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
            .collect();
        substitute(&src, &o)
            .map(|s| s.map_or_else(|| text.to_owned(), |(t, _)| t))
            .map_err(|e| e.to_string())
    }

    #[test]
    fn references_are_replaced_outside_comments_and_other_strings() {
        let text = "[vars]\nr = 1.5\nname = \"x\"\n# \"$r\" in a comment\n\
                    a = \"$r\"\nb = ['$r', \"\"\"$r\"\"\", \"$name\", \"$$r\", \"a$r\"]\n\"$r\" = 2\n";
        assert_eq!(
            run(text, &[]).unwrap(),
            "[vars]\nr = 1.5\nname = \"x\"\n# \"$r\" in a comment\n\
             a = 1.5\nb = ['$r', \"\"\"$r\"\"\", \"x\", \"$$r\", \"a$r\"]\n\"$r\" = 2\n"
        );
    }

    #[test]
    fn the_command_line_wins_and_types_its_values() {
        let text = "[vars]\nr = 1.0\nx = \"$r\"\ny = \"$s\"\nz = \"$v\"\n";
        let out = run(text, &[("r", "0.5"), ("s", "plain"), ("v", "[1, 2]")]).unwrap();
        assert!(
            out.ends_with("x = 0.5\ny = \"plain\"\nz = [1, 2]\n"),
            "{out}"
        );
    }

    #[test]
    fn an_undefined_variable_is_located() {
        assert_eq!(
            run("x = 1\na = [\"$q\"]\n\n[vars]\nr = 1.0\n", &[]).unwrap_err(),
            "v.toml:2:6: key `$q`: undefined variable (known: r)"
        );
    }

    #[test]
    fn offsets_map_back_to_the_file() {
        let src = Source::new("v.toml", "[vars]\nlong = 123456\na = \"$long\"\nb = 1\n");
        let (text, shifts) = substitute(&src, &[]).unwrap().unwrap();
        let b_new = text.find("b = 1").unwrap();
        let b_old = src.text.find("b = 1").unwrap();
        assert_eq!(to_file(&shifts, b_new), b_old);
        let value = text.find("a = ").unwrap() + 4;
        assert_eq!(&text[value..value + 6], "123456");
        assert_eq!(
            to_file(&shifts, value + 2),
            src.text.find("\"$long").unwrap()
        );
    }
}
