//! The language directives (`#declare`, `#if`, `#while`, `#macro`, `#include` ...), acted on
//! as the parser reads tokens.

use std::rc::Rc;

use super::error::{ErrorKind, Span};
use super::input::cond_name;
use super::lexer::Tok;
use super::parser::{Cond, FrameKind, PResult, Parser};
use super::value::{Macro, Value};

/// POV-Ray's `EPSILON` in `#case` comparisons.
const CASE_EPSILON: f64 = 1.0e-10;

impl Parser {
    pub(super) fn directive(&mut self, d: &str, span: Span) -> PResult<()> {
        match d {
            "include" => {
                let name = self.directive_string()?;
                self.include(&name, span)
            }
            "declare" | "local" => self.declare(d == "local", span),
            "undef" => {
                let t = self.raw_next()?;
                let Tok::Ident(name) = &t.kind else {
                    return self.unexpected(&t, "an identifier after `#undef`");
                };
                for table in self.symbols.iter_mut().rev() {
                    if table.remove(name).is_some() {
                        break;
                    }
                }
                Ok(())
            }
            "version" => {
                let v = self.float()?;
                self.eat_soft(&Tok::Semicolon)?;
                if !(3.0..=3.8).contains(&v) {
                    return self.err(
                        ErrorKind::InvalidValue,
                        format!("#version {v} is not supported (3.0 to 3.7 are)"),
                        span,
                        "unsupported version",
                    );
                }
                self.version = v;
                self.version_set = true;
                Ok(())
            }
            "debug" | "warning" => {
                let s = self.directive_string()?;
                if d == "warning" {
                    eprintln!("{}: warning: {s}", self.sources.place(span));
                } else {
                    eprint!("{s}");
                }
                Ok(())
            }
            "error" => {
                let s = self.directive_string()?;
                self.err(
                    ErrorKind::Limit,
                    format!("#error: {s}"),
                    span,
                    "the scene stopped here",
                )
            }
            "if" => {
                let c = self.cond_param()?;
                self.if_branch(c, span)
            }
            "ifdef" | "ifndef" => {
                self.expect(Tok::LParen, &format!("`(` after `#{d}`"))?;
                let defined = self.defined_param()?;
                self.expect(Tok::RParen, &format!("`)` to close `#{d}`"))?;
                self.if_branch(defined == (d == "ifdef"), span)
            }
            "elseif" | "else" => self.else_branch(d, span),
            "while" => {
                let frame = self.frames.len() - 1;
                let cond = self.frames[frame].pos;
                if self.cond_param()? {
                    self.push_cond(Cond::While { frame, cond, span });
                } else {
                    self.skip_to(&[], span, "#while")?;
                }
                Ok(())
            }
            "for" => self.for_loop(span),
            "switch" => self.switch(span),
            "case" | "range" => self.case(d, span),
            "break" => self.break_directive(span),
            "end" => self.end(span),
            "macro" => self.declare_macro(span),
            "default" => self.default_directive(span),
            "fopen" | "fclose" | "read" | "write" => self.unsupported(
                span,
                &format!("#{d}"),
                "a directive rtaccel implements (file input and output is not)",
            ),
            other => self.err(
                ErrorKind::Syntax,
                format!("unknown directive `#{other}`"),
                span,
                "not a POV-Ray directive",
            ),
        }
    }

    /// The string of `#include`, `#debug`, `#warning` and `#error`: a literal, a string
    /// identifier or a string function call, read without looking past it (the next token may
    /// be a directive that must act after this one).
    fn directive_string(&mut self) -> PResult<Rc<str>> {
        let t = self.next()?;
        match &t.kind {
            Tok::Str(s) => return Ok(s.clone()),
            Tok::Ident(w) => match self.lookup(w) {
                Some(Value::Str(s)) => return Ok(s.clone()),
                None => {
                    let w = w.clone();
                    if let Some(v) = self.builtin(&w, t.span)? {
                        if let Value::Str(s) = v.v {
                            return Ok(s);
                        }
                    }
                }
                _ => {}
            },
            _ => {}
        }
        self.unexpected(&t, "a string")
    }

    /// `(FLOAT)` of `#if` and `#while`: true when not zero.
    fn cond_param(&mut self) -> PResult<bool> {
        self.expect(Tok::LParen, "`(` before the condition")?;
        let v = self.float()?;
        self.expect(Tok::RParen, "`)` after the condition")?;
        Ok(v != 0.0)
    }

