//! The built-in functions of expressions: float functions (`mod`, `min`, `pow`, `select`,
//! `rand` ...), vector functions (`vcross`, `vrotate`, `vaxis_rotate` ...) and string functions
//! (`concat`, `str`, `substr` ...). `seed`/`rand` are POV-Ray's own generator, so a scene that
//! scatters objects with `rand` puts them where POV-Ray does.

use std::rc::Rc;

use glam::DVec3;

use super::error::{ErrorKind, Span};
use super::expr::Spanned;
use super::lexer::Tok;
use super::parser::{PResult, Parser};
use super::value::{Num, Value};
use crate::geometry::Transform;

/// POV-Ray's `POV_rand` (randomsequence.cpp): a 32-bit linear congruential step, the new state
/// scaled to [0, 1].
pub(crate) fn pov_rand(state: &mut u32) -> f64 {
    *state = state.wrapping_mul(1_812_433_253).wrapping_add(12_345);
    f64::from(*state) / f64::from(u32::MAX)
}

impl Parser {
    fn args(&mut self, name: &str, span: Span) -> PResult<Vec<Spanned>> {
        self.expect(Tok::LParen, &format!("`(` after `{name}`"))?;
        let mut out = Vec::new();
        if self.eat(&Tok::RParen)? {
            return Ok(out);
        }
        loop {
            out.push(self.expr()?);
            let t = self.next()?;
            match t.kind {
                Tok::Comma => continue,
                Tok::RParen => break,
                _ => return self.unexpected(&t, &format!("`,` or `)` in `{name}(...)`")),
            }
        }
        let _ = span;
        Ok(out)
    }

    fn arg_f(&self, a: &Spanned) -> PResult<f64> {
        match &a.v {
            Value::Num(n) if n.n == 1 => Ok(n.v[0]),
            other => self.err(
                ErrorKind::Type,
                format!("expected a float argument, found {}", other.type_name()),
                a.span,
                "not a float",
            ),
        }
    }

    fn arg_v(&self, a: &Spanned) -> PResult<DVec3> {
        match &a.v {
            Value::Num(n) => {
                let n = n.promote(3);
                Ok(DVec3::new(n.v[0], n.v[1], n.v[2]))
            }
            other => self.err(
                ErrorKind::Type,
                format!("expected a vector argument, found {}", other.type_name()),
                a.span,
                "not a vector",
            ),
        }
    }

    fn arg_s(&self, a: &Spanned) -> PResult<Rc<str>> {
        match &a.v {
            Value::Str(s) => Ok(s.clone()),
            other => self.err(
                ErrorKind::Type,
                format!("expected a string argument, found {}", other.type_name()),
                a.span,
                "not a string",
            ),
        }
    }

    fn count(
        &self,
        name: &str,
        a: &[Spanned],
        n: std::ops::RangeInclusive<usize>,
        span: Span,
    ) -> PResult<()> {
        if n.contains(&a.len()) {
            Ok(())
        } else {
            self.err(
                ErrorKind::Syntax,
                format!(
                    "`{name}` takes {} argument(s), {} given",
                    if n.start() == n.end() {
                        n.start().to_string()
                    } else {
                        format!("{} to {}", n.start(), n.end())
                    },
                    a.len()
                ),
                span,
                "wrong argument count",
            )
        }
    }

