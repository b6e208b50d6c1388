//! Expressions: floats, vectors of 2 to 5 components and colours with POV-Ray's operators and
//! promotion rules, strings, member access (`.x`, `.red`, `.t` ...), array subscripts,
//! comparisons, logic and `?:`; the typed values statements ask for; and r-values of every
//! kind (`#declare X = ...`, macro arguments).

use std::cell::RefCell;
use std::rc::Rc;

use glam::DVec3;

use super::description::{Color5, Rgb};
use super::error::{ErrorKind, Span};
use super::lexer::{Tok, Token};
use super::parser::{PResult, Parser};
use super::value::{Array, Num, Value, MAX_ARRAY_ELEMENTS};

/// A value and the span it was parsed from.
pub(super) struct Spanned {
    pub v: Value,
    pub span: Span,
}

impl Parser {
    // ---- typed values ----

    /// A numeric expression.
    pub(super) fn num(&mut self, what: &str) -> PResult<(Num, Span)> {
        let e = self.expr()?;
        match e.v {
            Value::Num(n) => Ok((n, e.span)),
            other => self.err(
                ErrorKind::Type,
                format!("expected {what}, found {}", other.type_name()),
                e.span,
                "wrong type",
            ),
        }
    }

    pub(super) fn float(&mut self) -> PResult<f64> {
        Ok(self.float_sp()?.0)
    }

    pub(super) fn float_sp(&mut self) -> PResult<(f64, Span)> {
        let (n, span) = self.num("a float")?;
        if n.n != 1 {
            return self.err(
                ErrorKind::Type,
                format!("expected a float, found {}", Value::Num(n).type_name()),
                span,
                "not a float",
            );
        }
        Ok((n.v[0], span))
    }

    /// A 3-vector: a float is promoted to all three components.
    pub(super) fn vector(&mut self) -> PResult<DVec3> {
        Ok(self.vector_sp()?.0)
    }

    pub(super) fn vector_sp(&mut self) -> PResult<(DVec3, Span)> {
        let (n, span) = self.num("a vector")?;
        if n.n == 2 {
            return self.err(
                ErrorKind::Type,
                "expected a 3-component vector, found a 2-component one",
                span,
                "too few components",
            );
        }
        let n = n.promote(3);
        Ok((DVec3::new(n.v[0], n.v[1], n.v[2]), span))
    }

    /// A colour as POV-Ray's `Parse_Colour` reads it: an optional `color`/`colour`, then
    /// `rgb`/`rgbf`/`rgbt`/`rgbft`/`srgb...` with an expression, or a colour expression (a float
    /// is promoted to all five components), then `red`/`green`/`blue`/`filter`/`transmit`/`gray`
    /// modifiers.
    pub(super) fn color5(&mut self) -> PResult<Color5> {
        self.eat_word("color")?;
        self.eat_word("colour")?;
        let mut c = [0.0; 5];
        let mut started = false;
        loop {
            let t = self.next()?;
            let word = match &t.kind {
                Tok::Ident(w) => w.clone(),
                _ => {
                    self.unget(t.clone());
                    if started {
                        return Ok(c);
                    }
                    let (n, _) = self.num("a color")?;
                    c = n.promote(5).v;
                    started = true;
                    continue;
                }
            };
            match &*word {
                "rgb" | "rgbf" | "rgbt" | "rgbft" | "srgb" | "srgbf" | "srgbt" | "srgbft"
                    if !started =>
                {
                    self.unget(t);
                    let (n, _) = self.num("a color")?;
                    c = n.v;
                    started = true;
                }
                "red" | "green" | "blue" | "filter" | "alpha" | "transmit" | "gray" | "grey" => {
                    let v = self.float()?;
                    match &*word {
                        "red" => c[0] = v,
                        "green" => c[1] = v,
                        "blue" => c[2] = v,
                        "filter" | "alpha" => c[3] = v,
                        "transmit" => c[4] = v,
                        _ => c[..3].fill(v),
                    }
                    started = true;
                }
                _ if !started && !super::keywords::is_keyword(&word) => {
                    self.unget(t);
                    let (n, _) = self.num("a color")?;
                    c = n.promote(5).v;
                    started = true;
                }
                _ => {
                    self.unget(t);
                    if !started {
                        let t = self.next()?;
                        return self.unexpected(&t, "a color");
                    }
                    return Ok(c);
                }
            }
        }
    }

