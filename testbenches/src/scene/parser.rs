//! The parser's state: the token input (files, macro bodies, loops), the symbol tables, the
//! random streams, the `#default` texture, and located errors. Statements are in `statement`,
//! directives in `directive`, expressions in `expr`, objects in `object`, textures in
//! `material`, camera, lights and global settings in `settings`.

use std::collections::HashMap;
use std::path::PathBuf;
use std::rc::Rc;

use super::description::{Finish, Interior, NormalDef, PigmentDef};
use super::error::{ErrorKind, SceneError, Sources, Span};
use super::keywords::is_keyword;
use super::lexer::{Tok, Token};
use super::library::Library;
use super::value::Value;

pub(super) type PResult<T> = Result<T, SceneError>;

/// A stand-in met while a value was declared: where, the construct, what renders instead.
pub(super) type StandIn = (Span, String, String);

/// Deepest include nesting (POV-Ray's own limit is 32 open files).
pub(super) const MAX_INCLUDE_DEPTH: usize = 32;
/// Deepest macro invocation nesting.
pub(super) const MAX_MACRO_DEPTH: usize = 1000;
/// Deepest nesting of expressions and blocks (parentheses, braces) within one statement.
pub(super) const MAX_NESTING: usize = 400;
/// Tokens a parse may read in all (loops included) before it is stopped as runaway, by
/// default: the largest of POV-Ray's sample scenes reads far fewer.
pub const DEFAULT_MAX_TOKENS: u64 = 100_000_000;

/// Where the next token comes from: a file, or a macro's body.
pub(super) struct Frame {
    pub tokens: Rc<Vec<Token>>,
    pub pos: usize,
    /// An included file's frame pops its symbol table at its end; the scene's frame ends the
    /// parse.
    pub kind: FrameKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum FrameKind {
    Scene,
    Include,
    Macro,
}

/// An open conditional or loop directive.
pub(super) enum Cond {
    /// In the taken branch of `#if`/`#ifdef`/`#ifndef`/`#else`: the next `#else`/`#elseif`
    /// skips to `#end`.
    If { span: Span },
    /// In a `#while` body: `#end` goes back to the condition at `cond` in frame `frame`.
    While {
        frame: usize,
        cond: usize,
        span: Span,
    },
    /// In a `#for` body.
    For {
        frame: usize,
        body: usize,
        var: Rc<str>,
        end: f64,
        step: f64,
        span: Span,
    },
    /// In a `#switch`: `true` while running a matching clause.
    Switch {
        value: f64,
        running: bool,
        span: Span,
    },
    /// In the body of the macro invoked in frame `frame`.
    Macro { frame: usize, span: Span },
}

/// `#default { ... }`: what a texture starts from.
#[derive(Clone, Debug, Default)]
pub(super) struct Defaults {
    pub pigment: PigmentDef,
    pub normal: Option<NormalDef>,
    pub finish: Finish,
    pub interior: Interior,
}

/// Options the parse depends on.
#[derive(Clone, Debug, PartialEq)]
pub struct ParseOptions {
    /// `+L` folders searched for include files after the scene's folder.
    pub library_paths: Vec<PathBuf>,
    /// Read `Library_Path` entries of POV-Ray's configuration files (the user's `povray.ini`,
    /// then the system's) after `library_paths`.
    pub povray_ini: bool,
    /// `image_width` as the scene sees it.
    pub image_width: u32,
    /// `image_height` as the scene sees it.
    pub image_height: u32,
    /// Render unsupported appearance features (patterns, media, radiosity, photons) with a
    /// documented stand-in instead of stopping; geometry is never approximated.
    pub stand_in: bool,
    /// Tokens the parse may read in all, loops and macro calls included, before it stops
    /// as runaway (a `#while` that never ends).
    pub max_tokens: u64,
}

impl Default for ParseOptions {
    /// No `+L` folders, POV-Ray's configuration read, the seed's 320x240, no stand-ins.
    fn default() -> Self {
        ParseOptions {
            library_paths: Vec::new(),
            povray_ini: true,
            image_width: 320,
            image_height: 240,
            stand_in: false,
            max_tokens: DEFAULT_MAX_TOKENS,
        }
    }
}

pub(super) struct Parser {
    pub sources: Sources,
    pub library: Library,
    /// Tokens of every file read, by its resolved path.
    pub token_cache: HashMap<PathBuf, (u32, Rc<Vec<Token>>)>,
    pub frames: Vec<Frame>,
    pub conds: Vec<Cond>,
    /// The frame each open conditional was opened in (parallel to `conds`).
    pub cond_frames: Vec<usize>,
    pub pushback: Vec<Token>,
    /// Symbol tables: the global one first, then one per open include file and macro call.
    pub symbols: Vec<HashMap<Rc<str>, Value>>,
    pub opts: ParseOptions,
    /// POV-Ray's random streams (`seed` returns an index into these).
    pub rand_streams: Vec<u32>,
    pub version: f64,
    pub version_set: bool,
    pub defaults: Defaults,
    pub tokens_read: u64,
    pub depth: usize,
    /// Inside `< >`: `>` closes the vector instead of comparing (parentheses reset it).
    pub in_vector: usize,
    pub stand_ins: Vec<String>,
    /// The last token returned (for "after" messages and spans of ranges).
    pub last_span: Span,
    /// `assumed_gamma` once set (srgb colours need it).
    pub assumed_gamma: Option<f64>,
    /// Stand-ins met while a declaration is read (one list per declaration in progress).
    pub declaring: Vec<Vec<StandIn>>,
    /// The stand-ins each declared identifier needs when it is used.
    pub taint: HashMap<Rc<str>, Rc<Vec<StandIn>>>,
}

impl Parser {
    pub(super) fn err<T>(
        &self,
        kind: ErrorKind,
        msg: impl Into<String>,
        span: Span,
        label: &str,
    ) -> PResult<T> {
        Err(self.sources.error(kind, msg, span, label, None))
    }

