//! Recursive-descent parser of the statements: tokens -> raw records (every value with its
//! span); expressions are in `expr`, validation into a [`Scene`](super::Scene) in `validate`.

use std::collections::HashMap;

use super::cursor::{PResult, Parser};
use super::description::Light;
use super::error::{ErrorKind, Source, Span};
use super::keywords::{POV_KEYWORDS, SUBSET_KEYWORDS};
use super::lexer::{tokenize, Tok, Token};
use super::raw::{RawCamera, RawFinish, RawObject, RawScene, RawShape};

/// Parses the source into raw records.
pub(crate) fn parse(src: &Source<'_>) -> PResult<RawScene> {
    let toks = tokenize(src.text)
        .map_err(|(kind, msg, span, label)| src.error(kind, msg, span, label, None))?;
    let mut p = Parser {
        src,
        toks,
        pos: 0,
        declared: HashMap::new(),
        depth: 0,
    };
    p.scene()
}

impl Parser<'_> {
    fn scene(&mut self) -> PResult<RawScene> {
        let mut scene = RawScene::default();
        loop {
            let t = self.next();
            match &t.kind {
                Tok::Eof => return Ok(scene),
                Tok::Directive(d) => self.directive(d, t.span)?,
                Tok::Ident(name) => match name.as_str() {
                    "global_settings" => self.global_settings(&mut scene)?,
                    "camera" => {
                        if let Some(first) = scene.camera.keyword {
                            let (l, c) = self.src.line_column(first.offset);
                            let at = format!(" (the first is at {l}:{c})");
                            return self.err(
                                ErrorKind::InvalidValue,
                                format!("a second `camera`{at}: the subset allows one camera"),
                                t.span,
                                "second camera",
                            );
                        }
                        scene.camera.keyword = Some(t.span);
                        self.camera(&mut scene.camera)?;
                    }
                    "light_source" => {
                        let light = self.light_source()?;
                        scene.lights.push(light);
                    }
                    "sphere" | "plane" => {
                        let obj = self.object(name == "sphere")?;
                        scene.objects.push(obj);
                    }
                    "background" => {
                        self.expect(Tok::LBrace, "`{` after `background`")?;
                        let c = self.color("a background color")?;
                        self.expect(Tok::RBrace, "`}` to close `background`")?;
                        scene.background = Some(c);
                    }
                    _ => {
                        return self.statement_error(&t, name);
                    }
                },
                _ => {
                    return self.unexpected(
                        &t,
                        "a scene statement (camera, light_source, sphere, plane, ...)",
                    )
                }
            }
        }
    }

    fn statement_error<T>(&self, t: &Token, name: &str) -> PResult<T> {
        if POV_KEYWORDS.contains(&name) {
            self.err_help(
                ErrorKind::Unsupported,
                format!("unsupported construct `{name}`"),
                t.span,
                "not in the supported subset",
                "scenes/README.md lists the supported POV-Ray subset",
            )
        } else if self.declared.contains_key(name) || SUBSET_KEYWORDS.contains(&name) {
            self.err(
                ErrorKind::Syntax,
                format!("`{name}` cannot start a scene statement"),
                t.span,
                "expected camera, light_source, sphere, plane, background, global_settings or a directive",
            )
        } else {
            self.err(
                ErrorKind::UnknownIdentifier,
                format!("unknown identifier `{name}`"),
                t.span,
                "neither a keyword of the subset nor #declare'd",
            )
        }
    }

    fn directive(&mut self, d: &str, span: Span) -> PResult<()> {
        match d {
            "version" => {
                let v = self.float("a version number after `#version`")?;
                self.eat(&Tok::Semicolon);
                if (v.v - 3.7).abs() > 1e-9 {
                    return self.err_help(
                        ErrorKind::InvalidValue,
                        format!("unsupported `#version {}`", v.v),
                        v.span,
                        "only 3.7 is supported",
                        "the subset follows POV-Ray 3.7: write `#version 3.7;`",
                    );
                }
                Ok(())
            }
            "declare" => {
                let t = self.next();
                let name = match &t.kind {
                    Tok::Ident(n) => n.clone(),
                    _ => return self.unexpected(&t, "an identifier after `#declare`"),
                };
                if SUBSET_KEYWORDS.contains(&name.as_str()) || POV_KEYWORDS.contains(&name.as_str())
                {
                    return self.err(
                        ErrorKind::Syntax,
                        format!("`{name}` is a keyword and cannot be #declare'd"),
                        t.span,
                        "reserved word",
                    );
                }
                self.expect(Tok::Equals, "`=` after the #declare name")?;
                let value = self.expr()?;
                self.eat(&Tok::Semicolon);
                self.declared.insert(name, value.v);
                Ok(())
            }
            _ => self.err_help(
                ErrorKind::Unsupported,
                format!("unsupported directive `#{d}`"),
                span,
                "not in the supported subset",
                "the subset has #version and #declare (of numbers, vectors and colors) only",
            ),
        }
    }

    fn block_item(&mut self, block: &str) -> PResult<Option<Token>> {
        let t = self.next();
        match &t.kind {
            Tok::RBrace => Ok(None),
            Tok::Ident(_) => Ok(Some(t)),
            Tok::Eof => self.err(
                ErrorKind::Syntax,
                format!("unexpected end of file inside `{block}`: missing `}}`"),
                t.span,
                "file ends here",
            ),
            _ => self.unexpected(&t, &format!("a `{block}` item or `}}`")),
        }
    }

    fn ident_of(t: &Token) -> &str {
        match &t.kind {
            Tok::Ident(s) => s,
            _ => "",
        }
    }

    fn global_settings(&mut self, scene: &mut RawScene) -> PResult<()> {
        self.expect(Tok::LBrace, "`{` after `global_settings`")?;
        while let Some(t) = self.block_item("global_settings")? {
            match Self::ident_of(&t) {
                "assumed_gamma" => scene.gamma = Some(self.float("a gamma value")?),
                other => return self.item_error(&t, other, "global_settings", "assumed_gamma"),
            }
        }
        Ok(())
    }

    fn item_error<T>(&self, t: &Token, name: &str, block: &str, allowed: &str) -> PResult<T> {
        let kind = if POV_KEYWORDS.contains(&name) {
            ErrorKind::Unsupported
        } else if self.declared.contains_key(name) || SUBSET_KEYWORDS.contains(&name) {
            ErrorKind::Syntax
        } else {
            ErrorKind::UnknownIdentifier
        };
        let msg = match kind {
            ErrorKind::Unsupported => format!("unsupported construct `{name}` in `{block}`"),
            ErrorKind::UnknownIdentifier => format!("unknown identifier `{name}` in `{block}`"),
            _ => format!("`{name}` is not a `{block}` item"),
        };
        self.err_help(
            kind,
            msg,
            t.span,
            "not allowed here",
            format!("`{block}` accepts: {allowed}"),
        )
    }

    fn camera(&mut self, cam: &mut RawCamera) -> PResult<()> {
        self.expect(Tok::LBrace, "`{` after `camera`")?;
        while let Some(t) = self.block_item("camera")? {
            match Self::ident_of(&t) {
                "perspective" => {}
                "location" => cam.location = Some(self.vector("a location vector")?),
                "look_at" => cam.look_at = Some(self.vector("a look_at vector")?),
                "angle" => cam.angle = Some(self.float("an angle in degrees")?),
                "right" => cam.right = Some(self.vector("a right vector")?),
                "up" => cam.up = Some(self.vector("an up vector")?),
                "sky" => cam.sky = Some(self.vector("a sky vector")?),
                "direction" => cam.direction = Some(self.vector("a direction vector")?),
                other => {
                    return self.item_error(
                        &t,
                        other,
                        "camera",
                        "perspective, location, look_at, angle, right, up, sky, direction",
                    )
                }
            }
        }
        Ok(())
    }

    fn light_source(&mut self) -> PResult<Light> {
        self.expect(Tok::LBrace, "`{` after `light_source`")?;
        let position = self.vector("the light's position vector")?;
        self.eat(&Tok::Comma);
        if self.peek().kind == Tok::RBrace {
            let t = self.peek().clone();
            return self.err(
                ErrorKind::Syntax,
                "`light_source` needs a color after its position",
                t.span,
                "expected a color here",
            );
        }
        let color = self.color("the light's color")?;
        if let Some(t) = self.block_item("light_source")? {
            let name = Self::ident_of(&t).to_string();
            return self.item_error(&t, &name, "light_source", "a position and a color only");
        }
        Ok(Light {
            position: position.v,
            color: color.v,
        })
    }

    fn object(&mut self, sphere: bool) -> PResult<RawObject> {
        let kw = if sphere { "sphere" } else { "plane" };
        self.expect(Tok::LBrace, &format!("`{{` after `{kw}`"))?;
        let shape = if sphere {
            let center = self.vector("the sphere's center vector")?;
            self.eat(&Tok::Comma);
            let radius = self.float("the sphere's radius after its center")?;
            RawShape::Sphere { center, radius }
        } else {
            let normal = self.vector("the plane's normal vector")?;
            self.eat(&Tok::Comma);
            let distance = self.float("the plane's distance after its normal")?;
            RawShape::Plane { normal, distance }
        };
        let mut obj = RawObject {
            shape,
            pigment: None,
            finish: RawFinish::default(),
        };
        while let Some(t) = self.block_item(kw)? {
            match Self::ident_of(&t) {
                "pigment" => {
                    self.expect(Tok::LBrace, "`{` after `pigment`")?;
                    obj.pigment = Some(self.color("a pigment color")?);
                    if let Some(t) = self.block_item("pigment")? {
                        let name = Self::ident_of(&t).to_string();
                        return self.item_error(
                            &t,
                            &name,
                            "pigment",
                            "one color (`color rgb <r, g, b>`)",
                        );
                    }
                }
                "finish" => self.finish(&mut obj.finish)?,
                other => return self.item_error(&t, other, kw, "pigment, finish"),
            }
        }
        Ok(obj)
    }

    fn finish(&mut self, f: &mut RawFinish) -> PResult<()> {
        self.expect(Tok::LBrace, "`{` after `finish`")?;
        while let Some(t) = self.block_item("finish")? {
            match Self::ident_of(&t) {
                "ambient" => f.ambient = Some(self.color("an ambient value")?),
                "diffuse" => f.diffuse = Some(self.float("a diffuse value")?),
                "phong" => f.phong = Some(self.float("a phong value")?),
                "phong_size" => f.phong_size = Some(self.float("a phong_size value")?),
                other => {
                    return self.item_error(
                        &t,
                        other,
                        "finish",
                        "ambient, diffuse, phong, phong_size",
                    )
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::{parse_str, ErrorKind};
    use glam::DVec3;
    use modules::geom::Shape;

    fn kind_of(src: &str) -> (ErrorKind, String) {
        let e = parse_str("t.pov", src).unwrap_err();
        (e.kind().unwrap(), e.to_string())
    }

    #[test]
    fn vector_arithmetic_and_declares() {
        let s = parse_str(
            "t.pov",
            "#declare V = <1,2,3>*2; #declare K = -x + V/2; #declare R = (1+2)*0.5;\n\
             sphere { K, R } plane { -y*3, -1 }",
        )
        .unwrap();
        assert_eq!(
            s.objects[0].shape,
            Shape::Sphere {
                center: DVec3::new(0.0, 2.0, 3.0),
                radius: 1.5
            }
        );
        assert_eq!(
            s.objects[1].shape,
            Shape::Plane {
                normal: DVec3::new(0.0, -1.0, 0.0),
                distance: -1.0
            }
        );
    }

    #[test]
    fn colors() {
        let s = parse_str(
            "t.pov",
            "#declare C = color rgb <1, 0.5, 0>; background { C*0.5 }\n\
             sphere { 0, 1 pigment { rgb 0.25 } finish { ambient 0.2 diffuse 0.7 phong 1 phong_size 20 } }",
        )
        .unwrap();
        assert_eq!(s.background, DVec3::new(0.5, 0.25, 0.0));
        assert_eq!(s.objects[0].pigment, DVec3::splat(0.25));
        assert_eq!(s.objects[0].finish.ambient, DVec3::splat(0.2));
        assert_eq!(s.objects[0].finish.phong_size, 20.0);
    }

    #[test]
    fn default_camera_angle_and_look_at() {
        let s = parse_str(
            "t.pov",
            "camera { location <0,0,-5> look_at <0,0,0> angle 90 }",
        )
        .unwrap();
        // direction length = |right| / tan(45°) / 2 = 1.33 / 2
        assert!((s.camera.direction - DVec3::new(0.0, 0.0, 0.665)).length() < 1e-12);
        assert!((s.camera.right - DVec3::new(1.33, 0.0, 0.0)).length() < 1e-12);
        assert!((s.camera.up - DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn errors_are_named_and_located() {
        let (k, m) = kind_of("sphere { <0,0,0>, 1 }\n  box { 0, 1 }");
        assert_eq!(k, ErrorKind::Unsupported);
        assert!(
            m.starts_with("t.pov:2:3: unsupported construct `box`"),
            "{m}"
        );
        assert_eq!(kind_of("sphere { <0,0,0>, 0 }").0, ErrorKind::InvalidValue);
        assert_eq!(kind_of("sphere { <0,0,0>, -1 }").0, ErrorKind::InvalidValue);
        assert_eq!(kind_of("plane { <0,0,0>, 1 }").0, ErrorKind::InvalidValue);
        assert_eq!(
            kind_of("camera { location 1 look_at 1 }").0,
            ErrorKind::InvalidValue
        );
        assert_eq!(
            kind_of("sphere { <1e308,0,0>*10, 1 }").0,
            ErrorKind::NonFinite
        );
        assert_eq!(kind_of("sphere { <1,0,0>/0, 1 }").0, ErrorKind::NonFinite);
        assert_eq!(kind_of("sphere { <1,0>, 1 }").0, ErrorKind::Syntax);
        assert_eq!(kind_of("sphere { foo, 1 }").0, ErrorKind::UnknownIdentifier);
        assert_eq!(kind_of("#include \"colors.inc\"").0, ErrorKind::Unsupported);
        assert_eq!(kind_of("#version 3.6;").0, ErrorKind::InvalidValue);
        assert_eq!(
            kind_of("sphere { 0, 1 texture { } }").0,
            ErrorKind::Unsupported
        );
        assert_eq!(
            kind_of("sphere { 0, 1 translate x }").0,
            ErrorKind::Unsupported
        );
        assert_eq!(
            kind_of("#declare C = rgb 1; sphere { C, 1 }").0,
            ErrorKind::Type
        );
        assert_eq!(kind_of("sphere { 0, 1 ").0, ErrorKind::Syntax);
        assert_eq!(kind_of("light_source { <0,0,0> }").0, ErrorKind::Syntax);
        assert_eq!(kind_of("camera {} camera {}").0, ErrorKind::InvalidValue);
        assert_eq!(kind_of(&"(".repeat(200)).0, ErrorKind::Syntax);
        assert_eq!(
            kind_of("sphere { 0, 1 pigment { color rgbf <1,1,1,1> } }").0,
            ErrorKind::Unsupported
        );
    }

    #[test]
    fn error_columns_count_characters() {
        let e = parse_str("t.pov", "// é\n  sphere { <0,0,0>, -2 }").unwrap_err();
        assert_eq!(e.line_column(), Some((2, 21)));
    }
}
