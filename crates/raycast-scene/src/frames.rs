//! Frame patterns: a file name with a placeholder for the frame number, as a fluid's
//! `particles` key and `raycast render -o` take them (`frames/fluid_{:04}.bgeo`).
//!
//! `{}` stands for the frame number as written (`7`, `120`); `{:0N}` for the number
//! zero-padded to at least `N` digits (`{:04}`: `0007`, `0120`, `12345`), `N` from 1 to 20.
//! A pattern may hold several placeholders (all take the same number). `{{` and `}}` are
//! a literal `{` and `}`; any other brace is an error ([`PatternError`]), so a misspelt
//! placeholder (`{:4}`, `{:x}`, `{frame}`) is never taken for part of a file name.
//!
//! ```
//! use raycast_scene::frames::FramePattern;
//!
//! let p = FramePattern::parse("frames/fluid_{:04}.bgeo").unwrap();
//! assert!(p.is_sequence());
//! assert_eq!(p.expand(7), "frames/fluid_0007.bgeo");
//! assert_eq!(FramePattern::parse("f_{}.ply").unwrap().expand(12), "f_12.ply");
//! assert!(!FramePattern::parse("one.bgeo").unwrap().is_sequence());
//! let e = FramePattern::parse("f_{:x}.ply").unwrap_err();
//! assert_eq!(e.to_string(), "`{:x}` at byte 2 is not a frame placeholder (use `{}` or `{:0N}`, N from 1 to 20; `{{` and `}}` for literal braces)");
//! ```

/// The widest zero padding a placeholder may ask for (`u64::MAX` has 20 digits).
pub const MAX_PADDING: usize = 20;

/// A parsed frame pattern: literal text and placeholders.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FramePattern {
    parts: Vec<Part>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Part {
    Text(String),
    /// The frame number, zero-padded to this many digits (0: as written).
    Frame(usize),
}

/// Why a pattern is not one: the placeholder (or lone brace) as written and its byte
/// offset in the pattern.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "`{found}` at byte {offset} is not a frame placeholder (use `{{}}` or `{{:0N}}`, N from 1 to {MAX_PADDING}; `{{{{` and `}}}}` for literal braces)"
)]
pub struct PatternError {
    /// What was written, from its opening (or lone closing) brace.
    pub found: String,
    /// Its byte offset in the pattern.
    pub offset: usize,
}

impl FramePattern {
    /// Parses `text` (see the module docs for the syntax).
    ///
    /// # Errors
    /// A brace that is neither a placeholder nor doubled.
    pub fn parse(text: &str) -> Result<Self, PatternError> {
        let mut parts = Vec::new();
        let mut lit = String::new();
        let mut rest = text;
        let mut offset = 0;
        while let Some(c) = rest.chars().next() {
            let (step, piece) = if rest.starts_with("{{") {
                (2, Some('{'))
            } else if rest.starts_with("}}") {
                (2, Some('}'))
            } else if c == '{' {
                let end = rest.find('}');
                let found = end.map_or(rest, |e| &rest[..=e]);
                let pad = match found {
                    "{}" => Some(0),
                    f => f
                        .strip_prefix("{:0")
                        .and_then(|f| f.strip_suffix('}'))
                        .filter(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
                        .and_then(|n| n.parse::<usize>().ok())
                        .filter(|n| (1..=MAX_PADDING).contains(n)),
                };
                let Some(pad) = pad else {
                    return Err(PatternError {
                        found: found.to_owned(),
                        offset,
                    });
                };
                if !lit.is_empty() {
                    parts.push(Part::Text(std::mem::take(&mut lit)));
                }
                parts.push(Part::Frame(pad));
                (found.len(), None)
            } else if c == '}' {
                return Err(PatternError {
                    found: "}".into(),
                    offset,
                });
            } else {
                (c.len_utf8(), Some(c))
            };
            lit.extend(piece);
            rest = &rest[step..];
            offset += step;
        }
        if !lit.is_empty() {
            parts.push(Part::Text(lit));
        }
        Ok(Self { parts })
    }

    /// Whether the pattern holds a placeholder (else every frame expands to the same name).
    #[must_use]
    pub fn is_sequence(&self) -> bool {
        self.parts.iter().any(|p| matches!(p, Part::Frame(_)))
    }

    /// The name of `frame`.
    #[must_use]
    pub fn expand(&self, frame: u64) -> String {
        let mut out = String::new();
        for p in &self.parts {
            match p {
                Part::Text(t) => out.push_str(t),
                Part::Frame(pad) => out.push_str(&format!("{frame:0pad$}")),
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::{FramePattern, PatternError};

    #[test]
    fn placeholders_pad_as_asked() {
        let p = |t: &str, f: u64| FramePattern::parse(t).unwrap().expand(f);
        assert_eq!(p("a_{}.bgeo", 0), "a_0.bgeo");
        assert_eq!(p("a_{}.bgeo", 1234), "a_1234.bgeo");
        assert_eq!(p("a_{:04}.bgeo", 7), "a_0007.bgeo");
        assert_eq!(p("a_{:04}.bgeo", 12345), "a_12345.bgeo");
        assert_eq!(p("a_{:01}.bgeo", 3), "a_3.bgeo");
        assert_eq!(p("{:03}/{}", 5), "005/5");
        assert_eq!(p("{:020}", u64::MAX), u64::MAX.to_string());
        // Doubled braces are literal, and do not make a sequence.
        assert_eq!(p("x{{}}_{:02}", 4), "x{}_04");
        assert!(!FramePattern::parse("x{{y}}").unwrap().is_sequence());
        assert_eq!(p("x{{y}}", 9), "x{y}");
        assert_eq!(p("été_{}.ply", 2), "été_2.ply");
        assert!(FramePattern::parse("{}").unwrap().is_sequence());
        assert!(!FramePattern::parse("plain.bgeo").unwrap().is_sequence());
    }

    #[test]
    fn bad_placeholders_are_errors_at_their_byte() {
        let e = |t: &str| FramePattern::parse(t).unwrap_err();
        let at = |found: &str, offset: usize| PatternError {
            found: found.into(),
            offset,
        };
        assert_eq!(e("f_{:x}.ply"), at("{:x}", 2));
        assert_eq!(e("f_{:4}.ply"), at("{:4}", 2));
        assert_eq!(e("f_{:0}.ply"), at("{:0}", 2));
        assert_eq!(e("f_{:021}.ply"), at("{:021}", 2));
        assert_eq!(e("f_{:0-3}.ply"), at("{:0-3}", 2));
        assert_eq!(e("{frame}"), at("{frame}", 0));
        assert_eq!(e("ab{:04"), at("{:04", 2));
        assert_eq!(e("ab}c"), at("}", 2));
        assert_eq!(e("é{{{x}"), at("{x}", 4));
        let text = e("f_{:x}.ply").to_string();
        assert!(
            text.contains("`{:x}` at byte 2") && text.contains("`{:0N}`"),
            "{text}"
        );
    }
}