    /// A colour without filter and transmit.
    pub(super) fn rgb(&mut self) -> PResult<Rgb> {
        let c = self.color5()?;
        Ok(DVec3::new(c[0], c[1], c[2]))
    }

    /// A string expression.
    pub(super) fn string_expr(&mut self) -> PResult<Rc<str>> {
        let e = self.expr()?;
        match e.v {
            Value::Str(s) => Ok(s),
            other => self.err(
                ErrorKind::Type,
                format!("expected a string, found {}", other.type_name()),
                e.span,
                "not a string",
            ),
        }
    }

    // ---- r-values ----

    /// What `#declare X =` and macro arguments take: any value.
    pub(super) fn rvalue(&mut self) -> PResult<Value> {
        let t = self.peek()?;
        if let Tok::Ident(w) = &t.kind {
            if let Some(v) = self.lookup(w) {
                if !matches!(v, Value::Num(_) | Value::Str(_) | Value::Array(_)) {
                    let v = v.clone();
                    let w = w.clone();
                    self.next()?;
                    self.used(&w)?;
                    return Ok(v);
                }
            }
            if let Some(v) = self.item_value(w, t.span)? {
                return Ok(v);
            }
        }
        Ok(self.expr()?.v)
    }

    /// An array declaration `array[d1][d2]... { initialisers }`.
    pub(super) fn array_decl(&mut self, span: Span) -> PResult<Value> {
        let mut dims = Vec::new();
        while self.eat(&Tok::LBracket)? {
            let (d, dspan) = self.float_sp()?;
            self.expect(Tok::RBracket, "`]` after the array dimension")?;
            if !(d >= 1.0 && d.is_finite()) {
                return self.err(
                    ErrorKind::InvalidValue,
                    format!("array dimension {d} must be at least 1"),
                    dspan,
                    "bad dimension",
                );
            }
            dims.push(d as usize);
        }
        if dims.is_empty() {
            return self.err(
                ErrorKind::Syntax,
                "`array` needs at least one dimension `[n]`",
                span,
                "no dimension",
            );
        }
        let total = dims
            .iter()
            .try_fold(1usize, |acc, &d| acc.checked_mul(d))
            .filter(|&n| n <= MAX_ARRAY_ELEMENTS);
        let Some(total) = total else {
            return self.err(
                ErrorKind::Limit,
                format!("array of more than {MAX_ARRAY_ELEMENTS} elements"),
                span,
                "too large",
            );
        };
        let mut data = vec![None; total];
        if self.peek()?.kind == Tok::LBrace {
            let mut at = 0usize;
            self.array_init(&dims, 0, &mut data, &mut at)?;
        }
        Ok(Value::Array(Rc::new(RefCell::new(Array { dims, data }))))
    }

    fn array_init(
        &mut self,
        dims: &[usize],
        level: usize,
        data: &mut [Option<Value>],
        at: &mut usize,
    ) -> PResult<()> {
        let open = self.expect(Tok::LBrace, "`{` of the array's initialisers")?;
        self.enter(open.span)?;
        let mut count = 0usize;
        loop {
            if self.eat(&Tok::RBrace)? {
                break;
            }
            if count == dims[level] {
                let t = self.next()?;
                return self.err(
                    ErrorKind::InvalidValue,
                    format!(
                        "more than {} initialisers for an array dimension",
                        dims[level]
                    ),
                    t.span,
                    "one too many",
                );
            }
            if level + 1 < dims.len() {
                self.array_init(dims, level + 1, data, at)?;
            } else {
                data[*at] = Some(self.rvalue()?);
                *at += 1;
            }
            count += 1;
            if !self.eat(&Tok::Comma)? {
                // POV-Ray reads initialisers with an optional comma between them.
                if self.eat(&Tok::RBrace)? {
                    break;
                }
            }
        }
        if count != dims[level] {
            return self.err(
                ErrorKind::InvalidValue,
                format!(
                    "{count} initialisers for an array dimension of {}",
                    dims[level]
                ),
                open.span,
                "wrong count",
            );
        }
        self.leave();
        Ok(())
    }

