//! The parser's position in the token stream: look ahead, take, expect, and located errors.

use std::collections::HashMap;

use super::error::{ErrorKind, SceneError, Source, Span};
use super::keywords::POV_KEYWORDS;
use super::lexer::{Tok, Token};
use super::raw::Value;

pub(super) struct Parser<'a> {
    pub(super) src: &'a Source<'a>,
    pub(super) toks: Vec<Token>,
    pub(super) pos: usize,
    pub(super) declared: HashMap<String, Value>,
    pub(super) depth: usize,
}

pub(super) type PResult<T> = Result<T, SceneError>;

impl<'a> Parser<'a> {
    pub(super) fn peek(&self) -> &Token {
        &self.toks[self.pos.min(self.toks.len() - 1)]
    }

    pub(super) fn next(&mut self) -> Token {
        let t = self.peek().clone();
        if self.pos < self.toks.len() - 1 {
            self.pos += 1;
        }
        t
    }

    pub(super) fn err<T>(
        &self,
        kind: ErrorKind,
        msg: impl Into<String>,
        span: Span,
        label: &str,
    ) -> PResult<T> {
        Err(self.src.error(kind, msg, span, label, None))
    }

    pub(super) fn err_help<T>(
        &self,
        kind: ErrorKind,
        msg: impl Into<String>,
        span: Span,
        label: &str,
        help: impl Into<String>,
    ) -> PResult<T> {
        Err(self.src.error(kind, msg, span, label, Some(help.into())))
    }

    pub(super) fn expect(&mut self, want: Tok, what: &str) -> PResult<Token> {
        let t = self.next();
        if t.kind == want {
            Ok(t)
        } else {
            self.unexpected(&t, what)
        }
    }

    /// An unexpected token: names unsupported constructs as such.
    pub(super) fn unexpected<T>(&self, t: &Token, expected: &str) -> PResult<T> {
        if let Tok::Ident(name) = &t.kind {
            if POV_KEYWORDS.contains(&name.as_str()) {
                return self.err_help(
                    ErrorKind::Unsupported,
                    format!("unsupported construct `{name}`: expected {expected}"),
                    t.span,
                    "not in the supported subset",
                    "scenes/README.md lists the supported POV-Ray subset",
                );
            }
        }
        self.err(
            ErrorKind::Syntax,
            format!("expected {expected}, found {}", t.kind.describe()),
            t.span,
            "unexpected here",
        )
    }

    pub(super) fn eat(&mut self, want: &Tok) -> bool {
        if &self.peek().kind == want {
            self.next();
            true
        } else {
            false
        }
    }

    pub(super) fn peek_ident(&self) -> Option<&str> {
        match &self.peek().kind {
            Tok::Ident(s) => Some(s.as_str()),
            _ => None,
        }
    }
}
