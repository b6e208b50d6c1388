//! The bodies of `poly`, `cubic`, `quartic`, `polynomial`, `prism`, `lathe`, `sor`,
//! `superellipsoid` and `blob` (POV-Ray 3.7, parse.cpp `Parse_Poly`, `Parse_Polynom`,
//! `Parse_Prism`, `Parse_Lathe`, `Parse_Sor`, `Parse_Superellipsoid`, `Parse_Blob`): from after
//! the opening `{` up to the object modifiers. Counts are checked as POV-Ray checks them, and
//! items are read one at a time (nothing is reserved for a declared count). The finished
//! primitive is prepared once here so that POV-Ray's errors (a prism outline that runs out of
//! points, a degenerate blob cylinder) point at the statement.

use glam::DVec2;

use super::error::{ErrorKind, Span};
use super::lexer::Tok;
use super::parser::{PResult, Parser};
use crate::geometry::primitive::poly::term_count;
use crate::geometry::primitive::{BlobComponent, BlobShape, SplineKind, Sweep};
use crate::geometry::{Primitive, Shape, Transform};

/// The highest order of `poly` and `polynomial` (POV-Ray 3.7, polysolv.h `MAX_ORDER`).
const MAX_POLY_ORDER: usize = crate::geometry::solver::MAX_ORDER;

impl Parser {
    /// The body of one of the shapes above (its keyword `word` at `span`, the `{` taken), or
    /// `None` with nothing read for any other word.
    pub(super) fn more_primitive(&mut self, word: &str, span: Span) -> PResult<Option<Primitive>> {
        let p = match word {
            "cubic" => self.poly_body(Some(3))?,
            "quartic" => self.poly_body(Some(4))?,
            "poly" => self.poly_body(None)?,
            "polynomial" => self.polynomial_body()?,
            "prism" => self.prism_body()?,
            "lathe" => self.lathe_body()?,
            "sor" => self.sor_body()?,
            "superellipsoid" => {
                let v = self.point2d("the superellipsoid's <e, n>")?;
                Primitive::Superellipsoid { e: v.x, n: v.y }
            }
            "blob" => self.blob_body()?,
            _ => return Ok(None),
        };
        // POV-Ray's own checks of the data (and its set-up's errors) at the statement.
        if let Err(e) = Shape::new(p.clone()) {
            return self.err(
                ErrorKind::InvalidValue,
                e.to_string(),
                span,
                "in this object",
            );
        }
        Ok(Some(p))
    }

    /// A 2D point (POV-Ray's `Parse_UV_Vect`: a float stands for both components).
    fn point2d(&mut self, what: &str) -> PResult<DVec2> {
        let (n, s) = self.num(what)?;
        if n.n > 2 || n.color {
            return self.err(
                ErrorKind::Type,
                format!("expected {what} (a 2-component vector), found a vector or color with more components"),
                s,
                "not a 2D vector",
            );
        }
        let n = n.promote(2);
        Ok(DVec2::new(n.v[0], n.v[1]))
    }

    /// A count as POV-Ray reads it (`(int)Parse_Float()`), with its span.
    fn item_count(&mut self) -> PResult<(i64, Span)> {
        let (v, s) = self.float_sp()?;
        if !v.is_finite() {
            return self.err(
                ErrorKind::InvalidValue,
                "a count must be finite",
                s,
                "not finite",
            );
        }
        Ok((v.trunc() as i64, s))
    }

    /// `sturm [bool]` right after the body (POV-Ray also takes it among the modifiers).
    fn trailing_sturm(&mut self) -> PResult<bool> {
        if self.eat_word("sturm")? {
            self.opt_bool()
        } else {
            Ok(false)
        }
    }

    /// `cubic { <20> }`, `quartic { <35> }`, `poly { ORDER, <...> }`.
    fn poly_body(&mut self, order: Option<usize>) -> PResult<Primitive> {
        let order = match order {
            Some(o) => o,
            None => {
                let (o, s) = self.item_count()?;
                self.eat(&Tok::Comma)?;
                if o < 2 || o > MAX_POLY_ORDER as i64 {
                    return self.err(
                        ErrorKind::InvalidValue,
                        "Order of poly is out of range.",
                        s,
                        "order 2 to 35",
                    );
                }
                o as usize
            }
        };
        let want = term_count(order);
        let open = self.expect(Tok::LAngle, &format!("`<` before the {want} coefficients"))?;
        self.in_vector += 1;
        let mut coefficients = Vec::new();
        let read = (|| {
            for i in 0..want {
                if i > 0 {
                    self.eat(&Tok::Comma)?;
                }
                coefficients.push(self.float()?);
            }
            Ok(())
        })();
        self.in_vector -= 1;
        read?;
        let t = self.next()?;
        if t.kind != Tok::RAngle {
            return self.err(
                ErrorKind::Syntax,
                format!("a polynomial of order {order} has {want} coefficients, found more"),
                open.span.to(t.span),
                "expected `>` here",
            );
        }
        let sturm = self.trailing_sturm()?;
        Ok(Primitive::Poly {
            order: order as u32,
            coefficients,
            sturm,
        })
    }