    /// `[i][j]...` for an array of `dims`: the flat index and the span.
    pub(super) fn subscripts(&mut self, dims: &[usize]) -> PResult<(usize, Span)> {
        let mut flat = 0usize;
        let mut span = self.peek()?.span;
        for &d in dims {
            self.expect(Tok::LBracket, "`[` of an array subscript")?;
            let (i, ispan) = self.float_sp()?;
            let close = self.expect(Tok::RBracket, "`]` after the subscript")?;
            span = span.to(close.span);
            let i = i.floor();
            if !(i >= 0.0 && (i as usize) < d) {
                return self.err(
                    ErrorKind::InvalidValue,
                    format!("subscript {i} out of range (the dimension is {d})"),
                    ispan,
                    "out of range",
                );
            }
            flat = flat * d + i as usize;
        }
        Ok((flat, span))
    }

    // ---- expressions ----

    /// A full expression.
    pub(super) fn expr(&mut self) -> PResult<Spanned> {
        let first = self.peek()?;
        self.enter(first.span)?;
        let c = self.logical_or()?;
        let out = if self.eat_soft(&Tok::Question)? {
            let cond = self.truth(&c)?;
            let a = self.expr()?;
            self.expect(Tok::Colon, "`:` of `?:`")?;
            let b = self.expr()?;
            let span = c.span.to(b.span);
            Spanned {
                v: if cond { a.v } else { b.v },
                span,
            }
        } else {
            c
        };
        self.leave();
        Ok(out)
    }

    fn truth(&self, e: &Spanned) -> PResult<bool> {
        match &e.v {
            Value::Num(n) if n.n == 1 => Ok(n.v[0] != 0.0),
            other => self.err(
                ErrorKind::Type,
                format!("expected a float condition, found {}", other.type_name()),
                e.span,
                "not a float",
            ),
        }
    }

    fn logical_or(&mut self) -> PResult<Spanned> {
        let mut a = self.logical_and()?;
        while self.eat_soft(&Tok::Or)? {
            let b = self.logical_and()?;
            let v = self.truth(&a)? | self.truth(&b)?;
            a = Spanned {
                v: Value::Num(Num::float(v as u8 as f64)),
                span: a.span.to(b.span),
            };
        }
        Ok(a)
    }

    fn logical_and(&mut self) -> PResult<Spanned> {
        let mut a = self.relation()?;
        while self.eat_soft(&Tok::And)? {
            let b = self.relation()?;
            let v = self.truth(&a)? & self.truth(&b)?;
            a = Spanned {
                v: Value::Num(Num::float(v as u8 as f64)),
                span: a.span.to(b.span),
            };
        }
        Ok(a)
    }

    fn relation(&mut self) -> PResult<Spanned> {
        let mut a = self.sum()?;
        loop {
            // Only a float compares: after a vector, `<` starts the next vector (`box { <..> <..> }`).
            if !matches!(&a.v, Value::Num(n) if n.is_float()) {
                return Ok(a);
            }
            let Some(t) = self.next_soft()? else {
                return Ok(a);
            };
            let op = match t.kind {
                Tok::LAngle => 0,
                Tok::LessEq => 1,
                Tok::Equals => 2,
                Tok::NotEquals => 3,
                Tok::GreaterEq => 4,
                Tok::RAngle if self.in_vector == 0 => 5,
                _ => {
                    self.unget(t);
                    return Ok(a);
                }
            };
            let b = self.sum()?;
            let (x, y) = (self.scalar(&a)?, self.scalar(&b)?);
            let r = match op {
                0 => x < y,
                1 => x <= y,
                2 => x == y,
                3 => x != y,
                4 => x >= y,
                _ => x > y,
            };
            a = Spanned {
                v: Value::Num(Num::float(r as u8 as f64)),
                span: a.span.to(b.span),
            };
        }
    }

    fn scalar(&self, e: &Spanned) -> PResult<f64> {
        match &e.v {
            Value::Num(n) if n.n == 1 => Ok(n.v[0]),
            other => self.err(
                ErrorKind::Type,
                format!("comparisons take floats, found {}", other.type_name()),
                e.span,
                "not a float",
            ),
        }
    }

