//! Objects as parsed: shapes, meshes, CSG, `object { IDENT }` copies, light sources inside
//! CSG, and the object modifiers (textures, interiors, transforms, `inverse`, `clipped_by`,
//! `bounded_by`, flags), applied in source order as POV-Ray applies them: a texture given
//! before a transform moves with the object, one given after does not.

use std::sync::Arc;

use glam::DVec3;

use super::description::{Light, TextureDef};
use super::error::{ErrorKind, Span};
use super::lexer::Tok;
use super::mesh::{MeshBuilder, TriangleMesh};
pub(crate) use super::parsed::{CsgOp, ObjKind, ObjectDef};
use super::parser::{PResult, Parser};
use super::value::Value;
use crate::geometry::{Primitive, Transform};

/// The keywords that start an object.
pub(super) const OBJECT_KEYWORDS: &[&str] = &[
    "sphere",
    "plane",
    "box",
    "cylinder",
    "cone",
    "disc",
    "torus",
    "polygon",
    "triangle",
    "smooth_triangle",
    "quadric",
    "cubic",
    "quartic",
    "poly",
    "polynomial",
    "prism",
    "lathe",
    "sor",
    "superellipsoid",
    "blob",
    "mesh",
    "mesh2",
    "union",
    "merge",
    "intersection",
    "difference",
    "object",
    "light_source",
];

/// Shapes of POV-Ray that are not implemented: an error naming them.
pub(super) const UNSUPPORTED_SHAPES: &[&str] = &[
    "height_field",
    "isosurface",
    "julia_fractal",
    "text",
    "parametric",
    "sphere_sweep",
    "bicubic_patch",
    "ovus",
    "lemon",
];

impl Parser {
    /// An object statement whose keyword `word` (at `span`) was just taken.
    pub(super) fn object(&mut self, word: &str, span: Span) -> PResult<ObjectDef> {
        if word == "light_source" {
            let l = self.light_source(span)?;
            return Ok(ObjectDef::new(ObjKind::Light(l), span));
        }
        let open = self.expect(Tok::LBrace, &format!("`{{` after `{word}`"))?;
        self.enter(open.span)?;
        let mut obj = match word {
            "object" => {
                let t = self.next()?;
                let base = match &t.kind {
                    Tok::Ident(w) => match self.lookup(w).cloned() {
                        Some(Value::Object(o)) => {
                            self.used(&w.clone())?;
                            (*o).clone()
                        }
                        Some(Value::Unsupported(what)) => {
                            return self.unsupported(t.span, what, "an object rtaccel implements")
                        }
                        Some(Value::Light(l)) => ObjectDef::new(ObjKind::Light(*l), t.span),
                        Some(other) => {
                            return self.err(
                                ErrorKind::Type,
                                format!(
                                    "`object {{ {w} }}` needs an object, `{w}` is {}",
                                    other.type_name()
                                ),
                                t.span,
                                "not an object",
                            )
                        }
                        None if OBJECT_KEYWORDS.contains(&&**w) => {
                            self.object(&w.clone(), t.span)?
                        }
                        None => return self.unexpected(&t, "an object identifier or an object"),
                    },
                    _ => return self.unexpected(&t, "an object identifier or an object"),
                };
                base
            }
            "union" | "merge" | "intersection" | "difference" => {
                let op = match word {
                    "union" => CsgOp::Union,
                    "merge" => CsgOp::Merge,
                    "intersection" => CsgOp::Intersection,
                    _ => CsgOp::Difference,
                };
                let mut children = Vec::new();
                while let Some((w, t)) = self.next_word()? {
                    if OBJECT_KEYWORDS.contains(&&*w) {
                        children.push(self.object(&w, t.span)?);
                    } else if let Some(Value::Object(o)) = self.lookup(&w) {
                        // POV-Ray 3.7 accepts a bare object identifier in CSG.
                        children.push((**o).clone());
                        self.used(&w)?;
                    } else if UNSUPPORTED_SHAPES.contains(&&*w) {
                        return self.unsupported(t.span, &w, "an object rtaccel implements");
                    } else {
                        self.unget(t);
                        break;
                    }
                }
                ObjectDef::new(ObjKind::Csg(op, children), span)
            }
            "mesh" => self.mesh(span)?,
            "mesh2" => self.mesh2(span)?,
            _ => {
                let prim = self.primitive(word, span)?;
                ObjectDef::new(ObjKind::Primitive(prim), span)
            }
        };
        obj.span = span;
        self.object_modifiers(&mut obj)?;
        self.expect(Tok::RBrace, &format!("`}}` to close `{word}`"))?;
        self.leave();
        Ok(obj)
    }

