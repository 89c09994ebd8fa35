//! Scene errors, located by file, line, column and key.

use std::ops::Range;

/// Why a scene cannot be read. Every variant but [`SceneError::Io`] and
/// [`SceneError::Model`] names a place in the
/// file: `FILE:LINE:COL: key `KEY`: problem` (lines and columns from 1, columns in
/// characters).
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: cannot read the scene: {error}")]
    Io {
        /// The scene file.
        file: String,
        /// The I/O error (in the message, so it is not also reported as a source).
        error: std::io::Error,
    },
    /// The text is not TOML.
    #[error("{file}:{line}:{col}: {problem}")]
    Syntax {
        /// The scene file.
        file: String,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        col: usize,
        /// What the parser expected.
        problem: String,
    },
    /// A key is unknown, missing, of the wrong type or holds a bad value.
    #[error("{file}:{line}:{col}: key `{key}`: {problem}")]
    Invalid {
        /// The scene file.
        file: String,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        col: usize,
        /// The key, as a path (`object[2].radius`).
        key: String,
        /// What is wrong with it.
        problem: String,
        /// The library error behind it (a mesh file's, a fluid file's, a transform's), whose
        /// message `problem` repeats.
        #[source]
        source: Option<Box<dyn std::error::Error + Send + Sync + 'static>>,
    },
    /// A model file rendered as a scene ([`Scene::load_model`](crate::Scene::load_model))
    /// cannot be read, does not parse or describes something invalid.
    #[error("{file}: {problem}")]
    Model {
        /// The model file.
        file: String,
        /// What is wrong with it.
        problem: String,
        /// The library error behind it (the mesh loader's), whose message `problem` repeats.
        #[source]
        source: Option<Box<dyn std::error::Error + Send + Sync + 'static>>,
    },
}

/// Errors about model file `file` whose problem names the file again (as mesh errors do)
/// lose that repetition.
fn strip_file<'p>(file: &str, problem: &'p str) -> &'p str {
    problem
        .strip_prefix(file)
        .and_then(|p| p.strip_prefix(": "))
        .unwrap_or(problem)
}

impl SceneError {
    /// A [`SceneError::Model`] about `file`.
    pub(crate) fn model(
        file: &str,
        problem: impl AsRef<str>,
        source: Option<Box<dyn std::error::Error + Send + Sync + 'static>>,
    ) -> Self {
        Self::Model {
            file: file.to_owned(),
            problem: strip_file(file, problem.as_ref()).to_owned(),
            source,
        }
    }

    /// An error from compiling model file `file` as a one-object scene, about the model:
    /// the generated description's locations and keys mean nothing to the user.
    pub(crate) fn from_model_compile(file: &str, e: Self) -> Self {
        match e {
            Self::Invalid {
                problem, source, ..
            }
            | Self::Model {
                problem, source, ..
            } => Self::model(file, problem, source),
            Self::Syntax { problem, .. } => Self::model(file, problem, None),
            Self::Io { error, .. } => Self::model(file, format!("cannot read: {error}"), None),
        }
    }
}

/// The text being read and its name, to turn byte spans into locations.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Source<'a> {
    pub file: &'a str,
    /// What is parsed: the file with its variables substituted.
    pub text: &'a str,
    /// The file as written, where locations point (unless it is `translated`), before its
    /// variables are substituted.
    pub written: &'a str,
    /// The substitutions that made `text` from `written`.
    pub shifts: &'a [crate::vars::Shift],
    /// When `written` is a translation of the file (its JSON form read as TOML): the file's
    /// text, where locations then point, and the map from `written` to it.
    pub translated: Option<(&'a str, &'a [crate::vars::Shift])>,
}

impl<'a> Source<'a> {
    /// The file `text` as it is parsed.
    pub const fn new(file: &'a str, text: &'a str) -> Self {
        Self {
            file,
            text,
            written: text,
            shifts: &[],
            translated: None,
        }
    }