    fn sum(&mut self) -> PResult<Spanned> {
        let mut a = self.product()?;
        loop {
            let Some(t) = self.next_soft()? else {
                return Ok(a);
            };
            let sub = match t.kind {
                Tok::Plus => false,
                Tok::Minus => true,
                _ => {
                    self.unget(t);
                    return Ok(a);
                }
            };
            let b = self.product()?;
            a = self.arith(a, b, if sub { '-' } else { '+' })?;
        }
    }

    fn product(&mut self) -> PResult<Spanned> {
        let mut a = self.unary()?;
        loop {
            let Some(t) = self.next_soft()? else {
                return Ok(a);
            };
            let op = match t.kind {
                Tok::Star => '*',
                Tok::Slash => '/',
                _ => {
                    self.unget(t);
                    return Ok(a);
                }
            };
            let b = self.unary()?;
            a = self.arith(a, b, op)?;
        }
    }

    /// `a op b` on numbers, component-wise after promotion to the longer operand.
    fn arith(&self, a: Spanned, b: Spanned, op: char) -> PResult<Spanned> {
        let span = a.span.to(b.span);
        let (x, y) = match (&a.v, &b.v) {
            (Value::Num(x), Value::Num(y)) => (*x, *y),
            (Value::Num(_), other) | (other, _) => {
                return self.err(
                    ErrorKind::Type,
                    format!(
                        "`{op}` takes numbers, vectors or colors, found {}",
                        other.type_name()
                    ),
                    span,
                    "wrong type",
                )
            }
        };
        let n = x.n.max(y.n);
        let (x, y) = (x.promote(n), y.promote(n));
        let mut v = [0.0; 5];
        #[allow(clippy::needless_range_loop)] // three arrays indexed alike
        for i in 0..n as usize {
            v[i] = match op {
                '+' => x.v[i] + y.v[i],
                '-' => x.v[i] - y.v[i],
                '*' => x.v[i] * y.v[i],
                _ => {
                    if y.v[i] == 0.0 {
                        return self.err(
                            ErrorKind::NonFinite,
                            "division by zero",
                            span,
                            "divides by zero",
                        );
                    }
                    x.v[i] / y.v[i]
                }
            };
            if !v[i].is_finite() {
                return self.err(
                    ErrorKind::NonFinite,
                    "the result is not finite",
                    span,
                    "overflows",
                );
            }
        }
        Ok(Spanned {
            v: Value::Num(Num {
                v,
                n,
                color: x.color || y.color,
            }),
            span,
        })
    }

    fn unary(&mut self) -> PResult<Spanned> {
        let t = self.next()?;
        match t.kind {
            Tok::Minus | Tok::Plus | Tok::Bang => {
                self.enter(t.span)?;
                let e = self.unary()?;
                self.leave();
                let span = t.span.to(e.span);
                let Value::Num(mut n) = e.v else {
                    return self.err(
                        ErrorKind::Type,
                        format!(
                            "unary {} takes a number, found {}",
                            t.kind.describe(),
                            e.v.type_name()
                        ),
                        span,
                        "wrong type",
                    );
                };
                match t.kind {
                    Tok::Minus => n.v.iter_mut().for_each(|c| *c = -*c),
                    Tok::Bang => {
                        if n.n != 1 {
                            return self.err(
                                ErrorKind::Type,
                                "`!` takes a float",
                                span,
                                "not a float",
                            );
                        }
                        n.v[0] = (n.v[0] == 0.0) as u8 as f64;
                    }
                    _ => {}
                }
                Ok(Spanned {
                    v: Value::Num(n),
                    span,
                })
            }
            _ => {
                self.unget(t);
                self.postfix()
            }
        }
    }

