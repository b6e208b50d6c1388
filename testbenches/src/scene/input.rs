//! The token input: the stack of frames (the scene, included files, macro bodies), the raw
//! reads that directives skip over, includes, and macro calls. As in POV-Ray, directives act
//! when the parser asks for its next token, so they may appear between any two tokens.

use std::collections::HashMap;
use std::rc::Rc;

use super::error::{ErrorKind, SourceFile, Span};
use super::lexer::{tokenize, Tok, Token};
use super::parser::{Cond, Frame, FrameKind, PResult, Parser, MAX_INCLUDE_DEPTH, MAX_MACRO_DEPTH};
use super::value::Value;

impl Parser {
    /// The next token after directives and macro calls.
    pub(super) fn next_token(&mut self) -> PResult<Token> {
        loop {
            if let Some(t) = self.pushback.pop() {
                return Ok(t);
            }
            let t = self.raw_next()?;
            match &t.kind {
                Tok::Directive(d) => {
                    let d = d.clone();
                    self.directive(&d, t.span)?;
                }
                Tok::Ident(name) => {
                    if let Some(Value::Macro(m)) = self.lookup(name) {
                        let m = m.clone();
                        self.invoke_macro(&m, t.span)?;
                    } else {
                        return Ok(t);
                    }
                }
                Tok::Eof => {
                    let frame = self.frames.last().map(|f| f.kind);
                    match frame {
                        Some(FrameKind::Include) => {
                            self.end_include(t.span)?;
                        }
                        Some(FrameKind::Macro) => {
                            return self.err(
                                ErrorKind::Syntax,
                                "macro body ends without `#end`",
                                t.span,
                                "end of file",
                            );
                        }
                        _ => {
                            if let Some(c) = self.conds.last() {
                                let (what, span) = cond_name(c);
                                return self.err(
                                    ErrorKind::Syntax,
                                    format!("`{what}` is not closed by `#end`"),
                                    span,
                                    "opened here",
                                );
                            }
                            return Ok(t);
                        }
                    }
                }
                _ => return Ok(t),
            }
        }
    }

    /// The next token of the top frame as written (no directive acted on).
    pub(super) fn raw_next(&mut self) -> PResult<Token> {
        self.tokens_read += 1;
        if self.tokens_read > self.opts.max_tokens {
            let span = self.last_span;
            let max = self.opts.max_tokens;
            return self.err(
                ErrorKind::Limit,
                format!("the scene read more than {max} tokens (a loop that never ends?)"),
                span,
                "still parsing here",
            );
        }
        let f = self.frames.last_mut().expect("a frame while parsing");
        let t = f.tokens[f.pos.min(f.tokens.len() - 1)].clone();
        if f.pos < f.tokens.len() - 1 {
            f.pos += 1;
        }
        Ok(t)
    }

    /// Reads raw tokens up to the directive that ends or continues the current conditional at
    /// its nesting level; returns its name and span. `stops` lists the directives that stop
    /// the skip at depth 0 besides `end`.
    pub(super) fn skip_to(
        &mut self,
        stops: &[&str],
        opened: Span,
        what: &str,
    ) -> PResult<(Rc<str>, Span)> {
        let mut depth = 0usize;
        loop {
            let t = self.raw_next()?;
            match &t.kind {
                Tok::Directive(d) => match &**d {
                    "if" | "ifdef" | "ifndef" | "while" | "for" | "switch" | "macro" => depth += 1,
                    "end" if depth > 0 => depth -= 1,
                    "end" => return Ok((d.clone(), t.span)),
                    other if depth == 0 && stops.contains(&other) => {
                        return Ok((d.clone(), t.span))
                    }
                    _ => {}
                },
                Tok::Eof => {
                    return self.err(
                        ErrorKind::Syntax,
                        format!("`{what}` is not closed by `#end` in this file"),
                        opened,
                        "opened here",
                    )
                }
                _ => {}
            }
        }
    }

