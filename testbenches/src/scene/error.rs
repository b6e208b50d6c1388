//! Scene errors: source spans, what went wrong, and errors located by file, line and column
//! with a caret snippet.

use std::sync::Arc;

use miette::{Diagnostic, NamedSource, SourceSpan};

/// Byte range in one of the scene's source files (the scene or an included file).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Span {
    /// Which file: the index in the order files were read (0 is the scene).
    pub file: u32,
    /// Byte offset of the first character.
    pub offset: usize,
    /// Length in bytes.
    pub len: usize,
}

impl Span {
    pub(crate) fn new(file: u32, offset: usize, len: usize) -> Self {
        Span { file, offset, len }
    }

    /// The span from the start of `self` to the end of `other` (`self` alone if `other` is
    /// in another file).
    pub(crate) fn to(self, other: Span) -> Span {
        if other.file != self.file {
            return self;
        }
        let end = (other.offset + other.len).max(self.offset + self.len);
        Span::new(self.file, self.offset, end - self.offset)
    }
}

/// What went wrong, for callers and tests that branch on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// Malformed input: unexpected token, unterminated comment, missing brace.
    Syntax,
    /// A POV-Ray construct outside the documented subset (`box`, `#include`, `texture`, ...).
    Unsupported,
    /// An identifier that is neither a keyword nor `#declare`d.
    UnknownIdentifier,
    /// A value of the wrong type (a color where a vector is expected, ...).
    Type,
    /// A number that is not finite (overflow, division by zero).
    NonFinite,
    /// A file the scene names (an include) cannot be found or read.
    Io,
    /// `#error`, or a limit of the language's resources (include nesting, macro recursion,
    /// array size) reached.
    Limit,
    /// A finite value outside its domain: radius <= 0, zero plane normal, camera location equal
    /// to `look_at`, angle out of range, unsupported `#version`, a second camera.
    InvalidValue,
}

/// A scene error located in the source: file, line, column, caret snippet.
#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("{file}:{line}:{column}: {message}")]
pub struct LocatedError {
    /// What went wrong.
    pub kind: ErrorKind,
    /// The message (without the location prefix).
    pub message: String,
    /// File name as given to the parser.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    #[source_code]
    src: NamedSource<Arc<str>>,
    #[label("{label}")]
    span: SourceSpan,
    label: String,
    #[help]
    help: Option<String>,
}

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error, Diagnostic)]
pub enum SceneError {
    /// The file could not be read (missing, unreadable, not UTF-8).
    #[error("cannot read scene file {path}: {reason}")]
    #[diagnostic(code(rtaccel::scene::io))]
    Io {
        /// Path as given.
        path: String,
        /// The operating system's (or decoder's) reason.
        reason: String,
    },
    /// A problem at a place in the source.
    #[error(transparent)]
    #[diagnostic(transparent)]
    At(Box<LocatedError>),
}

impl SceneError {
    /// The error kind, `None` for I/O errors.
    pub fn kind(&self) -> Option<ErrorKind> {
        match self {
            SceneError::Io { .. } => None,
            SceneError::At(e) => Some(e.kind),
        }
    }

    /// `(line, column)` of a located error.
    pub fn line_column(&self) -> Option<(usize, usize)> {
        match self {
            SceneError::Io { .. } => None,
            SceneError::At(e) => Some((e.line, e.column)),
        }
    }
}

/// One source file the scene read.
pub(crate) struct SourceFile {
    /// Name as errors print it (the path as given or as found on the library path).
    pub name: String,
    pub text: Arc<str>,
}

/// Every file a parse read (the scene first, then includes in the order first read); builds
/// located errors from spans.
#[derive(Default)]
pub(crate) struct Sources {
    pub files: Vec<SourceFile>,
}

impl Sources {
    pub(crate) fn error(
        &self,
        kind: ErrorKind,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
        help: Option<String>,
    ) -> SceneError {
        let (name, text) = match self.files.get(span.file as usize) {
            Some(f) => (f.name.as_str(), f.text.clone()),
            None => ("<scene>", Arc::from("")),
        };
        let offset = floor_char_boundary(&text, span.offset.min(text.len()));
        let (line, column) = line_column(&text, offset);
        let len = span.len.min(text.len() - offset);
        SceneError::At(Box::new(LocatedError {
            kind,
            message: message.into(),
            file: name.to_string(),
            line,
            column,
            src: NamedSource::new(name, text.clone()),
            span: SourceSpan::new(offset.into(), len),
            label: label.into(),
            help,
        }))
    }

    /// `file:line:column` of a span, as messages cite another place.
    pub(crate) fn place(&self, span: Span) -> String {
        match self.files.get(span.file as usize) {
            Some(f) => {
                let (l, c) = line_column(&f.text, span.offset);
                format!("{}:{l}:{c}", f.name)
            }
            None => "<scene>".to_string(),
        }
    }
}

/// 1-based line and column (in characters) of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..floor_char_boundary(text, offset.min(text.len()))];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |p| p + 1);
    (line, before[line_start..].chars().count() + 1)
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}
