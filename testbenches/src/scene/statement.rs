//! The scene's statements (camera, lights, objects, settings), r-values that are items
//! (`#declare T = texture { ... }`), and the scene assembled at the end: objects the
//! accelerator has a path for (a sphere or plane, alone and transformed so that it stays one)
//! go to the accelerator, every other object to the host, with its textures placed.

use std::rc::Rc;
use std::sync::Arc;

use glam::DVec3;
use modules::geom::Shape;

use super::description::{
    Camera, HostObject, Light, Object, ObjectFlags, Objects, Scene, TextureDef,
};
use super::error::{ErrorKind, Span};
use super::lexer::Tok;
use super::material::transform_texture;
use super::mesh::{MeshBuilder, TriangleMesh};
use super::object::{CsgOp, ObjKind, ObjectDef, OBJECT_KEYWORDS, UNSUPPORTED_SHAPES};
use super::parser::{PResult, Parser};
use super::settings::Globals;
use super::value::Value;
use crate::geometry::{Primitive, Solid, Transform};

/// Everything the statements collect.
#[derive(Default)]
pub(super) struct Collected {
    pub camera: Option<(Camera, Span)>,
    pub globals: Globals,
    pub objects: Vec<ObjectDef>,
}

impl Parser {
    /// Parses statements to the end of the scene.
    pub(super) fn statements(&mut self) -> PResult<Collected> {
        let mut c = Collected::default();
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::Eof => return Ok(c),
                Tok::Ident(w) => w.clone(),
                Tok::Semicolon => continue,
                _ => {
                    return self.unexpected(
                        &t,
                        "a scene statement (camera, light_source, an object, ...)",
                    )
                }
            };
            match &*w {
                "camera" => {
                    let cam = self.camera(t.span)?;
                    // POV-Ray uses the last camera of a scene.
                    c.camera = Some((cam, t.span));
                }
                "global_settings" => {
                    let mut g = std::mem::take(&mut c.globals);
                    self.global_settings(&mut g)?;
                    c.globals = g;
                }
                "background" => {
                    self.expect(Tok::LBrace, "`{` after `background`")?;
                    c.globals.background = self.rgb()?;
                    self.expect(Tok::RBrace, "`}` to close `background`")?;
                }
                "sky_sphere" => c.globals.sky_sphere = self.sky_sphere()?,
                "fog" => c.globals.fog = Some(self.fog(t.span)?),
                "atmosphere" | "media" | "rainbow" => {
                    self.skip_block(&w)?;
                    self.stand_in(t.span, &w, "nothing (no participating media or rainbow)")?;
                }
                _ if OBJECT_KEYWORDS.contains(&&*w) => {
                    let o = self.object(&w, t.span)?;
                    c.objects.push(o);
                }
                _ if UNSUPPORTED_SHAPES.contains(&&*w) => {
                    return self.unsupported(t.span, &w, "an object rtaccel implements");
                }
                _ => match self.lookup(&w) {
                    // POV-Ray accepts a bare object identifier as a statement.
                    Some(Value::Object(o)) => {
                        c.objects.push((**o).clone());
                        self.used(&w)?;
                    }
                    Some(Value::Unsupported(what)) => {
                        return self.unsupported(t.span, what, "an object rtaccel implements")
                    }
                    Some(Value::Light(l)) => c.objects.push(light_object(**l, t.span)),
                    Some(other) => {
                        return self.err(
                            ErrorKind::Syntax,
                            format!(
                                "`{w}` ({}) cannot start a scene statement",
                                other.type_name()
                            ),
                            t.span,
                            "not a statement",
                        )
                    }
                    None if super::keywords::is_keyword(&w) => {
                        return self.unsupported(t.span, &w, "a scene statement")
                    }
                    None => {
                        return self.err(
                            ErrorKind::UnknownIdentifier,
                            format!("unknown identifier `{w}`"),
                            t.span,
                            "neither a keyword nor declared",
                        )
                    }
                },
            }
        }
    }

    /// An item as an r-value (`#declare X = sphere {...}`, `= texture {...}`), or `None` when
    /// `w` does not start one (nothing taken then).
    pub(super) fn item_value(&mut self, w: &str, span: Span) -> PResult<Option<Value>> {
        let kw = |p: &mut Parser| p.next().map(|_| ());
        Ok(Some(match w {
            _ if OBJECT_KEYWORDS.contains(&w) => {
                kw(self)?;
                let o = self.object(w, span)?;
                match o.kind {
                    ObjKind::Light(l) => Value::Light(Rc::new(l)),
                    _ => Value::Object(Rc::new(o)),
                }
            }
            _ if UNSUPPORTED_SHAPES.contains(&w) => {
                // Declared, not yet used: an error only if the scene uses it.
                let name = *UNSUPPORTED_SHAPES
                    .iter()
                    .find(|s| **s == w)
                    .expect("listed");
                kw(self)?;
                self.skip_block(w)?;
                Value::Unsupported(name)
            }
            "texture" => {
                kw(self)?;
                let mut t = self.texture_block(span)?;
                // `texture {..} texture {..}`: a layered texture, the later on top.
                while self.eat_word_soft("texture")? {
                    let top = self.texture_block(self.last_span)?;
                    t = match t {
                        TextureDef::Layered(mut l) => {
                            l.push(top);
                            TextureDef::Layered(l)
                        }
                        other => TextureDef::Layered(vec![other, top]),
                    };
                }
                Value::Texture(Rc::new(t))
            }
            "pigment" => {
                kw(self)?;
                Value::Pigment(Rc::new(self.pigment_block(span)?))
            }
            "finish" => {
                kw(self)?;
                let base = self.defaults.finish;
                Value::Finish(Rc::new(self.finish_block(base)?))
            }
            "normal" => {
                kw(self)?;
                Value::Normal(Rc::new(self.normal_block(span)?))
            }
            "interior" => {
                kw(self)?;
                let base = self.defaults.interior;
                Value::Interior(Rc::new(self.interior_block(base)?))
            }
            "material" => {
                kw(self)?;
                Value::Material(Rc::new(self.material_block(span)?))
            }
            "color_map" | "colour_map" => {
                kw(self)?;
                Value::ColorMap(Rc::new(self.color_map_block()?))
            }
            "transform" => {
                kw(self)?;
                Value::Transform(Rc::new(self.transform_value(span)?))
            }
            "camera" => {
                kw(self)?;
                Value::Camera(Rc::new(self.camera(span)?))
            }
            "sky_sphere" => {
                kw(self)?;
                Value::SkySphere(Rc::new(self.sky_sphere()?))
            }
            "pigment_map" | "normal_map" | "texture_map" | "slope_map" | "density_map" => {
                kw(self)?;
                self.skip_block(w)?;
                Value::Unsupported("a map declared on its own")
            }
            "function" | "spline" => {
                kw(self)?;
                // function { ... }, function(x, y) { ... }
                if self.peek()?.kind == Tok::LParen {
                    while self.next()?.kind != Tok::RParen {}
                }
                self.skip_block(w)?;
                Value::Unsupported(if w == "function" {
                    "a function"
                } else {
                    "a spline"
                })
            }
            "array" => {
                kw(self)?;
                self.array_decl(span)?
            }
            _ => return Ok(None),
        }))
    }

    /// Builds the scene from what the statements collected.
    pub(super) fn assemble(&mut self, file: String, c: Collected) -> PResult<Scene> {
        let mut out = Assembly::default();
        for o in &c.objects {
            self.place(o, &Transform::identity(), true, &mut out)?;
        }
        let g = c.globals;
        // 3.7 and later, or a scene that sets assumed_gamma, uses it (1.0 by default);
        // an older scene without it renders as POV-Ray 3.6 did: no gamma handling, which
        // is an output gamma equal to the working one.
        let assumed_gamma = match g.assumed_gamma {
            Some(v) => v,
            None if self.version < 3.7 => 0.0,
            None => 1.0,
        };
        Ok(Scene {
            file,
            camera: c.camera.map_or(Camera::default(), |c| c.0),
            lights: out.lights,
            objects: out.objects,
            host_objects: out.host,
            textures: out.textures,
            background: g.background,
            sky_sphere: g.sky_sphere,
            fog: g.fog,
            assumed_gamma,
            ambient_light: g.ambient_light,
            max_trace_level: g.max_trace_level,
            adc_bailout: g.adc_bailout,
            version: self.version,
            stand_ins: std::mem::take(&mut self.stand_ins),
        })
    }

    /// Places one object under the transform `acc` of its ancestors.
    fn place(
        &mut self,
        o: &ObjectDef,
        acc: &Transform,
        top: bool,
        out: &mut Assembly,
    ) -> PResult<()> {
        if let ObjKind::Light(l) = &o.kind {
            let mut l = *l;
            super::object::transform_light(&mut l, acc);
            out.lights.push(l);
            return Ok(());
        }
        // Lights inside CSG light the scene wherever they are.
        let full = match &o.transform {
            Some(t) => t.then(acc),
            None => *acc,
        };
        if let ObjKind::Csg(_, children) = &o.kind {
            for ch in children {
                if let ObjKind::Light(_) = ch.kind {
                    self.place(ch, &full, false, out)?;
                }
            }
        }
        if top {
            if let Some(mesh) = accel_mesh(o) {
                // Each triangle an object of the accelerator, all with the mesh's texture;
                // the mesh stored once.
                let texture = self.texture_id(o.texture.as_ref(), acc, out);
                let interior = o.interior.unwrap_or(self.defaults.interior);
                out.objects.push_mesh(mesh, texture, interior, o.flags);
                return Ok(());
            }
            if let Some(shape) = accel_shape(o) {
                let texture = self.texture_id(o.texture.as_ref(), acc, out);
                out.objects.push(Object {
                    shape,
                    texture,
                    interior: o.interior.unwrap_or(self.defaults.interior),
                    flags: o.flags,
                });
                return Ok(());
            }
            if matches!(o.kind, ObjKind::Csg(_, ref ch) if ch.iter().all(|c| matches!(c.kind, ObjKind::Light(_))))
            {
                return Ok(());
            }
            let texture = self.texture_id(None, acc, out);
            let solid = self.solid(o, acc, out)?;
            out.host.push(HostObject {
                solid,
                texture,
                interior: o.interior.unwrap_or(self.defaults.interior),
                flags: o.flags,
            });
        }
        Ok(())
    }

    /// Registers a texture placed by `acc` (the defaults when `None`).
    fn texture_id(&self, t: Option<&TextureDef>, acc: &Transform, out: &mut Assembly) -> u32 {
        let mut tex = t.cloned().unwrap_or_else(|| self.default_texture());
        if !acc.is_identity() {
            transform_texture(&mut tex, acc);
        }
        out.textures.push(tex);
        (out.textures.len() - 1) as u32
    }

    /// The host-side solid of an object under `acc` (its ancestors' transform).
    fn solid(&mut self, o: &ObjectDef, acc: &Transform, out: &mut Assembly) -> PResult<Solid> {
        let own = o.transform.unwrap_or_else(Transform::identity);
        let full = own.then(acc);
        let mut s = match &o.kind {
            ObjKind::Primitive(p) => self.prim_solid(p.clone(), o.span)?,
            ObjKind::Mesh(mesh) => {
                let mut kids = Vec::with_capacity(mesh.len());
                for k in 0..mesh.len() {
                    kids.push(self.prim_solid(mesh.primitive(k), o.span)?);
                }
                Solid::union(kids)
            }
            ObjKind::Csg(op, children) => {
                let mut kids = Vec::new();
                for ch in children {
                    if let ObjKind::Light(_) = ch.kind {
                        continue;
                    }
                    let mut k = self.solid(ch, &full, out)?;
                    if let Some(i) = ch.interior {
                        let _ = i;
                    }
                    if ch.flags.no_shadow {
                        k = k.with_no_shadow();
                    }
                    kids.push(k);
                }
                match op {
                    CsgOp::Union => Solid::union(kids),
                    CsgOp::Merge => Solid::merge(kids),
                    CsgOp::Intersection => Solid::intersection(kids),
                    CsgOp::Difference => Solid::difference(kids),
                }
            }
            ObjKind::Light(_) => unreachable!("lights are placed apart"),
        };
        if let Some(b) = &o.bounded_by {
            let bs = self.solid(b, &Transform::identity(), out)?;
            s = s.bounded_by(bs);
        }
        for c in &o.clipped_by {
            let cs = self.solid(c, &Transform::identity(), out)?;
            s = s.clipped_by(cs);
        }
        if o.inverse {
            s = s.inverted();
        }
        if !own.is_identity() {
            s = s.transformed(&own);
        }
        if o.texture.is_some() {
            let id = self.texture_id(o.texture.as_ref(), acc, out);
            s = s.with_texture(id);
        }
        if o.flags.no_shadow {
            s = s.with_no_shadow();
        }
        Ok(s)
    }

    fn prim_solid(&self, p: Primitive, span: Span) -> PResult<Solid> {
        Solid::primitive(p).or_else(|e| {
            self.err(
                ErrorKind::InvalidValue,
                e.to_string(),
                span,
                "in this object",
            )
        })
    }
}

