//! Scene variables (the Mitsuba 3 convention): `[vars]` in the file and `-D key=value` on
//! the command line (which wins) define values; a string that is exactly `"$key"` anywhere
//! in the file stands for the value of `key`. Substitution replaces the string's node of the
//! value tree (`crate::tree`) by the variable's value before the description is read, so a
//! variable may hold any value (a number, a string, an array) and is then checked like the
//! value written in its place. The substituted value keeps the bytes of its `"$key"`, so a
//! problem with it is reported there.

use crate::tree::{DeError, Node, Value};
use std::collections::BTreeMap;
use std::ops::Range;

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

/// A `-D key=value` value: a number, boolean, array or quoted string as TOML reads it,
/// anything else as a string.
fn cli_value(text: &str) -> Node<'static> {
    let source = format!("v = {text}");
    let parsed = toml::de::DeTable::parse(&source).ok().and_then(|t| {
        let (_, v) = t.into_inner().into_iter().next()?;
        Node::from_toml(v).ok().map(Node::into_owned)
    });
    let value = parsed.map_or_else(|| Value::Str(text.to_owned().into()), |n| n.value);
    Node { span: 0..0, value }
}

/// `v` with every byte range (its own, its elements', its keys') set to `span`.
fn placed<'a>(v: &Node<'a>, span: &Range<usize>) -> Node<'a> {
    let value = match &v.value {
        Value::Array(items) => Value::Array(items.iter().map(|i| placed(i, span)).collect()),
        Value::Table(entries) => Value::Table(
            entries
                .iter()
                .map(|e| crate::tree::Entry {
                    key: e.key.clone(),
                    key_span: span.clone(),
                    value: placed(&e.value, span),
                })
                .collect(),
        ),
        other => other.clone(),
    };
    Node {
        span: span.clone(),
        value,
    }
}

/// Replaces every `"$key"` string of the tree `root` (read from `text`) by its value;
/// `overrides` are the command line's `key=value` pairs. Returns the byte ranges of the
/// references replaced, in order.
pub(crate) fn substitute(
    root: &mut Node<'_>,
    text: &str,
    overrides: &[(String, String)],
) -> Result<Vec<Range<usize>>, DeError> {
    if overrides.is_empty() && !text.contains("\"$") {
        return Ok(Vec::new());
    }
    let mut vars: BTreeMap<String, Node<'_>> = BTreeMap::new();
    if let Some(v) = root.entry("vars") {
        let Some(table) = v.value.table() else {
            let mut e = DeError::at(v.value.span.clone(), "must be a table of values");
            e.key = Some("vars".to_owned());
            return Err(e);
        };
        for e in table {
            vars.insert(e.key.to_string(), e.value.clone());
        }
    }
    for (k, v) in overrides {
        vars.insert(k.clone(), cli_value(v));
    }
    let mut done = Vec::new();
    let Value::Table(entries) = &mut root.value else {
        return Ok(done);
    };
    for e in entries.iter_mut().filter(|e| e.key != "vars") {
        walk(&mut e.value, text, &vars, &mut done)?;
    }
    done.sort_by_key(|r| r.start);
    Ok(done)
}