    /// `IDENT` or `IDENT[i]...` of `#ifdef`: whether it is defined.
    fn defined_param(&mut self) -> PResult<bool> {
        let t = self.raw_next()?;
        let Tok::Ident(name) = &t.kind else {
            return self.unexpected(&t, "an identifier");
        };
        let Some(v) = self.lookup(name).cloned() else {
            // Skip a subscript of an undefined array.
            while self.eat(&Tok::LBracket)? {
                self.float()?;
                self.expect(Tok::RBracket, "`]`")?;
            }
            return Ok(false);
        };
        if let Value::Array(a) = v {
            if self.peek()?.kind == Tok::LBracket {
                let idx = self.subscripts(&a.borrow().dims.clone())?;
                return Ok(a.borrow().data[idx.0].is_some());
            }
        }
        Ok(true)
    }

    fn if_branch(&mut self, taken: bool, span: Span) -> PResult<()> {
        if taken {
            self.push_cond(Cond::If { span });
            return Ok(());
        }
        loop {
            let (d, at) = self.skip_to(&["else", "elseif"], span, "#if")?;
            match &*d {
                "else" => {
                    self.push_cond(Cond::If { span });
                    return Ok(());
                }
                "elseif" => {
                    if self.cond_param()? {
                        self.push_cond(Cond::If { span });
                        return Ok(());
                    }
                }
                _ => {
                    let _ = at;
                    return Ok(());
                }
            }
        }
    }

    fn else_branch(&mut self, d: &str, span: Span) -> PResult<()> {
        match self.conds.last() {
            Some(Cond::If { span: opened }) => {
                let opened = *opened;
                self.pop_cond();
                self.skip_to(&[], opened, "#if")?;
                Ok(())
            }
            Some(Cond::Switch {
                running, span: o, ..
            }) if d == "else" => {
                let (running, opened) = (*running, *o);
                if running {
                    // The end of a running clause without `#break`: skip the rest.
                    self.pop_cond();
                    self.skip_to(&[], opened, "#switch")?;
                }
                Ok(())
            }
            _ => self.err(
                ErrorKind::Syntax,
                format!("`#{d}` without an open `#if`"),
                span,
                "nothing to continue",
            ),
        }
    }

    fn for_loop(&mut self, span: Span) -> PResult<()> {
        self.expect(Tok::LParen, "`(` after `#for`")?;
        let t = self.raw_next()?;
        let Tok::Ident(var) = &t.kind else {
            return self.unexpected(&t, "the loop variable's name");
        };
        let var = var.clone();
        self.expect(Tok::Comma, "`,` after the loop variable")?;
        let start = self.float()?;
        self.expect(Tok::Comma, "`,` after the start value")?;
        let end = self.float()?;
        let step = if self.eat(&Tok::Comma)? {
            self.float()?
        } else {
            1.0
        };
        self.expect(Tok::RParen, "`)` to close `#for`")?;
        if step == 0.0 {
            return self.err(
                ErrorKind::InvalidValue,
                "#for step must not be zero",
                span,
                "never ends",
            );
        }
        let frame = self.frames.len() - 1;
        let body = self.frames[frame].pos;
        let ok = if step > 0.0 {
            start <= end
        } else {
            start >= end
        };
        self.bind(
            var.clone(),
            Value::Num(super::value::Num::float(start)),
            true,
        );
        if ok {
            self.push_cond(Cond::For {
                frame,
                body,
                var,
                end,
                step,
                span,
            });
        } else {
            self.skip_to(&[], span, "#for")?;
        }
        Ok(())
    }

    fn switch(&mut self, span: Span) -> PResult<()> {
        self.expect(Tok::LParen, "`(` after `#switch`")?;
        let value = self.float()?;
        self.expect(Tok::RParen, "`)` to close `#switch`")?;
        // The first clause.
        let (d, at) = self.skip_to(&["case", "range", "else"], span, "#switch")?;
        match &*d {
            "end" => Ok(()),
            "else" => {
                self.push_cond(Cond::Switch {
                    value,
                    running: true,
                    span,
                });
                Ok(())
            }
            _ => {
                self.push_cond(Cond::Switch {
                    value,
                    running: false,
                    span,
                });
                self.case(&d, at)
            }
        }
    }