    pub(super) fn err_help<T>(
        &self,
        kind: ErrorKind,
        msg: impl Into<String>,
        span: Span,
        label: &str,
        help: impl Into<String>,
    ) -> PResult<T> {
        Err(self
            .sources
            .error(kind, msg, span, label, Some(help.into())))
    }

    /// The next token, directives and macro calls acted on.
    pub(super) fn next(&mut self) -> PResult<Token> {
        let t = self.next_token()?;
        self.last_span = t.span;
        Ok(t)
    }

    /// The next token without taking it.
    pub(super) fn peek(&mut self) -> PResult<Token> {
        let t = self.next_token()?;
        self.pushback.push(t.clone());
        Ok(t)
    }

    /// The next token where a construct may already be complete (after an operand, after a
    /// declaration): `None`, with nothing read, when a directive comes next. Acting on that
    /// directive now would run it before the construct it follows is finished (a `#declare`
    /// without `;` followed by another `#declare` that uses the name). A macro's closing
    /// `#end` is acted on (the construct may go on after the call).
    pub(super) fn next_soft(&mut self) -> PResult<Option<Token>> {
        loop {
            if let Some(t) = self.pushback.pop() {
                self.last_span = t.span;
                return Ok(Some(t));
            }
            let top = self.frames.len() - 1;
            let f = &self.frames[top];
            let raw = &f.tokens[f.pos.min(f.tokens.len() - 1)];
            match &raw.kind {
                Tok::Directive(d)
                    if &**d == "end"
                        && matches!(self.conds.last(), Some(Cond::Macro { frame, .. }) if *frame == top) =>
                {
                    let t = self.raw_next()?;
                    self.directive("end", t.span)?;
                }
                Tok::Directive(_) | Tok::Eof => return Ok(None),
                // A macro call is a new construct, not an operator of this one.
                Tok::Ident(w) if matches!(self.lookup(w), Some(Value::Macro(_))) => {
                    return Ok(None)
                }
                _ => return self.next().map(Some),
            }
        }
    }

    /// The next token if it is a word (a keyword or an identifier), with the word; anything
    /// else is left unread.
    pub(super) fn next_word(&mut self) -> PResult<Option<(Rc<str>, Token)>> {
        let t = self.next()?;
        match &t.kind {
            Tok::Ident(w) => Ok(Some((w.clone(), t))),
            _ => {
                self.unget(t);
                Ok(None)
            }
        }
    }

    /// Takes the next token if it is `want`, looking softly ([`Parser::next_soft`]).
    pub(super) fn eat_soft(&mut self, want: &Tok) -> PResult<bool> {
        match self.next_soft()? {
            Some(t) if &t.kind == want => Ok(true),
            Some(t) => {
                self.unget(t);
                Ok(false)
            }
            None => Ok(false),
        }
    }