    /// A built-in function or constant named `name` (already taken), or `None`.
    pub(super) fn builtin(&mut self, name: &str, span: Span) -> PResult<Option<Spanned>> {
        let one: Option<fn(f64) -> f64> = match name {
            "abs" => Some(f64::abs),
            "acos" => Some(f64::acos),
            "acosh" => Some(f64::acosh),
            "asin" => Some(f64::asin),
            "asinh" => Some(f64::asinh),
            "atan" => Some(f64::atan),
            "atanh" => Some(f64::atanh),
            "ceil" => Some(f64::ceil),
            "cos" => Some(f64::cos),
            "cosh" => Some(f64::cosh),
            "degrees" => Some(f64::to_degrees),
            "exp" => Some(f64::exp),
            "floor" => Some(f64::floor),
            "int" => Some(f64::trunc),
            "ln" => Some(f64::ln),
            "log" => Some(f64::log10),
            "radians" => Some(f64::to_radians),
            "sin" => Some(f64::sin),
            "sinh" => Some(f64::sinh),
            "sqrt" => Some(f64::sqrt),
            "tan" => Some(f64::tan),
            "tanh" => Some(f64::tanh),
            _ => None,
        };
        let out = |v: Value, s: Span| Ok(Some(Spanned { v, span: s }));
        let fl = |v: f64| Value::Num(Num::float(v));
        let ve = |v: DVec3| Value::Num(Num::vec3(v.x, v.y, v.z));
        if let Some(f) = one {
            let a = self.args(name, span)?;
            self.count(name, &a, 1..=1, span)?;
            let x = self.arg_f(&a[0])?;
            let r = f(x);
            if !r.is_finite() {
                return self.err(
                    ErrorKind::NonFinite,
                    format!("`{name}({x})` is not finite"),
                    span.to(a[0].span),
                    "outside the function's domain",
                );
            }
            return out(fl(r), span);
        }
        let v = match name {
            "mod" | "pow" | "atan2" | "div" | "bitwise_and" | "bitwise_or" | "bitwise_xor" => {
                let a = self.args(name, span)?;
                let (x, y) = if name.starts_with("bitwise") {
                    self.count(name, &a, 2..=usize::MAX, span)?;
                    let mut acc = self.arg_f(&a[0])? as i64;
                    for b in &a[1..] {
                        let b = self.arg_f(b)? as i64;
                        acc = match name {
                            "bitwise_and" => acc & b,
                            "bitwise_or" => acc | b,
                            _ => acc ^ b,
                        };
                    }
                    return out(fl(acc as f64), span);
                } else {
                    self.count(name, &a, 2..=2, span)?;
                    (self.arg_f(&a[0])?, self.arg_f(&a[1])?)
                };
                let r = match name {
                    "mod" => {
                        if y == 0.0 {
                            return self.err(
                                ErrorKind::NonFinite,
                                "mod by zero",
                                span,
                                "divides by zero",
                            );
                        }
                        x % y
                    }
                    "div" => {
                        if y == 0.0 {
                            return self.err(
                                ErrorKind::NonFinite,
                                "div by zero",
                                span,
                                "divides by zero",
                            );
                        }
                        (x / y).trunc()
                    }
                    "pow" => x.powf(y),
                    _ => x.atan2(y),
                };
                if !r.is_finite() {
                    return self.err(
                        ErrorKind::NonFinite,
                        format!("`{name}` is not finite"),
                        span,
                        "not finite",
                    );
                }
                fl(r)
            }
            "min" | "max" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 1..=usize::MAX, span)?;
                let mut r = self.arg_f(&a[0])?;
                for b in &a[1..] {
                    let b = self.arg_f(b)?;
                    r = if name == "min" { r.min(b) } else { r.max(b) };
                }
                fl(r)
            }
            "select" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 3..=4, span)?;
                let c = self.arg_f(&a[0])?;
                let pick = if a.len() == 3 {
                    if c < 0.0 {
                        1
                    } else {
                        2
                    }
                } else if c < 0.0 {
                    1
                } else if c == 0.0 {
                    2
                } else {
                    3
                };
                a[pick].v.clone()
            }
            "seed" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 1..=1, span)?;
                let s = self.arg_f(&a[0])?;
                self.rand_streams.push(s as i64 as u32);
                fl((self.rand_streams.len() - 1) as f64)
            }
            "rand" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 1..=1, span)?;
                let i = self.arg_f(&a[0])?;
                let Some(state) = self.rand_streams.get_mut(i as usize).filter(|_| i >= 0.0) else {
                    return self.err(
                        ErrorKind::InvalidValue,
                        format!("rand({i}): no such random stream (make one with seed())"),
                        a[0].span,
                        "not a stream",
                    );
                };
                fl(pov_rand(state))
            }
            "strlen" | "asc" | "val" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 1..=1, span)?;
                let s = self.arg_s(&a[0])?;
                match name {
                    "strlen" => fl(s.chars().count() as f64),
                    "asc" => fl(s.chars().next().map_or(0.0, |c| c as u32 as f64)),
                    _ => fl(parse_leading_float(&s)),
                }
            }
            "strcmp" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 2..=2, span)?;
                let (x, y) = (self.arg_s(&a[0])?, self.arg_s(&a[1])?);
                fl(match x.cmp(&y) {
                    std::cmp::Ordering::Less => -1.0,
                    std::cmp::Ordering::Equal => 0.0,
                    std::cmp::Ordering::Greater => 1.0,
                })
            }
            "vdot" | "vlength" | "vnormalize" | "vcross" | "vrotate" | "vaxis_rotate" => {
                let a = self.args(name, span)?;
                let n = if matches!(name, "vlength" | "vnormalize") {
                    1
                } else if name == "vaxis_rotate" {
                    3
                } else {
                    2
                };
                self.count(name, &a, n..=n, span)?;
                let p = self.arg_v(&a[0])?;
                match name {
                    "vlength" => fl(p.length()),
                    "vnormalize" => {
                        if p.length() == 0.0 {
                            return self.err(
                                ErrorKind::NonFinite,
                                "vnormalize of a zero vector",
                                a[0].span,
                                "zero length",
                            );
                        }
                        ve(p.normalize())
                    }
                    "vdot" => fl(p.dot(self.arg_v(&a[1])?)),
                    "vcross" => ve(p.cross(self.arg_v(&a[1])?)),
                    "vrotate" => ve(Transform::rotate(self.arg_v(&a[1])?).transform_point(p)),
                    _ => {
                        let axis = self.arg_v(&a[1])?;
                        if axis.length() == 0.0 {
                            return self.err(
                                ErrorKind::InvalidValue,
                                "vaxis_rotate about a zero axis",
                                a[1].span,
                                "zero axis",
                            );
                        }
                        let deg = self.arg_f(&a[2])?;
                        ve(Transform::axis_rotate(axis, deg).transform_point(p))
                    }
                }
            }
            "defined" => {
                self.expect(Tok::LParen, "`(` after `defined`")?;
                let t = self.next_raw_ident()?;
                self.expect(Tok::RParen, "`)` after `defined(...`")?;
                fl(self.lookup(&t).is_some() as u8 as f64)
            }
            "dimensions" | "dimension_size" => {
                self.expect(Tok::LParen, &format!("`(` after `{name}`"))?;
                let ident = self.next_raw_ident()?;
                let Some(Value::Array(arr)) = self.lookup(&ident).cloned() else {
                    return self.err(
                        ErrorKind::Type,
                        format!("`{ident}` is not an array"),
                        span,
                        "not an array",
                    );
                };
                let r = if name == "dimensions" {
                    arr.borrow().dims.len() as f64
                } else {
                    self.expect(Tok::Comma, "`,` in `dimension_size`")?;
                    let (d, ds) = self.float_sp()?;
                    let dims = &arr.borrow().dims;
                    if !(d >= 1.0 && (d as usize) <= dims.len()) {
                        return self.err(
                            ErrorKind::InvalidValue,
                            format!("dimension {d} out of range"),
                            ds,
                            "no such dimension",
                        );
                    }
                    dims[d as usize - 1] as f64
                };
                self.expect(Tok::RParen, &format!("`)` to close `{name}`"))?;
                fl(r)
            }
            "file_exists" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 1..=1, span)?;
                let s = self.arg_s(&a[0])?;
                fl(self.library.find(&s).is_ok() as u8 as f64)
            }
            "concat" => {
                let a = self.args(name, span)?;
                let mut s = String::new();
                for x in &a {
                    s.push_str(&self.arg_s(x)?);
                }
                Value::Str(s.into())
            }
            "chr" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 1..=1, span)?;
                let c = char::from_u32(self.arg_f(&a[0])? as u32).unwrap_or('?');
                Value::Str(c.to_string().into())
            }
            "str" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 3..=3, span)?;
                let (v, l, p) = (self.arg_f(&a[0])?, self.arg_f(&a[1])?, self.arg_f(&a[2])?);
                Value::Str(format_str(v, l as i64, p as i64).into())
            }
            "vstr" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 5..=5, span)?;
                let Value::Num(n) = &a[1].v else {
                    return self.err(
                        ErrorKind::Type,
                        "vstr takes a vector",
                        a[1].span,
                        "not a vector",
                    );
                };
                let dims = self.arg_f(&a[0])? as usize;
                let sep = self.arg_s(&a[2])?;
                let (l, p) = (self.arg_f(&a[3])? as i64, self.arg_f(&a[4])? as i64);
                let n = n.promote(dims.clamp(1, 5) as u8);
                let parts: Vec<String> = (0..dims.clamp(1, 5))
                    .map(|i| format_str(n.v[i], l, p))
                    .collect();
                Value::Str(parts.join(&sep).into())
            }
            "substr" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 3..=3, span)?;
                let s = self.arg_s(&a[0])?;
                let (start, len) = (self.arg_f(&a[1])?, self.arg_f(&a[2])?);
                let chars: Vec<char> = s.chars().collect();
                if !(start >= 1.0
                    && len >= 0.0
                    && (start as usize - 1 + len as usize) <= chars.len())
                {
                    return self.err(
                        ErrorKind::InvalidValue,
                        "substr outside the string",
                        span,
                        "out of range",
                    );
                }
                let st = start as usize - 1;
                Value::Str(
                    chars[st..st + len as usize]
                        .iter()
                        .collect::<String>()
                        .into(),
                )
            }
            "strupr" | "strlwr" => {
                let a = self.args(name, span)?;
                self.count(name, &a, 1..=1, span)?;
                let s = self.arg_s(&a[0])?;
                Value::Str(
                    if name == "strupr" {
                        s.to_uppercase()
                    } else {
                        s.to_lowercase()
                    }
                    .into(),
                )
            }
            "datetime" | "now" => {
                return self.unsupported(
                    span,
                    name,
                    "a deterministic expression (the clock is not read)",
                );
            }
            "array" => {
                return Ok(Some(Spanned {
                    v: self.array_decl(span)?,
                    span,
                }))
            }
            _ => return Ok(None),
        };
        out(v, span)
    }

    fn next_raw_ident(&mut self) -> PResult<Rc<str>> {
        let t = self.raw_next()?;
        match &t.kind {
            Tok::Ident(s) => Ok(s.clone()),
            _ => self.unexpected(&t, "an identifier"),
        }
    }
}