    fn primitive(&mut self, word: &str, span: Span) -> PResult<Primitive> {
        if let Some(p) = self.more_primitive(word, span)? {
            return Ok(p);
        }
        let p = match word {
            "sphere" => {
                let center = self.vector()?;
                self.eat(&Tok::Comma)?;
                let (radius, rs) = self.float_sp()?;
                self.positive(radius, rs, "sphere radius")?;
                Primitive::Sphere { center, radius }
            }
            "plane" => {
                let (normal, ns) = self.vector_sp()?;
                self.eat(&Tok::Comma)?;
                let distance = self.float()?;
                if normal.length() == 0.0 {
                    return self.err(
                        ErrorKind::InvalidValue,
                        "plane normal must not be zero",
                        ns,
                        "zero vector",
                    );
                }
                Primitive::Plane {
                    normal: normal.normalize(),
                    distance,
                }
            }
            "box" => {
                let corner1 = self.vector()?;
                self.eat(&Tok::Comma)?;
                let corner2 = self.vector()?;
                Primitive::Box { corner1, corner2 }
            }
            "cylinder" => {
                let base = self.vector()?;
                self.eat(&Tok::Comma)?;
                let cap = self.vector()?;
                self.eat(&Tok::Comma)?;
                let (radius, rs) = self.float_sp()?;
                if (cap - base).length() == 0.0 {
                    return self.err(
                        ErrorKind::InvalidValue,
                        "cylinder base and cap must differ",
                        rs,
                        "degenerate cylinder",
                    );
                }
                let open = self.eat_word("open")?;
                Primitive::Cylinder {
                    base,
                    cap,
                    radius,
                    open,
                }
            }
            "cone" => {
                let base = self.vector()?;
                self.eat(&Tok::Comma)?;
                let base_radius = self.float()?;
                self.eat(&Tok::Comma)?;
                let cap = self.vector()?;
                self.eat(&Tok::Comma)?;
                let (cap_radius, rs) = self.float_sp()?;
                if (cap - base).length() == 0.0 {
                    return self.err(
                        ErrorKind::InvalidValue,
                        "cone base and cap must differ",
                        rs,
                        "degenerate cone",
                    );
                }
                let open = self.eat_word("open")?;
                Primitive::Cone {
                    base,
                    base_radius,
                    cap,
                    cap_radius,
                    open,
                }
            }
            "disc" => {
                let center = self.vector()?;
                self.eat(&Tok::Comma)?;
                let (normal, ns) = self.vector_sp()?;
                self.eat(&Tok::Comma)?;
                let radius = self.float()?;
                let hole_radius = if self.eat(&Tok::Comma)? {
                    self.float()?
                } else {
                    0.0
                };
                if normal.length() == 0.0 {
                    return self.err(
                        ErrorKind::InvalidValue,
                        "disc normal must not be zero",
                        ns,
                        "zero vector",
                    );
                }
                Primitive::Disc {
                    center,
                    normal,
                    radius,
                    hole_radius,
                }
            }
            "torus" => {
                let major = self.float()?;
                self.eat(&Tok::Comma)?;
                let minor = self.float()?;
                let sturm = self.eat_word("sturm")?;
                Primitive::Torus {
                    major,
                    minor,
                    sturm,
                }
            }
            "polygon" => {
                let (n, ns) = self.float_sp()?;
                if !(3.0..=1.0e6).contains(&n) {
                    return self.err(
                        ErrorKind::InvalidValue,
                        "a polygon needs at least 3 points",
                        ns,
                        "too few points",
                    );
                }
                let mut points = Vec::new();
                for _ in 0..n as usize {
                    self.eat(&Tok::Comma)?;
                    let (v, _) = self.num("a polygon point")?;
                    let v = v.promote(3);
                    points.push(DVec3::new(
                        v.v[0],
                        v.v[1],
                        if v.n == 2 { 0.0 } else { v.v[2] },
                    ));
                }
                Primitive::Polygon { points }
            }
            "triangle" => {
                let p1 = self.vector()?;
                self.eat(&Tok::Comma)?;
                let p2 = self.vector()?;
                self.eat(&Tok::Comma)?;
                let p3 = self.vector()?;
                Primitive::Triangle { p1, p2, p3 }
            }
            "smooth_triangle" => {
                let mut v = [DVec3::ZERO; 6];
                for (i, slot) in v.iter_mut().enumerate() {
                    if i > 0 {
                        self.eat(&Tok::Comma)?;
                    }
                    *slot = self.vector()?;
                }
                Primitive::SmoothTriangle {
                    p1: v[0],
                    n1: v[1],
                    p2: v[2],
                    n2: v[3],
                    p3: v[4],
                    n3: v[5],
                }
            }
            "quadric" => {
                let square = self.vector()?;
                self.eat(&Tok::Comma)?;
                let mixed = self.vector()?;
                self.eat(&Tok::Comma)?;
                let linear = self.vector()?;
                self.eat(&Tok::Comma)?;
                let constant = self.float()?;
                Primitive::Quadric {
                    square,
                    mixed,
                    linear,
                    constant,
                }
            }
            other => return self.unsupported(span, other, "an object rtaccel implements"),
        };
        Ok(p)
    }