    /// Takes the next token if it is the keyword `word`, looking softly.
    pub(super) fn eat_word_soft(&mut self, word: &str) -> PResult<bool> {
        match self.next_soft()? {
            Some(t) if matches!(&t.kind, Tok::Ident(s) if &**s == word) => Ok(true),
            Some(t) => {
                self.unget(t);
                Ok(false)
            }
            None => Ok(false),
        }
    }

    /// Gives a token back.
    pub(super) fn unget(&mut self, t: Token) {
        self.pushback.push(t);
    }

    pub(super) fn expect(&mut self, want: Tok, what: &str) -> PResult<Token> {
        let t = self.next()?;
        if t.kind == want {
            Ok(t)
        } else {
            self.unexpected(&t, what)
        }
    }

    pub(super) fn eat(&mut self, want: &Tok) -> PResult<bool> {
        let t = self.next()?;
        if &t.kind == want {
            Ok(true)
        } else {
            self.unget(t);
            Ok(false)
        }
    }

    /// Takes the next token if it is the keyword `word`.
    pub(super) fn eat_word(&mut self, word: &str) -> PResult<bool> {
        let t = self.next()?;
        if matches!(&t.kind, Tok::Ident(s) if &**s == word) {
            Ok(true)
        } else {
            self.unget(t);
            Ok(false)
        }
    }

    /// An unexpected token: names POV-Ray constructs that are not implemented as such.
    pub(super) fn unexpected<T>(&self, t: &Token, expected: &str) -> PResult<T> {
        if let Tok::Ident(name) = &t.kind {
            if is_keyword(name) && self.lookup(name).is_none() {
                return self.unsupported(t.span, name, expected);
            }
        }
        self.err(
            ErrorKind::Syntax,
            format!("expected {expected}, found {}", t.kind.describe()),
            t.span,
            "unexpected here",
        )
    }

    /// A POV-Ray construct the renderer does not implement.
    pub(super) fn unsupported<T>(&self, span: Span, name: &str, expected: &str) -> PResult<T> {
        self.err_help(
            ErrorKind::Unsupported,
            format!("unsupported construct `{name}` (expected {expected})"),
            span,
            "not implemented",
            "scenes/README.md lists what rtaccel reads of POV-Ray's scene language",
        )
    }

    /// An appearance feature rendered with a stand-in when `--stand-in` is given, an error
    /// otherwise.
    pub(super) fn stand_in(&mut self, span: Span, name: &str, stand_in: &str) -> PResult<()> {
        if let Some(pending) = self.declaring.last_mut() {
            // Inside a declaration: it matters only if the scene uses the declared value.
            pending.push((span, name.to_string(), stand_in.to_string()));
            return Ok(());
        }
        if self.opts.stand_in {
            let line = format!(
                "{}: `{name}` rendered as {stand_in}",
                self.sources.place(span)
            );
            if !self.stand_ins.contains(&line) {
                self.stand_ins.push(line);
            }
            Ok(())
        } else {
            self.err_help(
                ErrorKind::Unsupported,
                format!("unsupported construct `{name}`"),
                span,
                "not implemented",
                format!("`--stand-in` renders it as {stand_in}"),
            )
        }
    }

    /// Enters a nested block or expression, failing past [`MAX_NESTING`].
    pub(super) fn enter(&mut self, span: Span) -> PResult<()> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return self.err(
                ErrorKind::Limit,
                format!("nesting deeper than {MAX_NESTING} levels"),
                span,
                "too deep",
            );
        }
        Ok(())
    }

    pub(super) fn leave(&mut self) {
        self.depth -= 1;
    }

    /// The stand-ins a declared value needs, acted on now that the scene uses it.
    pub(super) fn used(&mut self, name: &str) -> PResult<()> {
        if let Some(list) = self.taint.get(name).cloned() {
            for (span, what, stand_in) in list.iter() {
                self.stand_in(*span, what, stand_in)?;
            }
        }
        Ok(())
    }

    /// The value an identifier holds: the most local table first (POV-Ray's dynamic scope).
    pub(super) fn lookup(&self, name: &str) -> Option<&Value> {
        self.symbols.iter().rev().find_map(|t| t.get(name))
    }

    /// `#declare` (global) or `#local` (the most local table).
    pub(super) fn bind(&mut self, name: Rc<str>, value: Value, local: bool) {
        let table = if local { self.symbols.len() - 1 } else { 0 };
        self.symbols[table].insert(name, value);
    }
}