    fn postfix(&mut self) -> PResult<Spanned> {
        let mut e = self.primary()?;
        loop {
            let Some(t) = self.next_soft()? else {
                return Ok(e);
            };
            if t.kind != Tok::Dot {
                self.unget(t);
                return Ok(e);
            }
            let m = self.next()?;
            let Tok::Ident(name) = &m.kind else {
                return self.unexpected(&m, "a member name after `.`");
            };
            let span = e.span.to(m.span);
            let Value::Num(n) = e.v else {
                return self.err(
                    ErrorKind::Type,
                    format!("`.{name}` of {}", e.v.type_name()),
                    span,
                    "no members",
                );
            };
            let idx = match &**name {
                "x" | "u" | "red" => 0,
                "y" | "v" | "green" => 1,
                "z" | "blue" => 2,
                "t" | "filter" => 3,
                "transmit" => 4,
                "gray" | "grey" => {
                    let v = n.v[0] * 0.297 + n.v[1] * 0.589 + n.v[2] * 0.114;
                    e = Spanned {
                        v: Value::Num(Num::float(v)),
                        span,
                    };
                    continue;
                }
                _ => {
                    return self.err(
                        ErrorKind::Syntax,
                        format!("unknown member `.{name}`"),
                        m.span,
                        "not a member",
                    )
                }
            };
            let have = if n.color { 5 } else { n.n as usize };
            if n.n == 1 || idx >= have {
                return self.err(
                    ErrorKind::Type,
                    format!(
                        "`.{name}` of {} with {} component(s)",
                        Value::Num(n).type_name(),
                        n.n
                    ),
                    span,
                    "no such component",
                );
            }
            e = Spanned {
                v: Value::Num(Num::float(n.v[idx])),
                span,
            };
        }
    }

    fn primary(&mut self) -> PResult<Spanned> {
        let t = self.next()?;
        let span = t.span;
        let num = |n: Num| Spanned {
            v: Value::Num(n),
            span,
        };
        match &t.kind {
            Tok::Number(v) => Ok(num(Num::float(*v))),
            Tok::Str(s) => Ok(Spanned {
                v: Value::Str(s.clone()),
                span,
            }),
            Tok::LParen => {
                let saved = std::mem::take(&mut self.in_vector);
                let e = self.expr()?;
                self.in_vector = saved;
                let close = self.expect(Tok::RParen, "`)`")?;
                Ok(Spanned {
                    v: e.v,
                    span: span.to(close.span),
                })
            }
            Tok::LAngle => {
                self.in_vector += 1;
                let mut comps = Vec::new();
                loop {
                    let (n, s) = self.num("a vector component")?;
                    if n.n != 1 {
                        return self.err(
                            ErrorKind::Type,
                            "a vector's components must be floats",
                            s,
                            "not a float",
                        );
                    }
                    comps.push(n.v[0]);
                    let t = self.next()?;
                    match t.kind {
                        Tok::Comma => continue,
                        // POV-Ray's commas between components are optional (`< -1 0 0 >`).
                        Tok::Number(_)
                        | Tok::Ident(_)
                        | Tok::LParen
                        | Tok::Minus
                        | Tok::Plus
                        | Tok::LAngle => {
                            self.unget(t);
                            continue;
                        }
                        Tok::RAngle => {
                            self.in_vector -= 1;
                            if !(2..=5).contains(&comps.len()) {
                                return self.err(
                                    ErrorKind::Syntax,
                                    format!(
                                        "a vector has 2 to 5 components, this one {}",
                                        comps.len()
                                    ),
                                    span.to(t.span),
                                    "wrong size",
                                );
                            }
                            let mut v = [0.0; 5];
                            v[..comps.len()].copy_from_slice(&comps);
                            return Ok(Spanned {
                                v: Value::Num(Num {
                                    v,
                                    n: comps.len() as u8,
                                    color: false,
                                }),
                                span: span.to(t.span),
                            });
                        }
                        _ => return self.unexpected(&t, "`,` or `>` in a vector"),
                    }
                }
            }
            Tok::Ident(name) => {
                let name = name.clone();
                if let Some(v) = self.lookup(&name).cloned() {
                    return self.identifier_value(name, v, span);
                }
                self.keyword_value(&name, t)
            }
            _ => self.unexpected(&t, "an expression"),
        }
    }

    fn identifier_value(&mut self, name: Rc<str>, v: Value, span: Span) -> PResult<Spanned> {
        match v {
            Value::Array(a) => {
                match self.next_soft()? {
                    Some(t) if t.kind == Tok::LBracket => self.unget(t),
                    other => {
                        if let Some(t) = other {
                            self.unget(t);
                        }
                        return Ok(Spanned {
                            v: Value::Array(a),
                            span,
                        });
                    }
                }
                let dims = a.borrow().dims.clone();
                let (i, s) = self.subscripts(&dims)?;
                let elem = a.borrow().data[i].clone();
                match elem {
                    Some(v) => Ok(Spanned {
                        v,
                        span: span.to(s),
                    }),
                    None => self.err(
                        ErrorKind::InvalidValue,
                        format!("element of array `{name}` used before it is assigned"),
                        span.to(s),
                        "not initialised",
                    ),
                }
            }
            v => Ok(Spanned { v, span }),
        }
    }

