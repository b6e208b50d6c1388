//! Expressions: floats, vectors and colours with POV-Ray's operators, `#declare`d names,
//! and the typed values statements ask for.

use glam::DVec3;

use super::cursor::{PResult, Parser};
use super::description::Rgb;
use super::error::{ErrorKind, Span};
use super::keywords::{POV_KEYWORDS, SUBSET_KEYWORDS};
use super::lexer::Tok;
use super::raw::{Sp, Value};

/// Deepest nesting of parentheses, vectors and unary operators in one expression.
const MAX_EXPR_DEPTH: usize = 64;

impl Parser<'_> {
    // ---- typed values ----

    /// An expression where `what` is expected (a clear error if the next token cannot start one).
    pub(super) fn expr_for(&mut self, what: &str) -> PResult<Sp<Value>> {
        let start = self.peek().clone();
        if !Self::starts_expr(&start.kind) {
            return self.unexpected(&start, what);
        }
        self.expr()
    }

    pub(super) fn float(&mut self, what: &str) -> PResult<Sp<f64>> {
        let v = self.expr_for(what)?;
        match v.v {
            Value::Float(f) => Ok(Sp { v: f, span: v.span }),
            other => self.err(
                ErrorKind::Type,
                format!("expected {what} (a number), found {}", other.type_name()),
                v.span,
                "not a number",
            ),
        }
    }

    pub(super) fn vector(&mut self, what: &str) -> PResult<Sp<DVec3>> {
        let v = self.expr_for(what)?;
        match v.v {
            Value::Float(f) => Ok(Sp {
                v: DVec3::splat(f),
                span: v.span,
            }),
            Value::Vector(d) => Ok(Sp { v: d, span: v.span }),
            Value::Color(_) => self.err(
                ErrorKind::Type,
                format!("expected {what}, found a color"),
                v.span,
                "a color, not a vector",
            ),
        }
    }

    pub(super) fn color(&mut self, what: &str) -> PResult<Sp<Rgb>> {
        let v = self.expr_for(what)?;
        match v.v {
            Value::Float(f) => Ok(Sp {
                v: DVec3::splat(f),
                span: v.span,
            }),
            Value::Vector(c) | Value::Color(c) => Ok(Sp { v: c, span: v.span }),
        }
    }

    pub(super) fn starts_expr(t: &Tok) -> bool {
        matches!(
            t,
            Tok::Number(_) | Tok::Ident(_) | Tok::LAngle | Tok::LParen | Tok::Minus | Tok::Plus
        )
    }

    // ---- expressions ----

    pub(super) fn expr(&mut self) -> PResult<Sp<Value>> {
        let mut lhs = self.term()?;
        loop {
            let op = match self.peek().kind {
                Tok::Plus => '+',
                Tok::Minus => '-',
                _ => return Ok(lhs),
            };
            let op_span = self.next().span;
            let rhs = self.term()?;
            lhs = self.binary(op, lhs, rhs, op_span)?;
        }
    }

    pub(super) fn term(&mut self) -> PResult<Sp<Value>> {
        let mut lhs = self.unary()?;
        loop {
            let op = match self.peek().kind {
                Tok::Star => '*',
                Tok::Slash => '/',
                _ => return Ok(lhs),
            };
            let op_span = self.next().span;
            let rhs = self.unary()?;
            lhs = self.binary(op, lhs, rhs, op_span)?;
        }
    }

    pub(super) fn enter(&mut self, span: Span) -> PResult<()> {
        self.depth += 1;
        if self.depth > MAX_EXPR_DEPTH {
            return self.err(
                ErrorKind::Syntax,
                format!("expression nested deeper than {MAX_EXPR_DEPTH} levels"),
                span,
                "too deep",
            );
        }
        Ok(())
    }

    pub(super) fn unary(&mut self) -> PResult<Sp<Value>> {
        let t = self.peek().clone();
        match t.kind {
            Tok::Minus | Tok::Plus => {
                self.next();
                self.enter(t.span)?;
                let v = self.unary();
                self.depth -= 1;
                let v = v?;
                let span = t.span.to(v.span);
                let out = if t.kind == Tok::Minus {
                    match v.v {
                        Value::Float(f) => Value::Float(-f),
                        Value::Vector(d) => Value::Vector(-d),
                        Value::Color(c) => Value::Color(-c),
                    }
                } else {
                    v.v
                };
                Ok(Sp { v: out, span })
            }
            _ => self.primary(),
        }
    }

    pub(super) fn primary(&mut self) -> PResult<Sp<Value>> {
        let t = self.next();
        match &t.kind {
            Tok::Number(v) => Ok(Sp {
                v: Value::Float(*v),
                span: t.span,
            }),
            Tok::LParen => {
                self.enter(t.span)?;
                let v = self.expr();
                self.depth -= 1;
                let v = v?;
                let close = self.expect(Tok::RParen, "`)`")?;
                Ok(Sp {
                    v: v.v,
                    span: t.span.to(close.span),
                })
            }
            Tok::LAngle => {
                self.enter(t.span)?;
                let r = self.vector_literal(t.span);
                self.depth -= 1;
                r
            }
            Tok::Ident(name) => match name.as_str() {
                "x" => Ok(Sp {
                    v: Value::Vector(DVec3::X),
                    span: t.span,
                }),
                "y" => Ok(Sp {
                    v: Value::Vector(DVec3::Y),
                    span: t.span,
                }),
                "z" => Ok(Sp {
                    v: Value::Vector(DVec3::Z),
                    span: t.span,
                }),
                "pi" => Ok(Sp {
                    v: Value::Float(std::f64::consts::PI),
                    span: t.span,
                }),
                "color" | "colour" | "rgb" => {
                    if name != "rgb" {
                        // `color rgb X`, `color X`
                        if self.peek_ident() == Some("rgb") {
                            self.next();
                        } else if let Some(next) = self.peek_ident() {
                            if POV_KEYWORDS.contains(&next) {
                                let nt = self.peek().clone();
                                return self.err_help(
                                    ErrorKind::Unsupported,
                                    format!("unsupported color form `{name} {next}`"),
                                    nt.span,
                                    "not in the supported subset",
                                    "write colors as `color rgb <r, g, b>` (or a #declare'd color)",
                                );
                            }
                        }
                    }
                    self.enter(t.span)?;
                    let v = self.unary();
                    self.depth -= 1;
                    let v = v?;
                    let span = t.span.to(v.span);
                    let c = match v.v {
                        Value::Float(f) => DVec3::splat(f),
                        Value::Vector(d) | Value::Color(d) => d,
                    };
                    Ok(Sp {
                        v: Value::Color(c),
                        span,
                    })
                }
                _ => {
                    if let Some(v) = self.declared.get(name.as_str()) {
                        Ok(Sp {
                            v: *v,
                            span: t.span,
                        })
                    } else if POV_KEYWORDS.contains(&name.as_str())
                        || SUBSET_KEYWORDS.contains(&name.as_str())
                    {
                        let kind = if SUBSET_KEYWORDS.contains(&name.as_str()) {
                            ErrorKind::Syntax
                        } else {
                            ErrorKind::Unsupported
                        };
                        let msg = if kind == ErrorKind::Unsupported {
                            format!("unsupported construct `{name}` in an expression")
                        } else {
                            format!("expected a value, found keyword `{name}`")
                        };
                        self.err_help(
                            kind,
                            msg,
                            t.span,
                            "not a value",
                            "expressions use numbers, <x, y, z>, x/y/z, pi, + - * /, parentheses and #declare'd names",
                        )
                    } else {
                        self.err(
                            ErrorKind::UnknownIdentifier,
                            format!("unknown identifier `{name}`"),
                            t.span,
                            "not #declare'd",
                        )
                    }
                }
            },
            _ => self.unexpected(&t, "a value (number, vector, color or identifier)"),
        }
    }

    pub(super) fn vector_literal(&mut self, open: Span) -> PResult<Sp<Value>> {
        let mut comps: Vec<Sp<Value>> = Vec::new();
        loop {
            comps.push(self.expr()?);
            let t = self.next();
            match t.kind {
                Tok::Comma => continue,
                Tok::RAngle => {
                    let span = open.to(t.span);
                    if comps.len() != 3 {
                        return self.err(
                            ErrorKind::Syntax,
                            format!("a vector needs 3 components, found {}", comps.len()),
                            span,
                            "wrong number of components",
                        );
                    }
                    let mut out = [0.0; 3];
                    for (o, c) in out.iter_mut().zip(&comps) {
                        match c.v {
                            Value::Float(f) => *o = f,
                            other => {
                                return self.err(
                                    ErrorKind::Type,
                                    format!(
                                        "a vector component must be a number, found {}",
                                        other.type_name()
                                    ),
                                    c.span,
                                    "not a number",
                                )
                            }
                        }
                    }
                    return Ok(Sp {
                        v: Value::Vector(DVec3::from_array(out)),
                        span,
                    });
                }
                _ => return self.unexpected(&t, "`,` or `>` in a vector"),
            }
        }
    }

    pub(super) fn binary(
        &self,
        op: char,
        a: Sp<Value>,
        b: Sp<Value>,
        op_span: Span,
    ) -> PResult<Sp<Value>> {
        let span = a.span.to(b.span);
        enum K {
            V,
            C,
        }
        let (kind, x, y) = match (a.v, b.v) {
            (Value::Float(p), Value::Float(q)) => {
                let r = self.apply(op, DVec3::splat(p), DVec3::splat(q), b.span)?;
                return self.finite(Value::Float(r.x), span);
            }
            (Value::Float(p), Value::Vector(q)) => (K::V, DVec3::splat(p), q),
            (Value::Vector(p), Value::Float(q)) => (K::V, p, DVec3::splat(q)),
            (Value::Vector(p), Value::Vector(q)) => (K::V, p, q),
            (Value::Color(p), Value::Float(q)) => (K::C, p, DVec3::splat(q)),
            (Value::Float(p), Value::Color(q)) => (K::C, DVec3::splat(p), q),
            (Value::Color(p), Value::Color(q)) => (K::C, p, q),
            (l, r) => {
                return self.err(
                    ErrorKind::Type,
                    format!(
                        "cannot combine {} and {} with `{op}`",
                        l.type_name(),
                        r.type_name()
                    ),
                    op_span,
                    "mixed color and vector",
                )
            }
        };
        let r = self.apply(op, x, y, b.span)?;
        let v = match kind {
            K::V => Value::Vector(r),
            K::C => Value::Color(r),
        };
        self.finite(v, span)
    }

    pub(super) fn apply(&self, op: char, x: DVec3, y: DVec3, rhs: Span) -> PResult<DVec3> {
        Ok(match op {
            '+' => x + y,
            '-' => x - y,
            '*' => x * y,
            _ => {
                if y.cmpeq(DVec3::ZERO).any() {
                    return self.err(
                        ErrorKind::NonFinite,
                        "division by zero",
                        rhs,
                        "this is zero",
                    );
                }
                x / y
            }
        })
    }

    pub(super) fn finite(&self, v: Value, span: Span) -> PResult<Sp<Value>> {
        let ok = match v {
            Value::Float(f) => f.is_finite(),
            Value::Vector(d) | Value::Color(d) => d.is_finite(),
        };
        if ok {
            Ok(Sp { v, span })
        } else {
            self.err(
                ErrorKind::NonFinite,
                "the result is not finite (overflow)",
                span,
                "overflows f64",
            )
        }
    }
}