    /// `polynomial { ORDER, xyz(i, j, k): value, ... }`.
    fn polynomial_body(&mut self) -> PResult<Primitive> {
        let (o, s) = self.item_count()?;
        self.eat(&Tok::Comma)?;
        if o < 2 || o > MAX_POLY_ORDER as i64 {
            return self.err(
                ErrorKind::InvalidValue,
                "Order of polynom is out of range.",
                s,
                "order 2 to 35",
            );
        }
        let order = o as usize;
        // Bounded by the order's limit (8436 coefficients at most).
        let mut coefficients = vec![0.0; term_count(order)];
        while self.eat_word("xyz")? {
            self.expect(Tok::LParen, "`(` after `xyz`")?;
            let (x, xs) = self.float_sp()?;
            self.eat(&Tok::Comma)?;
            let y = self.float()?;
            self.eat(&Tok::Comma)?;
            let z = self.float()?;
            let close = self.expect(Tok::RParen, "`)` after the powers")?;
            self.expect(Tok::Colon, "`:` before the coefficient")?;
            let value = self.float()?;
            self.eat(&Tok::Comma)?;
            // POV-Ray truncates the powers to unsigned integers.
            let power = |v: f64| {
                if (0.0..1e9).contains(&v) {
                    Some(v as usize)
                } else {
                    None
                }
            };
            match (power(x), power(y), power(z)) {
                (Some(i), Some(j), Some(k)) if i + j + k <= order => {
                    coefficients[term_index(order, i, j, k)] = value;
                }
                _ => {
                    return self.err(
                        ErrorKind::InvalidValue,
                        "Coefficient of polynom is out of range.",
                        xs.to(close.span),
                        "powers must add up to at most the order",
                    )
                }
            }
        }
        let sturm = self.trailing_sturm()?;
        Ok(Primitive::Poly {
            order: order as u32,
            coefficients,
            sturm,
        })
    }

    /// `prism { [sweep] [spline] h1, h2, N, points... [open] }`.
    fn prism_body(&mut self) -> PResult<Primitive> {
        let mut spline = SplineKind::Linear;
        let mut sweep = Sweep::Linear;
        loop {
            if let Some(k) = self.spline_word()? {
                spline = k;
            } else if self.eat_word("linear_sweep")? {
                sweep = Sweep::Linear;
            } else if self.eat_word("conic_sweep")? {
                sweep = Sweep::Conic;
            } else {
                break;
            }
        }
        let height1 = self.float()?;
        self.eat(&Tok::Comma)?;
        let height2 = self.float()?;
        self.eat(&Tok::Comma)?;
        let (n, ns) = self.item_count()?;
        let problem = match spline {
            SplineKind::Linear if n < 3 => {
                Some("Prism with linear splines must have at least three points.")
            }
            SplineKind::Quadratic if n < 5 => {
                Some("Prism with quadratic splines must have at least five points.")
            }
            SplineKind::Cubic if n < 6 => {
                Some("Prism with cubic splines must have at least six points.")
            }
            SplineKind::Bezier if n < 4 || n % 4 != 0 => {
                Some("Prism with Bezier splines must have four points per segment.")
            }
            _ => None,
        };
        if let Some(msg) = problem {
            return self.err(ErrorKind::InvalidValue, msg, ns, "point count");
        }
        let points = self.point2d_list(n, "a prism point")?;
        let open = self.eat_word("open")?;
        let sturm = self.trailing_sturm()?;
        Ok(Primitive::Prism {
            sweep,
            spline,
            height1,
            height2,
            points,
            open,
            sturm,
        })
    }

