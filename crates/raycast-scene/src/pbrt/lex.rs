//! pbrt-v4's tokens, as its parser's tokenizer splits a file (pbrt-v4 `src/pbrt/parser.cpp`,
//! `Tokenizer::Next`): a quoted string (escapes `\b \f \n \r \t \\ \' \"`, no line break
//! inside), `[`, `]`, a `#` comment to the end of the line (skipped), and any other run of
//! characters up to white space, a quote or a bracket (a directive name, a number, `true`
//! or `false`). Each token keeps its byte range in the joined text of the scene's files.

use std::ops::Range;

/// What a token is.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Tok {
    /// A quoted string, unescaped.
    Str(String),
    /// `[`.
    Open,
    /// `]`.
    Close,
    /// Anything else: a directive name, a number, `true` or `false`.
    Bare(String),
}

/// A token and its bytes.
#[derive(Clone, Debug)]
pub(super) struct Token {
    pub tok: Tok,
    pub span: Range<usize>,
}

impl Token {
    /// A bare token that is a value (a number, `true`, `false`) rather than a directive.
    pub fn is_value(&self) -> bool {
        match &self.tok {
            Tok::Bare(w) => {
                w == "true" || w == "false" || w.starts_with(|c: char| !c.is_ascii_alphabetic())
            }
            _ => true,
        }
    }
}

/// The tokens of `text`, whose first byte is byte `base` of the joined text; an error is
/// its byte there and the problem.
pub(super) fn lex(text: &str, base: usize) -> Result<Vec<Token>, (usize, String)> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c == b'#' {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
        } else if c == b'[' || c == b']' {
            let tok = if c == b'[' { Tok::Open } else { Tok::Close };
            out.push(Token {
                tok,
                span: base + i..base + i + 1,
            });
            i += 1;
        } else if c == b'"' {
            let start = i;
            let mut s = String::new();
            let mut chars = text[i + 1..].char_indices();
            let end = loop {
                match chars.next() {
                    None => return Err((base + start, "unterminated string".to_owned())),
                    Some((k, '"')) => break i + 1 + k + 1,
                    Some((k, '\n' | '\r')) => {
                        return Err((
                            base + i + 1 + k,
                            "line break inside a string (close it with `\"` first)".to_owned(),
                        ));
                    }
                    Some((k, '\\')) => {
                        let e = match chars.next() {
                            Some((_, 'b')) => '\u{8}',
                            Some((_, 'f')) => '\u{c}',
                            Some((_, 'n')) => '\n',
                            Some((_, 'r')) => '\r',
                            Some((_, 't')) => '\t',
                            Some((_, c @ ('\\' | '\'' | '"'))) => c,
                            _ => {
                                return Err((
                                    base + i + 1 + k,
                                    "unknown escape in a string".to_owned(),
                                ));
                            }
                        };
                        s.push(e);
                    }
                    Some((_, c)) => s.push(c),
                }
            };
            out.push(Token {
                tok: Tok::Str(s),
                span: base + start..base + end,
            });
            i = end;
        } else {
            let start = i;
            while i < bytes.len()
                && !bytes[i].is_ascii_whitespace()
                && !matches!(bytes[i], b'"' | b'[' | b']' | b'#')
            {
                i += 1;
            }
            out.push(Token {
                tok: Tok::Bare(text[start..i].to_owned()),
                span: base + start..base + i,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_keep_their_bytes() {
        let text = "Shape \"sphere\" # a ball\n  \"float radius\" [ 2.5 ]\"a\\\"b\"";
        let t = lex(text, 10).unwrap();
        let kinds: Vec<Tok> = t.iter().map(|t| t.tok.clone()).collect();
        assert_eq!(
            kinds,
            [
                Tok::Bare("Shape".into()),
                Tok::Str("sphere".into()),
                Tok::Str("float radius".into()),
                Tok::Open,
                Tok::Bare("2.5".into()),
                Tok::Close,
                Tok::Str("a\"b".into()),
            ]
        );
        assert_eq!(
            &text[t[1].span.start - 10..t[1].span.end - 10],
            "\"sphere\""
        );
        assert_eq!(&text[t[4].span.start - 10..t[4].span.end - 10], "2.5");
        assert_eq!(
            &text[t[6].span.start - 10..t[6].span.end - 10],
            "\"a\\\"b\""
        );
        assert_eq!(lex("\"open", 0).unwrap_err().0, 0);
        assert_eq!(lex("x \"a\nb\"", 0).unwrap_err().0, 4);
    }
}