/// What the assembly collects.
#[derive(Default)]
struct Assembly {
    lights: Vec<Light>,
    objects: Objects,
    host: Vec<HostObject>,
    textures: Vec<TextureDef>,
}

fn light_object(l: Light, span: Span) -> ObjectDef {
    ObjectDef {
        kind: ObjKind::Light(l),
        transform: None,
        texture: None,
        interior: None,
        inverse: false,
        clipped_by: Vec::new(),
        bounded_by: None,
        flags: ObjectFlags::default(),
        span,
    }
}

/// The accelerator's shape for a top-level sphere or plane whose transform keeps it one (a
/// sphere under translations, rotations and uniform scales, as POV-Ray's sphere keeps its
/// centre and radius; a plane under any invertible transform), with no CSG modifiers.
fn accel_shape(o: &ObjectDef) -> Option<Shape> {
    if o.inverse
        || !o.clipped_by.is_empty()
        || o.bounded_by.is_some()
        || o.flags.no_image
        || o.flags.no_reflection
    {
        return None;
    }
    let ObjKind::Primitive(p) = &o.kind else {
        return None;
    };
    match (p, &o.transform) {
        (Primitive::Sphere { center, radius }, None) => Some(Shape::Sphere {
            center: *center,
            radius: *radius,
        }),
        (Primitive::Sphere { center, radius }, Some(t)) => {
            let s = uniform_scale(t)?;
            Some(Shape::Sphere {
                center: t.transform_point(*center),
                radius: radius * s,
            })
        }
        (Primitive::Triangle { p1, p2, p3 }, t) => {
            let (p1, p2, p3) = match t {
                Some(t) => (
                    t.transform_point(*p1),
                    t.transform_point(*p2),
                    t.transform_point(*p3),
                ),
                None => (*p1, *p2, *p3),
            };
            let s = Shape::Triangle { p1, p2, p3 };
            (!s.is_degenerate()).then_some(s)
        }
        (Primitive::Plane { normal, distance }, t) => {
            let (n, d) = match t {
                None => (*normal, *distance),
                Some(t) => {
                    let n = t.transform_normal(*normal).normalize();
                    let p = t.transform_point(*normal * *distance);
                    (n, n.dot(p))
                }
            };
            Some(Shape::Plane {
                normal: n,
                distance: d,
            })
        }
        _ => None,
    }
}