fn walk<'a>(
    node: &mut Node<'a>,
    text: &str,
    vars: &BTreeMap<String, Node<'a>>,
    done: &mut Vec<Range<usize>>,
) -> Result<(), DeError> {
    match &mut node.value {
        Value::Array(items) => items.iter_mut().try_for_each(|i| walk(i, text, vars, done)),
        Value::Table(entries) => entries
            .iter_mut()
            .try_for_each(|e| walk(&mut e.value, text, vars, done)),
        Value::Str(s) => {
            // Only a basic string is a reference (`'$x'` and `"""$x"""` are text).
            let written = text.get(node.span.clone()).unwrap_or("");
            let basic = written.starts_with('"') && !written.starts_with("\"\"\"");
            let Some(name) = reference(s).filter(|_| basic) else {
                return Ok(());
            };
            let Some(value) = vars.get(name) else {
                let known: Vec<&str> = vars.keys().map(String::as_str).collect();
                let known = if known.is_empty() {
                    "none are defined: add `[vars]` or `-D key=value`".to_owned()
                } else {
                    known.join(", ")
                };
                let mut e = DeError::at(
                    node.span.clone(),
                    format!("undefined variable (known: {known})"),
                );
                e.key = Some(format!("${name}"));
                return Err(e);
            };
            done.push(node.span.clone());
            *node = placed(value, &node.span);
            Ok(())
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(text: &str) -> Node<'_> {
        let t = toml::de::DeTable::parse(text).unwrap();
        let span = t.span();
        Node {
            span,
            value: Value::Table(Node::entries(t.into_inner()).unwrap()),
        }
    }

    /// The value of root key `key` after substitution, as TOML-ish text.
    fn show(n: &Node<'_>) -> String {
        match &n.value {
            Value::Bool(b) => b.to_string(),
            Value::Int(i) => i.to_string(),
            Value::Float(x) => format!("{x:?}"),
            Value::Str(s) => format!("{s:?}"),
            Value::Datetime(d) => d.clone(),
            Value::Array(items) => format!(
                "[{}]",
                items.iter().map(show).collect::<Vec<_>>().join(", ")
            ),
            Value::Table(_) => "{…}".to_owned(),
        }
    }

    fn run(text: &str, overrides: &[(&str, &str)]) -> Result<Vec<(String, String)>, String> {
        let mut t = tree(text);
        let o: Vec<(String, String)> = overrides
            .iter()
            .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
            .collect();
        substitute(&mut t, text, &o).map_err(|e| format!("{:?} {}", e.key, e.message))?;
        Ok(t.table()
            .unwrap()
            .iter()
            .filter(|e| e.key != "vars")
            .map(|e| (e.key.to_string(), show(&e.value)))
            .collect())
    }

    #[test]
    fn references_are_replaced_in_values_only() {
        let text = "# \"$r\" in a comment\na = \"$r\"\n\
                    b = ['$r', \"\"\"$r\"\"\", \"$name\", \"$$r\", \"a$r\"]\n\"$r\" = 2\n\
                    [vars]\nr = 1.5\nname = \"x\"\n";
        let got = run(text, &[]).unwrap();
        let want = [
            ("a", "1.5"),
            ("b", r#"["$r", "$r", "x", "$$r", "a$r"]"#),
            ("$r", "2"),
        ];
        let mut got = got;
        got.sort();
        let mut want: Vec<(String, String)> = want
            .iter()
            .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
            .collect();
        want.sort();
        assert_eq!(got, want);
    }

    #[test]
    fn the_command_line_wins_and_types_its_values() {
        let text = "[vars]\nr = 1.0\n[t]\nx = \"$r\"\ny = \"$s\"\nz = \"$v\"\n";
        let mut t = tree(text);
        let o = [("r", "0.5"), ("s", "plain"), ("v", "[1, 2]")]
            .map(|(k, v)| (k.to_owned(), v.to_owned()));
        let done = substitute(&mut t, text, &o).unwrap();
        assert_eq!(done.len(), 3);
        let t = t.get("t").unwrap();
        let got: Vec<String> = ["x", "y", "z"].map(|k| show(t.get(k).unwrap())).into();
        assert_eq!(got, ["0.5", "\"plain\"", "[1, 2]"]);
        // The value sits where its reference was written.
        assert_eq!(&text[t.get("z").unwrap().span.clone()], "\"$v\"");
    }

    #[test]
    fn an_undefined_variable_is_located() {
        let text = "x = 1\na = [\"$q\"]\n\n[vars]\nr = 1.0\n";
        let mut t = tree(text);
        let e = substitute(&mut t, text, &[]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("$q"));
        assert_eq!(e.message, "undefined variable (known: r)");
        assert_eq!(&text[e.span.unwrap()], "\"$q\"");
    }
}