    /// Opens an include file: the scene's folder, the library path, POV-Ray's configured paths.
    pub(super) fn include(&mut self, name: &str, span: Span) -> PResult<()> {
        let includes = self
            .frames
            .iter()
            .filter(|f| f.kind == FrameKind::Include)
            .count();
        if includes >= MAX_INCLUDE_DEPTH {
            return self.err(
                ErrorKind::Limit,
                format!(
                    "includes nested deeper than {MAX_INCLUDE_DEPTH} files (an include cycle?)"
                ),
                span,
                "one include too many",
            );
        }
        let path = match self.library.find(name) {
            Ok(p) => p,
            Err(searched) => {
                let list: Vec<String> = searched.iter().map(|p| p.display().to_string()).collect();
                return self.err_help(
                    ErrorKind::Io,
                    format!("cannot find include file \"{name}\""),
                    span,
                    "not found",
                    if list.is_empty() {
                        "no folder to search: give --library-path DIR".to_string()
                    } else {
                        format!(
                            "searched {} (add folders with --library-path DIR, POV-Ray's +L)",
                            list.join(", ")
                        )
                    },
                );
            }
        };
        let tokens = match self.token_cache.get(&path) {
            Some((_, t)) => t.clone(),
            None => {
                let text = match std::fs::read(&path) {
                    Ok(b) => String::from_utf8_lossy(&b).into_owned(),
                    Err(e) => {
                        return self.err(
                            ErrorKind::Io,
                            format!("cannot read include file {}: {e}", path.display()),
                            span,
                            "included here",
                        )
                    }
                };
                let file = self.sources.files.len() as u32;
                self.sources.files.push(SourceFile {
                    name: path.display().to_string(),
                    text: Arc::from(text.as_str()),
                });
                let toks = tokenize(file, &text).map_err(|(kind, msg, span, label)| {
                    self.sources.error(kind, msg, span, label, None)
                })?;
                let toks = Rc::new(toks);
                self.token_cache.insert(path.clone(), (file, toks.clone()));
                toks
            }
        };
        self.frames.push(Frame {
            tokens,
            pos: 0,
            kind: FrameKind::Include,
        });
        self.symbols.push(HashMap::new());
        Ok(())
    }

    fn end_include(&mut self, span: Span) -> PResult<()> {
        let depth = self.frames.len() - 1;
        if let Some(c) = self.conds.last() {
            if cond_frame(c).is_some_and(|f| f >= depth) || self.conds_in_frame(depth) {
                let (what, opened) = cond_name(c);
                return self.err(
                    ErrorKind::Syntax,
                    format!("`{what}` is not closed by `#end` in its file"),
                    opened,
                    "opened here",
                );
            }
        }
        let _ = span;
        self.frames.pop();
        self.symbols.pop();
        Ok(())
    }

    /// Whether a conditional opened in frame `depth` (or deeper) is still open.
    fn conds_in_frame(&self, depth: usize) -> bool {
        self.cond_frames.last().is_some_and(|&f| f >= depth)
    }

    /// Calls a macro: its arguments, a new symbol table with the parameters, its body next.
    pub(super) fn invoke_macro(&mut self, m: &super::value::Macro, span: Span) -> PResult<()> {
        let macros = self
            .frames
            .iter()
            .filter(|f| f.kind == FrameKind::Macro)
            .count();
        if macros >= MAX_MACRO_DEPTH {
            return self.err(
                ErrorKind::Limit,
                format!("macro calls nested deeper than {MAX_MACRO_DEPTH} (unbounded recursion?)"),
                span,
                "one call too many",
            );
        }
        self.expect(
            Tok::LParen,
            &format!("`(` after the macro name `{}`", m.name),
        )?;
        let mut args = Vec::new();
        if !self.eat(&Tok::RParen)? {
            loop {
                let v = self.rvalue()?;
                args.push(v);
                let t = self.next()?;
                match t.kind {
                    Tok::Comma => continue,
                    Tok::RParen => break,
                    _ => return self.unexpected(&t, "`,` or `)` in the macro's arguments"),
                }
            }
        }
        if args.len() != m.params.len() {
            return self.err(
                ErrorKind::Syntax,
                format!(
                    "macro `{}` takes {} argument(s), {} given (declared at {})",
                    m.name,
                    m.params.len(),
                    args.len(),
                    self.sources.place(m.span)
                ),
                span,
                "called here",
            );
        }
        let mut table = HashMap::new();
        for (p, a) in m.params.iter().zip(args) {
            table.insert(p.clone(), a);
        }
        self.symbols.push(table);
        self.frames.push(Frame {
            tokens: m.file_tokens.clone(),
            pos: m.body,
            kind: FrameKind::Macro,
        });
        self.push_cond(Cond::Macro {
            frame: self.frames.len() - 1,
            span,
        });
        Ok(())
    }

    /// Returns from the macro whose body is the top frame.
    pub(super) fn return_from_macro(&mut self) {
        self.frames.pop();
        self.symbols.pop();
    }

    pub(super) fn push_cond(&mut self, c: Cond) {
        self.cond_frames.push(self.frames.len() - 1);
        self.conds.push(c);
    }

    pub(super) fn pop_cond(&mut self) -> Option<Cond> {
        self.cond_frames.pop();
        self.conds.pop()
    }
}

use std::sync::Arc;

/// The directive that opened a conditional, and where.
pub(super) fn cond_name(c: &Cond) -> (&'static str, Span) {
    match c {
        Cond::If { span } => ("#if", *span),
        Cond::While { span, .. } => ("#while", *span),
        Cond::For { span, .. } => ("#for", *span),
        Cond::Switch { span, .. } => ("#switch", *span),
        Cond::Macro { span, .. } => ("macro call", *span),
    }
}

fn cond_frame(c: &Cond) -> Option<usize> {
    match c {
        Cond::While { frame, .. } | Cond::For { frame, .. } | Cond::Macro { frame, .. } => {
            Some(*frame)
        }
        _ => None,
    }
}