    fn case(&mut self, d: &str, span: Span) -> PResult<()> {
        let Some(Cond::Switch {
            value,
            running,
            span: opened,
        }) = self.conds.last()
        else {
            return self.err(
                ErrorKind::Syntax,
                format!("`#{d}` outside `#switch`"),
                span,
                "no switch",
            );
        };
        let (value, running, opened) = (*value, *running, *opened);
        self.expect(Tok::LParen, &format!("`(` after `#{d}`"))?;
        let a = self.float()?;
        let hit = if d == "range" {
            self.expect(Tok::Comma, "`,` between the range's ends")?;
            let b = self.float()?;
            value >= a && value <= b
        } else {
            (value - a).abs() < CASE_EPSILON
        };
        self.expect(Tok::RParen, &format!("`)` to close `#{d}`"))?;
        if running || hit {
            // A running clause falls through; a matching one starts running.
            if let Some(Cond::Switch { running, .. }) = self.conds.last_mut() {
                *running = true;
            }
            return Ok(());
        }
        let (d, at) = self.skip_to(&["case", "range", "else"], opened, "#switch")?;
        match &*d {
            "end" => {
                self.pop_cond();
                Ok(())
            }
            "else" => {
                if let Some(Cond::Switch { running, .. }) = self.conds.last_mut() {
                    *running = true;
                }
                Ok(())
            }
            _ => self.case(&d, at),
        }
    }

    fn break_directive(&mut self, span: Span) -> PResult<()> {
        match self.conds.last() {
            Some(Cond::Switch { span: opened, .. }) => {
                let opened = *opened;
                self.pop_cond();
                self.skip_to(&[], opened, "#switch")?;
                Ok(())
            }
            Some(Cond::While { .. } | Cond::For { .. }) => {
                let (_, opened) = cond_name(self.conds.last().expect("a loop"));
                self.pop_cond();
                self.skip_to(&[], opened, "loop")?;
                Ok(())
            }
            Some(Cond::If { .. }) => {
                // `#break` inside an `#if` inside a loop or switch: leave both.
                let mut skipped = 0usize;
                while let Some(Cond::If { .. }) = self.conds.last() {
                    self.pop_cond();
                    skipped += 1;
                }
                let Some(c) = self.conds.last() else {
                    return self.err(
                        ErrorKind::Syntax,
                        "`#break` outside `#switch` or a loop",
                        span,
                        "nothing to leave",
                    );
                };
                if let Cond::Macro { .. } = c {
                    return self.err(
                        ErrorKind::Syntax,
                        "`#break` outside `#switch` or a loop",
                        span,
                        "nothing to leave",
                    );
                }
                let (_, opened) = cond_name(c);
                for _ in 0..skipped {
                    self.skip_to(&[], opened, "#if")?;
                }
                self.pop_cond();
                self.skip_to(&[], opened, "loop")?;
                Ok(())
            }
            _ => self.err(
                ErrorKind::Syntax,
                "`#break` outside `#switch` or a loop",
                span,
                "nothing to leave",
            ),
        }
    }

    fn end(&mut self, span: Span) -> PResult<()> {
        let frame = self.frames.len() - 1;
        match self.pop_cond() {
            Some(Cond::If { .. }) | Some(Cond::Switch { .. }) => Ok(()),
            Some(Cond::While {
                frame: f,
                cond,
                span: opened,
            }) if f == frame => {
                self.frames[f].pos = cond;
                if self.cond_param()? {
                    self.push_cond(Cond::While {
                        frame: f,
                        cond,
                        span: opened,
                    });
                } else {
                    self.skip_to(&[], opened, "#while")?;
                }
                Ok(())
            }
            Some(Cond::For {
                frame: f,
                body,
                var,
                end,
                step,
                span: opened,
            }) if f == frame => {
                let now = match self.lookup(&var) {
                    Some(Value::Num(n)) if n.is_float() => n.v[0],
                    _ => {
                        return self.err(
                            ErrorKind::Type,
                            format!("#for variable `{var}` is no longer a float"),
                            opened,
                            "loop opened here",
                        )
                    }
                };
                let next = now + step;
                self.bind(
                    var.clone(),
                    Value::Num(super::value::Num::float(next)),
                    true,
                );
                let go = if step > 0.0 { next <= end } else { next >= end };
                if go {
                    self.frames[f].pos = body;
                    self.push_cond(Cond::For {
                        frame: f,
                        body,
                        var,
                        end,
                        step,
                        span: opened,
                    });
                }
                Ok(())
            }
            Some(Cond::Macro { frame: f, .. })
                if f == frame && self.frames[f].kind == FrameKind::Macro =>
            {
                self.return_from_macro();
                Ok(())
            }
            Some(c) => {
                let (what, opened) = cond_name(&c);
                self.err(
                    ErrorKind::Syntax,
                    format!(
                        "`#end` does not close `{what}` ({}) in this file",
                        self.sources.place(opened)
                    ),
                    span,
                    "mismatched #end",
                )
            }
            None => self.err(
                ErrorKind::Syntax,
                "`#end` without an open directive",
                span,
                "nothing to close",
            ),
        }
    }