    /// `lathe { [spline] N, points... }`.
    fn lathe_body(&mut self) -> PResult<Primitive> {
        let mut spline = SplineKind::Linear;
        while let Some(k) = self.spline_word()? {
            spline = k;
        }
        let (n, ns) = self.item_count()?;
        let problem = match spline {
            SplineKind::Linear if n < 2 => {
                Some("Lathe with linear splines must have at least two points.")
            }
            SplineKind::Quadratic if n < 3 => {
                Some("Lathe with quadratic splines must have at least three points.")
            }
            // POV-Ray 3.7's own wording.
            SplineKind::Cubic if n < 4 => {
                Some("Prism with cubic splines must have at least four points.")
            }
            SplineKind::Bezier if n < 4 || n % 4 != 0 => {
                Some("Lathe with Bezier splines must have four points per segment.")
            }
            _ => None,
        };
        if let Some(msg) = problem {
            return self.err(ErrorKind::InvalidValue, msg, ns, "point count");
        }
        let mut points = Vec::new();
        for i in 0..n {
            self.eat(&Tok::Comma)?;
            let (p, ps) = self.point2d_sp("a lathe point")?;
            if i > 0 && i < n - 1 && p.x < 0.0 {
                return self.err(
                    ErrorKind::InvalidValue,
                    "Incorrect point in lathe.",
                    ps,
                    "negative radius",
                );
            }
            points.push(p);
        }
        let sturm = self.trailing_sturm()?;
        Ok(Primitive::Lathe {
            spline,
            points,
            sturm,
        })
    }

    /// `sor { N, points... [open] }`.
    fn sor_body(&mut self) -> PResult<Primitive> {
        let (n, ns) = self.item_count()?;
        if n < 4 {
            return self.err(
                ErrorKind::InvalidValue,
                "Surface of revolution must have at least four points.",
                ns,
                "point count",
            );
        }
        let mut points: Vec<DVec2> = Vec::new();
        for i in 0..n {
            self.eat(&Tok::Comma)?;
            let (p, ps) = self.point2d_sp("a surface of revolution point")?;
            let falling = i > 1 && i < n - 1 && points.last().is_some_and(|q| p.y <= q.y);
            if p.x < 0.0 || falling {
                return self.err(
                    ErrorKind::InvalidValue,
                    "Incorrect point in surface of revolution.",
                    ps,
                    "negative radius or height not increasing",
                );
            }
            points.push(p);
        }
        let open = self.eat_word("open")?;
        let sturm = self.trailing_sturm()?;
        Ok(Primitive::Sor {
            points,
            open,
            sturm,
        })
    }

    /// `blob { threshold T, sphere { }, cylinder { }, component S, R, C ... }`.
    fn blob_body(&mut self) -> PResult<Primitive> {
        let mut threshold = 1.0;
        let mut components = Vec::new();
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::Ident(w) => w.clone(),
                _ => {
                    self.unget(t);
                    break;
                }
            };
            match &*w {
                "threshold" => threshold = self.float()?,
                "component" => {
                    // The old form: strength, radius, centre.
                    let strength = self.float()?;
                    self.eat(&Tok::Comma)?;
                    let radius = self.float()?;
                    self.eat(&Tok::Comma)?;
                    let center = self.vector()?;
                    components.push(BlobComponent {
                        shape: BlobShape::Sphere { center, radius },
                        strength,
                        transform: None,
                    });
                }
                "sphere" | "cylinder" => {
                    let open = self.expect(Tok::LBrace, &format!("`{{` after `{w}`"))?;
                    self.enter(open.span)?;
                    let shape = if &*w == "sphere" {
                        let center = self.vector()?;
                        self.eat(&Tok::Comma)?;
                        let radius = self.float()?;
                        BlobShape::Sphere { center, radius }
                    } else {
                        let base = self.vector()?;
                        self.eat(&Tok::Comma)?;
                        let apex = self.vector()?;
                        self.eat(&Tok::Comma)?;
                        let radius = self.float()?;
                        BlobShape::Cylinder { base, apex, radius }
                    };
                    self.eat(&Tok::Comma)?;
                    self.eat_word("strength")?;
                    let (strength, ss) = self.float_sp()?;
                    if let BlobShape::Cylinder { base, apex, .. } = shape {
                        if (apex - base).length() < crate::geometry::EPSILON {
                            return self.err(
                                ErrorKind::InvalidValue,
                                "Degenerate cylindrical component in blob.",
                                open.span.to(ss),
                                "ends coincide",
                            );
                        }
                    }
                    let transform = self.blob_component_modifiers()?;
                    self.expect(Tok::RBrace, &format!("`}}` to close the blob's `{w}`"))?;
                    self.leave();
                    components.push(BlobComponent {
                        shape,
                        strength,
                        transform,
                    });
                }
                _ => {
                    self.unget(t);
                    break;
                }
            }
        }
        let sturm = self.trailing_sturm()?;
        Ok(Primitive::Blob {
            threshold,
            components,
            sturm,
        })
    }

    /// A blob component's transforms, composed in order (POV-Ray's
    /// `Parse_Blob_Element_Mods`); its own textures are rendered with the blob's texture.
    fn blob_component_modifiers(&mut self) -> PResult<Option<Transform>> {
        let mut acc: Option<Transform> = None;
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::Ident(w) => w.clone(),
                _ => {
                    self.unget(t);
                    return Ok(acc);
                }
            };
            if let Some(tr) = self.transform_item(&w, t.span)? {
                acc = Some(match acc {
                    Some(a) => a.then(&tr),
                    None => tr,
                });
                continue;
            }
            match &*w {
                "texture" | "pigment" | "normal" | "finish" => {
                    self.skip_block(&w)?;
                    self.stand_in(
                        t.span,
                        "a blob component's own texture",
                        "the blob's texture",
                    )?;
                }
                _ => {
                    self.unget(t);
                    return Ok(acc);
                }
            }
        }
    }

    /// `linear_spline`, `quadratic_spline`, `cubic_spline` or `bezier_spline`, if next.
    fn spline_word(&mut self) -> PResult<Option<SplineKind>> {
        for (w, k) in [
            ("linear_spline", SplineKind::Linear),
            ("quadratic_spline", SplineKind::Quadratic),
            ("cubic_spline", SplineKind::Cubic),
            ("bezier_spline", SplineKind::Bezier),
        ] {
            if self.eat_word(w)? {
                return Ok(Some(k));
            }
        }
        Ok(None)
    }

    /// `n` 2D points, each after an optional comma.
    fn point2d_list(&mut self, n: i64, what: &str) -> PResult<Vec<DVec2>> {
        let mut points = Vec::new();
        for _ in 0..n {
            self.eat(&Tok::Comma)?;
            points.push(self.point2d(what)?);
        }
        Ok(points)
    }

    fn point2d_sp(&mut self, what: &str) -> PResult<(DVec2, Span)> {
        let start = self.peek()?.span;
        let p = self.point2d(what)?;
        Ok((p, start.to(self.last_span)))
    }
}