/// POV-Ray's `str(value, length, precision)`: `printf("%0*.*f")` style; a negative length pads
/// with zeros... POV-Ray's rule: `length` is the minimum width (zero-padded when negative
/// is not given), `precision` < 0 means six digits.
fn format_str(v: f64, len: i64, prec: i64) -> String {
    let prec = if prec < 0 { 6 } else { prec as usize };
    let s = format!("{v:.prec$}");
    if len < 0 {
        let w = (-len) as usize;
        if s.len() < w {
            let (sign, digits) = if let Some(d) = s.strip_prefix('-') {
                ("-", d)
            } else {
                ("", s.as_str())
            };
            return format!("{sign}{}{digits}", "0".repeat(w - s.len()));
        }
        s
    } else {
        format!("{s:>w$}", w = len as usize)
    }
}

/// The float at the start of `s`, as C's `atof` reads it (0 if none).
fn parse_leading_float(s: &str) -> f64 {
    let s = s.trim_start();
    let mut end = 0;
    for i in (1..=s.len()).rev() {
        if s.is_char_boundary(i) && s[..i].parse::<f64>().is_ok() {
            end = i;
            break;
        }
    }
    s[..end].parse().unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pov_rand_is_the_documented_lcg() {
        let mut s = 0u32;
        let a = pov_rand(&mut s);
        assert_eq!(s, 12_345);
        assert_eq!(a, 12_345.0 / 4_294_967_295.0);
        let mut s = 1u32;
        pov_rand(&mut s);
        assert_eq!(s, 1_812_433_253u32.wrapping_add(12_345));
    }

    #[test]
    fn str_formats_as_pov_ray() {
        assert_eq!(format_str(1.23456, 0, 2), "1.23");
        assert_eq!(format_str(7.0, -3, 0), "007");
        assert_eq!(format_str(2.5, 6, 1), "   2.5");
        assert_eq!(parse_leading_float(" 12.5abc"), 12.5);
    }
}