    fn declare_macro(&mut self, span: Span) -> PResult<()> {
        let t = self.raw_next()?;
        let Tok::Ident(name) = &t.kind else {
            return self.unexpected(&t, "the macro's name after `#macro`");
        };
        let name = name.clone();
        let t = self.raw_next()?;
        if t.kind != Tok::LParen {
            return self.unexpected(&t, "`(` after the macro's name");
        }
        let mut params = Vec::new();
        loop {
            let t = self.raw_next()?;
            match &t.kind {
                Tok::RParen => break,
                Tok::Comma => continue,
                Tok::Ident(p) => params.push(p.clone()),
                _ => return self.unexpected(&t, "a parameter name or `)`"),
            }
        }
        let frame = self.frames.last().expect("a frame");
        let m = Macro {
            name: name.clone(),
            params,
            file_tokens: frame.tokens.clone(),
            body: frame.pos,
            span,
        };
        self.skip_to(&[], span, "#macro")?;
        self.bind(name, Value::Macro(Rc::new(m)), false);
        Ok(())
    }

    fn declare(&mut self, local: bool, span: Span) -> PResult<()> {
        let mut t = self.raw_next()?;
        // `#declare deprecated [once] "message" NAME = ...` (POV-Ray 3.7): the note is for
        // the scene's author; the declaration is an ordinary one.
        if matches!(&t.kind, Tok::Ident(w) if &**w == "deprecated") {
            t = self.raw_next()?;
            if matches!(&t.kind, Tok::Ident(w) if &**w == "once") {
                t = self.raw_next()?;
            }
            if let Tok::Str(_) = t.kind {
                t = self.raw_next()?;
            }
        }
        let Tok::Ident(name) = &t.kind else {
            return self.unexpected(&t, "an identifier to declare");
        };
        let name = name.clone();
        if super::keywords::is_keyword(&name) {
            return self.err(
                ErrorKind::Syntax,
                format!("`{name}` is a POV-Ray keyword and cannot be declared"),
                t.span,
                "reserved word",
            );
        }
        // `#declare A[i][j] = ...`
        if self.peek()?.kind == Tok::LBracket {
            let Some(Value::Array(a)) = self.lookup(&name).cloned() else {
                return self.err(
                    ErrorKind::Type,
                    format!("`{name}` is not an array"),
                    t.span,
                    "subscripted here",
                );
            };
            let dims = a.borrow().dims.clone();
            let (idx, _) = self.subscripts(&dims)?;
            self.expect(Tok::Equals, "`=` in the declaration")?;
            let v = self.rvalue()?;
            a.borrow_mut().data[idx] = Some(v);
            self.eat_soft(&Tok::Semicolon)?;
            return Ok(());
        }
        self.expect(Tok::Equals, &format!("`=` after `#declare {name}`"))?;
        self.declaring.push(Vec::new());
        let v = self.rvalue();
        let pending = self.declaring.pop().unwrap_or_default();
        let v = v?;
        if pending.is_empty() {
            self.taint.remove(&name);
        } else {
            self.taint.insert(name.clone(), Rc::new(pending));
        }
        let _ = span;
        // Bound before the optional `;` is looked for: looking may act on the next
        // directive, which may use the name.
        self.bind(name, v, local);
        self.eat_soft(&Tok::Semicolon)?;
        Ok(())
    }

    fn default_directive(&mut self, span: Span) -> PResult<()> {
        self.expect(Tok::LBrace, "`{` after `#default`")?;
        loop {
            let t = self.next()?;
            match &t.kind {
                Tok::RBrace => return Ok(()),
                Tok::Ident(w) => match &**w {
                    "texture" => {
                        let tex = self.texture_block(t.span)?;
                        if let super::description::TextureDef::Plain {
                            pigment,
                            normal,
                            finish,
                        } = tex
                        {
                            self.defaults.pigment = pigment;
                            self.defaults.normal = normal;
                            self.defaults.finish = finish;
                        }
                    }
                    "pigment" => self.defaults.pigment = self.pigment_block(t.span)?,
                    "finish" => {
                        let base = self.defaults.finish;
                        self.defaults.finish = self.finish_block(base)?;
                    }
                    "normal" => self.defaults.normal = Some(self.normal_block(t.span)?),
                    _ => {
                        return self
                            .unexpected(&t, "texture, pigment, finish or normal in `#default`")
                    }
                },
                _ => {
                    let _ = span;
                    return self.unexpected(&t, "texture, pigment, finish or normal in `#default`");
                }
            }
        }
    }
}