    /// A keyword in an expression: constants, colour keywords and the built-in functions.
    fn keyword_value(&mut self, name: &str, t: Token) -> PResult<Spanned> {
        let span = t.span;
        let f = |v: f64| {
            Ok(Spanned {
                v: Value::Num(Num::float(v)),
                span,
            })
        };
        let vec = |x: f64, y: f64, z: f64| {
            Ok(Spanned {
                v: Value::Num(Num::vec3(x, y, z)),
                span,
            })
        };
        match name {
            "x" => vec(1.0, 0.0, 0.0),
            "y" => vec(0.0, 1.0, 0.0),
            "z" => vec(0.0, 0.0, 1.0),
            "t" => Ok(Spanned {
                v: Value::Num(Num {
                    v: [0.0, 0.0, 0.0, 1.0, 0.0],
                    n: 4,
                    color: false,
                }),
                span,
            }),
            "u" | "v" => Ok(Spanned {
                v: Value::Num(Num {
                    v: if name == "u" {
                        [1.0, 0.0, 0.0, 0.0, 0.0]
                    } else {
                        [0.0, 1.0, 0.0, 0.0, 0.0]
                    },
                    n: 2,
                    color: false,
                }),
                span,
            }),
            "pi" => f(std::f64::consts::PI),
            "tau" => f(std::f64::consts::TAU),
            "true" | "on" | "yes" => f(1.0),
            "false" | "off" | "no" => f(0.0),
            "clock" | "initial_clock" | "clock_delta" | "frame_number" | "initial_frame"
            | "final_frame" => f(if name == "clock_delta" { 1.0 } else { 0.0 }),
            "final_clock" => f(1.0),
            "clock_on" => f(0.0),
            "image_width" => f(self.opts.image_width as f64),
            "image_height" => f(self.opts.image_height as f64),
            "version" => f(self.version),
            "rgb" | "rgbf" | "rgbt" | "rgbft" | "srgb" | "srgbf" | "srgbt" | "srgbft" => {
                let (n, s) = self.num("a color")?;
                let want = match name.trim_start_matches('s') {
                    "rgb" => 3,
                    "rgbft" => 5,
                    _ => 4,
                };
                let mut p = n.promote(want);
                let mut v = [0.0; 5];
                v[..want as usize].copy_from_slice(&p.v[..want as usize]);
                if name.ends_with("rgbt") {
                    v[4] = v[3];
                    v[3] = 0.0;
                }
                if name.starts_with('s') {
                    for c in v.iter_mut().take(3) {
                        *c = srgb_decode(*c);
                    }
                    if let Some(g) = self.assumed_gamma {
                        // sRGB to the working gamma: decode to linear, encode with it.
                        for c in v.iter_mut().take(3) {
                            *c = c.max(0.0).powf(1.0 / g);
                        }
                    }
                }
                p = Num::color(v);
                Ok(Spanned {
                    v: Value::Num(p),
                    span: span.to(s),
                })
            }
            "color" | "colour" => {
                self.unget(t);
                let c = self.color5()?;
                Ok(Spanned {
                    v: Value::Num(Num::color(c)),
                    span,
                })
            }
            "red" | "green" | "blue" | "filter" | "transmit" => {
                self.unget(t);
                let c = self.color5()?;
                Ok(Spanned {
                    v: Value::Num(Num::color(c)),
                    span,
                })
            }
            _ => match self.builtin(name, span)? {
                Some(v) => Ok(v),
                None => {
                    if super::keywords::is_keyword(name) {
                        self.unsupported(span, name, "an expression")
                    } else {
                        self.err(
                            ErrorKind::UnknownIdentifier,
                            format!("unknown identifier `{name}`"),
                            span,
                            "neither a keyword nor declared",
                        )
                    }
                }
            },
        }
    }
}

/// The sRGB transfer function, decoded to linear.
pub(super) fn srgb_decode(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
