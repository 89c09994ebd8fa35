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
    /// The file's text.
    pub text: &'a str,
    /// The `"$name"` references substituted by their variables' values (`crate::vars`),
    /// as byte ranges of `text`, in order.
    pub references: &'a [Range<usize>],
    /// When `text` joins several files (a scene and the files it includes), where each
    /// file's bytes start, in order; empty for one file.
    pub parts: &'a [Part],
}

/// One file of a joined text ([`Source::parts`]): its name and where its bytes start.
#[derive(Clone, Debug)]
pub(crate) struct Part {
    pub start: usize,
    pub file: String,
}

impl<'a> Source<'a> {
    /// The file `text` as it is parsed.
    pub const fn new(file: &'a str, text: &'a str) -> Self {
        Self {
            file,
            text,
            references: &[],
            parts: &[],
        }
    }

    /// The file byte `offset` belongs to, and where that file's bytes start.
    fn part(&self, offset: usize) -> (&str, usize) {
        let k = self.parts.partition_point(|p| p.start <= offset);
        match k.checked_sub(1).map(|k| &self.parts[k]) {
            Some(p) => (&p.file, p.start),
            None => (self.file, 0),
        }
    }

    /// `problem`, naming the variable when `offset` lies in a substituted value.
    fn noting_variable(&self, problem: String, offset: usize) -> String {
        let k = self.references.partition_point(|r| r.start <= offset);
        match k.checked_sub(1).map(|k| &self.references[k]) {
            Some(r) if offset < r.end => {
                format!("{problem} (from the variable {})", &self.text[r.clone()])
            }
            _ => problem,
        }
    }

    /// 1-based line and column (in characters) of byte `offset` in its file.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let text = self.text;
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let (_, start) = self.part(offset);
        let before = &text[start.min(offset)..offset];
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
            file: self.part(span.start).0.to_owned(),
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

    /// A syntax error at byte `offset`.
    pub fn syntax(&self, offset: usize, problem: impl Into<String>) -> SceneError {
        let (line, col) = self.line_col(offset);
        SceneError::Syntax {
            file: self.part(offset).0.to_owned(),
            line,
            col,
            problem: problem.into(),
        }
    }

    /// A TOML parse error.
    pub fn toml_error(&self, err: &toml::de::Error) -> SceneError {
        let problem = err.message().trim().replace('\n', "; ");
        self.syntax(err.span().map_or(0, |s| s.start), problem)
    }

    /// An error reading the description from the value tree, at its key.
    pub fn de_error(&self, e: crate::tree::DeError) -> SceneError {
        let span = e.span.unwrap_or(0..0);
        match e.key {
            Some(key) if !key.is_empty() => self.invalid(span, key, e.message),
            _ => self.syntax(span.start, e.message),
        }
    }
}