/// The accelerator's triangles of a top-level mesh with no CSG modifiers and no flags the
/// accelerator cannot honour: the parsed mesh itself when it has no transform (stored once,
/// shared), otherwise its vertices and normals transformed as POV-Ray transforms a mesh; the
/// triangles POV-Ray never hits left out ([`TriangleMesh::transformed`]).
fn accel_mesh(o: &ObjectDef) -> Option<Arc<TriangleMesh>> {
    let one;
    let mesh = match &o.kind {
        ObjKind::Mesh(mesh) => mesh,
        // A `smooth_triangle` on its own: a mesh of one, so that its normals reach shading.
        ObjKind::Primitive(p @ Primitive::SmoothTriangle { .. }) => {
            let mut m = MeshBuilder::default();
            m.push_primitive(p);
            one = Arc::new(m.finish());
            &one
        }
        _ => return None,
    };
    if o.inverse
        || !o.clipped_by.is_empty()
        || o.bounded_by.is_some()
        || o.flags.no_image
        || o.flags.no_reflection
    {
        return None;
    }
    if o.transform.is_none() && !(0..mesh.len()).any(|k| mesh.never_hit(k)) {
        return Some(mesh.clone());
    }
    Some(Arc::new(mesh.transformed(o.transform.as_ref())))
}

/// The scale factor of a transform that is a rotation, translation and uniform scale.
fn uniform_scale(t: &Transform) -> Option<f64> {
    let x = t.transform_direction(DVec3::X);
    let y = t.transform_direction(DVec3::Y);
    let z = t.transform_direction(DVec3::Z);
    let s = x.length();
    let tol = 1.0e-12 * s.max(1.0);
    let ok = (y.length() - s).abs() <= tol
        && (z.length() - s).abs() <= tol
        && x.dot(y).abs() <= tol * s
        && x.dot(z).abs() <= tol * s
        && y.dot(z).abs() <= tol * s
        && x.cross(y).dot(z) > 0.0;
    ok.then_some(s)
}