    /// `problem`, naming the variable when `offset` lies in a substituted value.
    fn noting_variable(&self, problem: String, offset: usize) -> String {
        match crate::vars::reference_at(self.shifts, self.written, offset) {
            Some(r) => format!("{problem} (from the variable {r})"),
            None => problem,
        }
    }

    /// 1-based line and column (in characters) in the file as written of byte `offset` of
    /// the parsed text.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = crate::vars::to_file(self.shifts, offset);
        let (text, offset) = match self.translated {
            None => (self.written, offset),
            Some((file, map)) => (file, crate::vars::to_file(map, offset)),
        };
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line_start = before.rfind('\n').map_or(0, |k| k + 1);
        (
            before.matches('\n').count() + 1,
            before[line_start..].chars().count() + 1,
        )
    }

    /// An error about `key` at `span`.
    pub fn invalid(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        problem: impl Into<String>,
    ) -> SceneError {
        let (line, col) = self.line_col(span.start);
        SceneError::Invalid {
            file: self.file.to_owned(),
            line,
            col,
            key: key.into(),
            problem: self.noting_variable(problem.into(), span.start),
            source: None,
        }
    }

    /// An error about `key` at `span` caused by the library error `source` (kept as the
    /// error's `source()`); the problem reads `context` and then the source's message.
    pub fn invalid_from(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        context: &str,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> SceneError {
        match self.invalid(span, key, format!("{context}{source}")) {
            SceneError::Invalid {
                file,
                line,
                col,
                key,
                problem,
                ..
            } => SceneError::Invalid {
                file,
                line,
                col,
                key,
                problem,
                source: Some(Box::new(source)),
            },
            other => other,
        }
    }

    /// A TOML or serde error, with the key path toml recorded for it.
    pub fn toml_error(&self, err: &toml::de::Error) -> SceneError {
        let (line, col) = self.line_col(err.span().map_or(0, |s| s.start));
        let problem = err.message().trim().replace('\n', "; ");
        let problem = self.noting_variable(problem, err.span().map_or(0, |s| s.start));
        // toml prints the key path only when it has no input to quote; that is the one
        // public way to read it.
        let mut bare = err.clone();
        bare.set_input(None);
        let keys = bare.to_string();
        let key = keys
            .lines()
            .find_map(|l| l.strip_prefix("in `").and_then(|l| l.strip_suffix('`')));
        // Unknown and missing fields name the key in the message itself.
        let field = ["unknown field `", "missing field `"]
            .into_iter()
            .find_map(|p| problem.strip_prefix(p))
            .and_then(|rest| rest.split_once('`'))
            .map(|(name, _)| name);
        let offset = err.span().map_or(0, |s| s.start);
        let key = match (key, field) {
            (Some(k), Some(f)) => Some(format!("{}.{f}", self.indexed(k, offset))),
            (Some(k), None) => Some(self.indexed(k, offset)),
            (None, Some(f)) => Some(f.to_owned()),
            (None, None) => None,
        };
        match key {
            Some(key) => SceneError::Invalid {
                file: self.file.to_owned(),
                line,
                col,
                key,
                problem,
                source: None,
            },
            None => SceneError::Syntax {
                file: self.file.to_owned(),
                line,
                col,
                problem,
            },
        }
    }

    /// `object.radius` → `object[2].radius` when the error lies in the third `[[object]]`
    /// table (toml's key paths carry no array index).
    fn indexed(&self, path: &str, offset: usize) -> String {
        let (head, rest) = path.split_once('.').map_or((path, ""), |(h, r)| (h, r));
        let header = format!("[[{head}]]");
        // Up to the end of the error's line: a span may start at the `[[head]]` itself.
        let end = self
            .text
            .get(offset..)
            .and_then(|r| r.find('\n'))
            .map_or(self.text.len(), |e| offset + e);
        let before = &self.text[..end];
        let count = before
            .lines()
            .filter(|l| l.trim_start().replace(' ', "").starts_with(&header))
            .count();
        let head = if count > 0 {
            format!("{head}[{}]", count - 1)
        } else {
            head.to_owned()
        };
        if rest.is_empty() {
            head
        } else {
            format!("{head}.{rest}")
        }
    }
}