/// The position of the coefficient of `x^i y^j z^k` in POV-Ray's order for `order`.
fn term_index(order: usize, i: usize, j: usize, k: usize) -> usize {
    let mut n = 0;
    for a in (0..=order).rev() {
        for b in (0..=order - a).rev() {
            for c in (0..=order - a - b).rev() {
                if (a, b, c) == (i, j, k) {
                    return n;
                }
                n += 1;
            }
        }
    }
    unreachable!("powers within the order")
}

#[cfg(test)]
mod tests {
    use super::super::parse_str;
    use super::*;
    use crate::geometry::Ray;
    use glam::DVec3;

    fn shape_of(src: &str) -> Primitive {
        let text = format!("camera {{ location <0, 0, -5> look_at 0 }}\n{src}");
        let scene = parse_str("shapes.pov", &text).unwrap_or_else(|e| panic!("{src}: {e}"));
        assert_eq!(scene.host_objects.len(), 1, "{src}");
        let solid = &scene.host_objects[0].solid;
        solid.shape().expect("a primitive").primitive().clone()
    }

    fn error_of(src: &str) -> String {
        let text = format!("camera {{ location <0, 0, -5> look_at 0 }}\n{src}");
        parse_str("shapes.pov", &text).unwrap_err().to_string()
    }

    #[test]
    fn term_positions() {
        assert_eq!(term_index(4, 4, 0, 0), 0);
        assert_eq!(term_index(4, 0, 0, 0), 34);
        assert_eq!(term_index(4, 0, 4, 0), 20);
        assert_eq!(term_index(2, 1, 0, 1), 2);
    }