    fn positive(&self, v: f64, span: Span, what: &str) -> PResult<()> {
        if v > 0.0 {
            Ok(())
        } else {
            self.err(
                ErrorKind::InvalidValue,
                format!("{what} must be > 0, is {v}"),
                span,
                "not positive",
            )
        }
    }

    /// `mesh { triangle {...} smooth_triangle {...} ... inside_vector V }`.
    fn mesh(&mut self, span: Span) -> PResult<ObjectDef> {
        let mut mesh = MeshBuilder::default();
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::Ident(w) if &**w == "triangle" || &**w == "smooth_triangle" => w.clone(),
                Tok::Ident(w) if &**w == "inside_vector" => {
                    self.vector()?;
                    continue;
                }
                Tok::Ident(w) if &**w == "hierarchy" => {
                    self.float()?;
                    continue;
                }
                _ => {
                    self.unget(t);
                    break;
                }
            };
            let open = self.expect(Tok::LBrace, "`{` after the mesh's triangle")?;
            let p = self.primitive(&w, open.span)?;
            if self.eat_word("texture")? {
                return self.unsupported(
                    self.last_span,
                    "texture",
                    "one texture per mesh (per-triangle textures are not implemented)",
                );
            }
            self.expect(Tok::RBrace, "`}` to close the triangle")?;
            if !degenerate(&p) {
                // `primitive` parsed the `triangle` or `smooth_triangle` named above.
                mesh.push_primitive(&p);
            } else {
                eprintln!(
                    "{}: warning: degenerate triangle dropped from the mesh",
                    self.sources.place(open.span)
                );
            }
        }
        Ok(ObjectDef::new(ObjKind::Mesh(Arc::new(mesh.finish())), span))
    }

    /// `mesh2 { vertex_vectors {...} normal_vectors {...} face_indices {...} normal_indices {...} }`.
    fn mesh2(&mut self, span: Span) -> PResult<ObjectDef> {
        let mut vertices: Vec<DVec3> = Vec::new();
        let mut normals: Vec<DVec3> = Vec::new();
        let mut faces: Vec<[usize; 3]> = Vec::new();
        let mut normal_faces: Vec<[usize; 3]> = Vec::new();
        while let Some((w, t)) = self.next_word()? {
            match &*w {
                "vertex_vectors" | "normal_vectors" | "uv_vectors" => {
                    let list = self.counted(&w, |p| p.vector())?;
                    match &*w {
                        "vertex_vectors" => vertices = list,
                        "normal_vectors" => normals = list,
                        _ => {}
                    }
                }
                "face_indices" | "normal_indices" | "uv_indices" => {
                    let list = self.counted(&w, |p| {
                        let (v, s) = p.vector_sp()?;
                        // A texture index after a face is not implemented.
                        let mut idx = [0usize; 3];
                        for (k, c) in [v.x, v.y, v.z].into_iter().enumerate() {
                            if !(c >= 0.0 && c.fract() == 0.0 && c < 1.0e9) {
                                return p.err(
                                    ErrorKind::InvalidValue,
                                    format!("index {c} is not a non-negative integer"),
                                    s,
                                    "bad index",
                                );
                            }
                            idx[k] = c as usize;
                        }
                        Ok((idx, s))
                    })?;
                    let (spans, idx): (Vec<Span>, Vec<[usize; 3]>) =
                        list.into_iter().map(|(i, s)| (s, i)).unzip();
                    let limit = if &*w == "normal_indices" {
                        normals.len()
                    } else {
                        vertices.len()
                    };
                    if &*w != "uv_indices" {
                        for (i, s) in idx.iter().zip(&spans) {
                            if let Some(bad) = i.iter().find(|&&k| k >= limit) {
                                return self.err(
                                    ErrorKind::InvalidValue,
                                    format!(
                                        "{w}: index {bad} out of range ({limit} {} given before)",
                                        if &*w == "normal_indices" {
                                            "normals"
                                        } else {
                                            "vertices"
                                        }
                                    ),
                                    *s,
                                    "out of range",
                                );
                            }
                        }
                    }
                    match &*w {
                        "face_indices" => faces = idx,
                        "normal_indices" => normal_faces = idx,
                        _ => {}
                    }
                }
                "inside_vector" => {
                    self.vector()?;
                }
                "texture_list" => {
                    return self.unsupported(t.span, "texture_list", "one texture per mesh")
                }
                _ => {
                    self.unget(t);
                    break;
                }
            }
        }
        if !normal_faces.is_empty() && normal_faces.len() != faces.len() {
            return self.err(
                ErrorKind::InvalidValue,
                format!(
                    "normal_indices has {} entries, face_indices {}",
                    normal_faces.len(),
                    faces.len()
                ),
                span,
                "counts differ",
            );
        }
        if normal_faces.is_empty() && !normals.is_empty() && normals.len() == vertices.len() {
            normal_faces = faces.clone();
        }
        // Indices are below the counts checked above, and a count of what is in memory fits
        // in 32 bits.
        let index = |f: [usize; 3]| f.map(|i| i as u32);
        let mut triangles = Vec::with_capacity(faces.len());
        let mut normal_indices = Vec::new();
        for (k, f) in faces.iter().enumerate() {
            let [a, b, c] = *f;
            if zero_area(vertices[a], vertices[b], vertices[c]) {
                eprintln!(
                    "{}: warning: degenerate triangle (face {k}) dropped from the mesh",
                    self.sources.place(span)
                );
                continue;
            }
            triangles.push(index(*f));
            if let Some(&n) = normal_faces.get(k) {
                normal_indices.push(index(n));
            }
        }
        let mut mesh = TriangleMesh::flat(Arc::new(vertices), Arc::new(triangles));
        if !normal_indices.is_empty() {
            mesh.normals = Arc::new(
                normals
                    .iter()
                    .map(|&n| if n.length() == 0.0 { n } else { n.normalize() })
                    .collect(),
            );
            mesh.normal_indices = Arc::new(normal_indices);
        }
        Ok(ObjectDef::new(ObjKind::Mesh(Arc::new(mesh)), span))
    }

    /// `{ N, item, item, ... }`: never allocates for `N` before the items are there.
    fn counted<T>(
        &mut self,
        what: &str,
        mut item: impl FnMut(&mut Parser) -> PResult<T>,
    ) -> PResult<Vec<T>> {
        self.expect(Tok::LBrace, &format!("`{{` after `{what}`"))?;
        let (n, ns) = self.float_sp()?;
        if !(n >= 0.0 && n.fract() == 0.0) {
            return self.err(
                ErrorKind::InvalidValue,
                format!("{what}: count {n} is not a non-negative integer"),
                ns,
                "bad count",
            );
        }
        let mut out = Vec::new();
        for _ in 0..n as u64 {
            self.eat(&Tok::Comma)?;
            if self.peek()?.kind == Tok::RBrace {
                return self.err(
                    ErrorKind::InvalidValue,
                    format!("{what} declares {n} entries, {} follow", out.len()),
                    ns,
                    "count larger than the data",
                );
            }
            out.push(item(self)?);
        }
        self.eat(&Tok::Comma)?;
        let t = self.next()?;
        if t.kind != Tok::RBrace {
            return self.unexpected(&t, &format!("`}}` after the {n} entries of `{what}`"));
        }
        Ok(out)
    }

    /// Object modifiers up to the closing brace (not taken).
    pub(super) fn object_modifiers(&mut self, obj: &mut ObjectDef) -> PResult<()> {
        loop {
            let Some((w, t)) = self.next_word()? else {
                return Ok(());
            };
            if let Some(tr) = self.transform_item(&w, t.span)? {
                // A light is moved at once (its position is what it is); any other object
                // keeps its transform for the host's geometry.
                if let ObjKind::Light(l) = &mut obj.kind {
                    transform_light(l, &tr);
                } else {
                    obj.transform(&tr);
                }
                continue;
            }
            match &*w {
                "texture" => {
                    let tex = self.texture_block(t.span)?;
                    obj.texture = Some(match obj.texture.take() {
                        // Several textures: layers, the later on top.
                        Some(TextureDef::Layered(mut l)) => {
                            l.push(tex);
                            TextureDef::Layered(l)
                        }
                        Some(old) => TextureDef::Layered(vec![old, tex]),
                        None => tex,
                    });
                }
                "pigment" | "normal" | "finish" => {
                    let mut tex = obj.texture.take().unwrap_or_else(|| self.default_texture());
                    match &mut tex {
                        TextureDef::Plain {
                            pigment,
                            normal,
                            finish,
                        } => match &*w {
                            "pigment" => {
                                *pigment = self.pigment_block_from(t.span, Some(pigment.clone()))?
                            }
                            "normal" => *normal = Some(self.normal_block(t.span)?),
                            _ => *finish = self.finish_block(*finish)?,
                        },
                        TextureDef::Layered(layers) => {
                            let last = layers.last_mut().expect("layers");
                            if let TextureDef::Plain {
                                pigment,
                                normal,
                                finish,
                            } = last
                            {
                                match &*w {
                                    "pigment" => {
                                        *pigment =
                                            self.pigment_block_from(t.span, Some(pigment.clone()))?
                                    }
                                    "normal" => *normal = Some(self.normal_block(t.span)?),
                                    _ => *finish = self.finish_block(*finish)?,
                                }
                            } else {
                                return self.unsupported(
                                    t.span,
                                    &w,
                                    "a texture modifier on a plain texture",
                                );
                            }
                        }
                        _ => {
                            return self.unsupported(
                                t.span,
                                &w,
                                "a texture modifier on a plain texture",
                            )
                        }
                    }
                    obj.texture = Some(tex);
                }
                "interior" => {
                    obj.interior =
                        Some(self.interior_block(obj.interior.unwrap_or(self.defaults.interior))?)
                }
                "material" => {
                    let (tex, int) = self.material_block(t.span)?;
                    if let Some(tex) = tex {
                        obj.texture = Some(tex);
                    }
                    if let Some(i) = int {
                        obj.interior = Some(i);
                    }
                }
                "inverse" => obj.inverse = !obj.inverse,
                "no_shadow" => obj.flags.no_shadow = true,
                "no_image" => obj.flags.no_image = self.opt_bool()?,
                "no_reflection" => obj.flags.no_reflection = self.opt_bool()?,
                "double_illuminate" => obj.flags.double_illuminate = self.opt_bool()?,
                "hollow" => obj.flags.hollow = self.opt_bool()?,
                "no_radiosity" | "split_union" | "cutaway_textures" => {
                    if &*w == "split_union" {
                        self.opt_bool()?;
                    }
                }
                "sturm" => {
                    // An object modifier in POV-Ray 3.7: the shape's root solver.
                    let on = self.opt_bool()?;
                    if let ObjKind::Primitive(p) = &mut obj.kind {
                        p.set_sturm(on);
                    }
                }
                "hierarchy" => {
                    // Only POV-Ray's speed depends on it.
                    self.opt_bool()?;
                }
                "open" => {
                    // Accepted after the shape's parameters, as POV-Ray does.
                    if let ObjKind::Primitive(
                        Primitive::Cylinder { open, .. } | Primitive::Cone { open, .. },
                    ) = &mut obj.kind
                    {
                        *open = true;
                    }
                }
                "clipped_by" => {
                    let objs = self.object_list(t.span, "clipped_by")?;
                    obj.clipped_by.extend(objs);
                }
                "bounded_by" => {
                    let mut objs = self.object_list(t.span, "bounded_by")?;
                    if objs.len() == 1 {
                        obj.bounded_by = Some(Box::new(objs.remove(0)));
                    } else if !objs.is_empty() {
                        obj.bounded_by = Some(Box::new(ObjectDef::new(
                            ObjKind::Csg(CsgOp::Intersection, objs),
                            t.span,
                        )));
                    }
                }
                "photons" | "radiosity" => {
                    self.skip_block(&w)?;
                    self.stand_in(
                        t.span,
                        &w,
                        "nothing (no photon map or radiosity is computed)",
                    )?;
                }
                "interior_texture" => {
                    self.texture_block(t.span)?;
                    self.stand_in(t.span, &w, "the outside texture")?;
                }
                "uv_mapping" | "uv_vectors" => {
                    return self.unsupported(t.span, &w, "an object modifier rtaccel implements")
                }
                _ => {
                    self.unget(t);
                    return Ok(());
                }
            }
        }
    }

    /// `clipped_by { OBJECTS }` or `bounded_by { OBJECTS }` (`clipped_by { bounded_by }` too).
    fn object_list(&mut self, span: Span, what: &str) -> PResult<Vec<ObjectDef>> {
        self.expect(Tok::LBrace, &format!("`{{` after `{what}`"))?;
        let mut out = Vec::new();
        loop {
            let t = self.next()?;
            match &t.kind {
                Tok::RBrace => return Ok(out),
                Tok::Ident(w) if OBJECT_KEYWORDS.contains(&&**w) => {
                    let w = w.clone();
                    out.push(self.object(&w, t.span)?);
                }
                Tok::Ident(w) if &**w == "bounded_by" && what == "clipped_by" => {
                    // The object's own bounds clip it: not kept apart here.
                    let _ = span;
                }
                _ => return self.unexpected(&t, &format!("an object or `}}` in `{what}`")),
            }
        }
    }

    /// `[on|off|FLOAT]` after a flag keyword.
    pub(super) fn opt_bool(&mut self) -> PResult<bool> {
        let t = self.peek()?;
        let starts_value = match &t.kind {
            Tok::Number(_) | Tok::LParen | Tok::Bang => true,
            Tok::Ident(w) => {
                matches!(&**w, "on" | "off" | "true" | "false" | "yes" | "no")
                    || matches!(self.lookup(w), Some(Value::Num(n)) if n.is_float())
            }
            _ => false,
        };
        if starts_value {
            Ok(self.float()? != 0.0)
        } else {
            Ok(true)
        }
    }

    /// A float if one follows (a number, parentheses, a sign or a float identifier), else
    /// `default`.
    pub(super) fn opt_float(&mut self, default: f64) -> PResult<f64> {
        let t = self.peek()?;
        let starts = match &t.kind {
            Tok::Number(_) | Tok::LParen | Tok::Minus | Tok::Plus => true,
            Tok::Ident(w) => {
                matches!(self.lookup(w), Some(Value::Num(n)) if n.is_float())
                    || matches!(
                        &**w,
                        "pi" | "abs"
                            | "sqrt"
                            | "min"
                            | "max"
                            | "pow"
                            | "int"
                            | "mod"
                            | "sin"
                            | "cos"
                    )
            }
            _ => false,
        };
        if starts {
            self.float()
        } else {
            Ok(default)
        }
    }

    /// Skips a balanced `{ ... }` block after a keyword.
    pub(super) fn skip_block(&mut self, what: &str) -> PResult<()> {
        let open = self.expect(Tok::LBrace, &format!("`{{` after `{what}`"))?;
        let mut depth = 1usize;
        while depth > 0 {
            let t = self.next()?;
            match t.kind {
                Tok::LBrace => depth += 1,
                Tok::RBrace => depth -= 1,
                Tok::Eof => {
                    return self.err(
                        ErrorKind::Syntax,
                        format!("`{what}` block is not closed"),
                        open.span,
                        "opened here",
                    )
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// A transformation keyword (`translate`, `rotate`, `scale`, `matrix`, `transform`) and
    /// its value, or `None` if `word` is not one (nothing taken then).
    pub(super) fn transform_item(&mut self, word: &str, span: Span) -> PResult<Option<Transform>> {
        Ok(Some(match word {
            "translate" => Transform::translate(self.vector()?),
            "rotate" => Transform::rotate(self.vector()?),
            "scale" => {
                let (v, s) = self.vector_sp()?;
                for w in Transform::scale_warnings(v) {
                    eprintln!("{}: warning: {w}", self.sources.place(s));
                }
                Transform::scale(v)
            }
            "matrix" => {
                let (n, s) = self.matrix_values()?;
                match Transform::matrix(n) {
                    Some(t) => t,
                    None => {
                        return self.err(
                            ErrorKind::InvalidValue,
                            "matrix is singular",
                            s,
                            "no inverse",
                        )
                    }
                }
            }
            "transform" => self.transform_value(span)?,
            _ => return Ok(None),
        }))
    }

    fn matrix_values(&mut self) -> PResult<([f64; 12], Span)> {
        let open = self.expect(Tok::LAngle, "`<` of the matrix's 12 values")?;
        let mut v = [0.0; 12];
        self.in_vector += 1;
        for (i, slot) in v.iter_mut().enumerate() {
            if i > 0 {
                self.expect(Tok::Comma, "`,` between the matrix's values")?;
            }
            *slot = self.float()?;
        }
        self.in_vector -= 1;
        let close = self.expect(Tok::RAngle, "`>` after the matrix's 12 values")?;
        Ok((v, open.span.to(close.span)))
    }

    /// `transform IDENT`, `transform { IDENT? items... inverse? }`.
    pub(super) fn transform_value(&mut self, span: Span) -> PResult<Transform> {
        let t = self.next()?;
        if let Tok::Ident(w) = &t.kind {
            return match self.lookup(w) {
                Some(Value::Transform(tr)) => Ok(**tr),
                _ => self.unexpected(&t, "a transform identifier or `{`"),
            };
        }
        if t.kind != Tok::LBrace {
            return self.unexpected(&t, "a transform identifier or `{`");
        }
        let mut acc = Transform::identity();
        loop {
            let t = self.next()?;
            match &t.kind {
                Tok::RBrace => return Ok(acc),
                Tok::Ident(w) => {
                    let w = w.clone();
                    if &*w == "inverse" {
                        acc = acc.inverse();
                    } else if let Some(Value::Transform(tr)) = self.lookup(&w) {
                        acc = acc.then(&tr.clone());
                    } else if let Some(tr) = self.transform_item(&w, t.span)? {
                        acc = acc.then(&tr);
                    } else {
                        return self.unexpected(&t, "a transformation in `transform { }`");
                    }
                }
                _ => {
                    let _ = span;
                    return self.unexpected(&t, "a transformation in `transform { }`");
                }
            }
        }
    }
}

/// A triangle with no area (POV-Ray drops these from meshes with a warning).
pub(crate) fn degenerate(p: &Primitive) -> bool {
    let (a, b, c) = match p {
        Primitive::Triangle { p1, p2, p3 } | Primitive::SmoothTriangle { p1, p2, p3, .. } => {
            (*p1, *p2, *p3)
        }
        _ => return false,
    };
    zero_area(a, b, c)
}

/// Whether the triangle `a b c` has no area by the rule of [`degenerate`].
fn zero_area(a: DVec3, b: DVec3, c: DVec3) -> bool {
    (b - a).cross(c - a).length() < 1.0e-20_f64.max(0.0)
}

/// Moves a light with its object's transform.
pub(crate) fn transform_light(l: &mut Light, t: &Transform) {
    use super::description::LightKind;
    l.position = t.transform_point(l.position);
    match &mut l.kind {
        LightKind::Spot { point_at, .. } | LightKind::Cylinder { point_at, .. } => {
            *point_at = t.transform_point(*point_at)
        }
        LightKind::Point => {}
    }
    if let Some(p) = &mut l.parallel {
        *p = t.transform_point(*p);
    }
    if let Some(a) = &mut l.area {
        a.axis1 = t.transform_direction(a.axis1);
        a.axis2 = t.transform_direction(a.axis2);
    }
}