    #[test]
    fn polys() {
        let q = shape_of("quartic { <1,0,0,0,2,0,0,2,0,-1.16,0,0,0,0,0,0,0,0,0,0,1,0,0,2,0,-1.16,0,0,0,0,1,0,-0.68,0,0.2704> sturm }");
        match q {
            Primitive::Poly {
                order,
                coefficients,
                sturm,
            } => {
                assert_eq!(order, 4);
                assert_eq!(coefficients.len(), 35);
                assert_eq!(coefficients[9], -1.16);
                assert!(sturm);
            }
            other => panic!("{other:?}"),
        }
        let p = shape_of("poly { 2, <1, 0, 0, 0, 1, 0, 0, 1, 0, -1> }");
        assert!(matches!(p, Primitive::Poly { order: 2, .. }));
        let p = shape_of(
            "polynomial { 2, xyz(2,0,0): 1, xyz(0,2,0): 1, xyz(0,0,2): 1, xyz(0,0,0): -1 }",
        );
        let Primitive::Poly { coefficients, .. } = p else {
            panic!()
        };
        assert_eq!(
            coefficients,
            vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, -1.0]
        );
        assert!(error_of("poly { 9, <1> }").contains("expected"));
        assert!(error_of("poly { 40, <1> }").contains("Order of poly is out of range."));
        assert!(error_of("cubic { <1, 2, 3> }").contains("expected"));
    }

    #[test]
    fn prism_lathe_sor() {
        let p = shape_of(
            "prism { conic_sweep bezier_spline 1, 0, 4, <0,0>, <1,0>, <1,1>, <0,0> open }",
        );
        match p {
            Primitive::Prism {
                sweep,
                spline,
                height1,
                height2,
                points,
                open,
                ..
            } => {
                assert_eq!((sweep, spline), (Sweep::Conic, SplineKind::Bezier));
                assert_eq!((height1, height2), (1.0, 0.0));
                assert_eq!(points.len(), 4);
                assert!(open);
            }
            other => panic!("{other:?}"),
        }
        let p = shape_of("prism { -1, 1, 4, <-1,-1>, <1,-1>, <1,1>, <-1,1> }");
        let Primitive::Prism { points, .. } = p else {
            panic!()
        };
        assert_eq!(points[3], DVec2::new(-1.0, 1.0));
        assert!(
            error_of("prism { quadratic_spline 0, 1, 4, <0,0>, <1,0>, <1,1>, <0,0> }")
                .contains("Prism with quadratic splines must have at least five points.")
        );
        assert!(error_of("prism { 0, 1, 3, <0,0>, <1,0,0>, <1,1> }").contains("2-component"));
        let l = shape_of("lathe { cubic_spline 5, <0,0>, <1,0>, <1,1>, <0,1>, <0, 2> sturm }");
        assert!(matches!(
            l,
            Primitive::Lathe {
                spline: SplineKind::Cubic,
                sturm: true,
                ..
            }
        ));
        assert!(error_of("lathe { 3, <0,0>, <-1,0>, <1,1> }").contains("Incorrect point in lathe."));
        let s = shape_of("sor { 4, <0,0>, <1,1>, <1,2>, <0,3> open }");
        assert!(matches!(s, Primitive::Sor { open: true, .. }));
        assert!(error_of("sor { 4, <0,0>, <1,1>, <1,1>, <0,3> }")
            .contains("Incorrect point in surface of revolution."));
        // A huge declared count reads points until they run out.
        assert!(error_of("lathe { 1000000000000, <0,0>, <1,1> }").contains("expected"));
    }

    #[test]
    fn superellipsoid_and_blob() {
        let s = shape_of("superellipsoid { <1, 0.5> }");
        assert_eq!(s, Primitive::Superellipsoid { e: 1.0, n: 0.5 });
        let b = shape_of(
            "blob { threshold 0.5 sphere { <0,0,0>, 1, strength 2 translate x } \
             cylinder { <0,0,0>, <0,1,0>, 0.5, 1 scale 2 } component 1, 2, <0,1,0> sturm }",
        );
        match b {
            Primitive::Blob {
                threshold,
                components,
                sturm,
            } => {
                assert_eq!(threshold, 0.5);
                assert_eq!(components.len(), 3);
                assert_eq!(components[0].strength, 2.0);
                let t = components[0].transform.expect("a transform");
                assert_eq!(t.transform_point(DVec3::ZERO), DVec3::X);
                assert!(components[2].transform.is_none());
                assert!(sturm);
            }
            other => panic!("{other:?}"),
        }
        assert!(
            error_of("blob { threshold 0.5 }").contains("Need at least one component in a blob.")
        );
        assert!(error_of("blob { cylinder { 0, 0, 1, 1 } }")
            .contains("Degenerate cylindrical component in blob."));
        // The blob renders: one sphere component of radius 2 and strength 1 at threshold
        // 0.25 has its surface at radius 2 sqrt(1/2).
        let text =
            "camera { location <0, 0, -5> look_at 0 }\nblob { threshold 0.25 sphere { 0, 2, 1 } }";
        let scene = parse_str("blob.pov", text).unwrap();
        let solid = &scene.host_objects[0].solid;
        let mut out = Vec::new();
        let mut counts = crate::geometry::ShapeTests::default();
        solid.all_intersections(
            &Ray::new(DVec3::new(0.0, 0.0, -5.0), DVec3::Z),
            &mut out,
            &mut counts,
        );
        out.sort_by(|a, b| a.t.total_cmp(&b.t));
        assert!(
            (out[0].t - (5.0 - 2.0 * 0.5f64.sqrt())).abs() < 1e-9,
            "{out:?}"
        );
        assert_eq!(counts.get(crate::geometry::ShapeKind::Blob), 1);
    }
}
