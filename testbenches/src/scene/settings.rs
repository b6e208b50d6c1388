//! The camera, light sources and the scene-wide settings (`global_settings`, `background`,
//! `sky_sphere`, `fog`).

use glam::DVec3;

use super::description::{AreaLight, Camera, Fog, Light, LightKind, Projection};
use super::error::{ErrorKind, Span};
use super::lexer::Tok;
use super::parser::{PResult, Parser};
use super::value::Value;
use crate::geometry::Transform;

/// POV-Ray's `EPSILON` (frame.h), used for its degenerate-camera tests.
const POV_EPSILON: f64 = 1.0e-5;

/// The scene-wide settings a statement may change.
#[derive(Clone, Debug)]
pub(super) struct Globals {
    pub assumed_gamma: Option<f64>,
    pub ambient_light: DVec3,
    pub max_trace_level: u32,
    pub adc_bailout: f64,
    pub background: DVec3,
    pub sky_sphere: Vec<super::description::PigmentDef>,
    pub fog: Option<Fog>,
}

impl Default for Globals {
    fn default() -> Self {
        Globals {
            assumed_gamma: None,
            ambient_light: DVec3::ONE,
            max_trace_level: 5,
            adc_bailout: 1.0 / 255.0,
            background: DVec3::ZERO,
            sky_sphere: Vec::new(),
            fog: None,
        }
    }
}

impl Parser {
    /// `camera { ... }` (the keyword taken). POV-Ray 3.7's setup (parser.cpp, Parse_Camera,
    /// language version >= 3.5): right, direction, angle, up, sky, location, look_at, in that
    /// order whatever the source order; then the camera's transforms in source order.
    pub(super) fn camera(&mut self, span: Span) -> PResult<Camera> {
        self.expect(Tok::LBrace, "`{` after `camera`")?;
        let d = Camera::default();
        let mut base = d;
        let mut location = None;
        let mut look_at: Option<(DVec3, Span)> = None;
        let mut angle: Option<(f64, Span)> = None;
        let mut right = None;
        let mut up = None;
        let mut sky: Option<(DVec3, Span)> = None;
        let mut direction = None;
        let mut transforms: Vec<Transform> = Vec::new();
        let mut projection = Projection::Perspective;
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::RBrace => break,
                Tok::Ident(w) => w.clone(),
                _ => return self.unexpected(&t, "a camera item or `}`"),
            };
            if let Some(Value::Camera(c)) = self.lookup(&w) {
                base = **c;
                continue;
            }
            if let Some(tr) = self.transform_item(&w, t.span)? {
                transforms.push(tr);
                continue;
            }
            let zero_check = |p: &mut Parser, name: &str| -> PResult<(DVec3, Span)> {
                let (v, s) = p.vector_sp()?;
                if v.length() < POV_EPSILON {
                    return p.err(
                        ErrorKind::InvalidValue,
                        format!("camera `{name}` must not be a zero vector"),
                        s,
                        "zero vector",
                    );
                }
                Ok((v, s))
            };
            match &*w {
                "perspective" => projection = Projection::Perspective,
                "orthographic" => projection = Projection::Orthographic,
                "fisheye" | "ultra_wide_angle" | "omnimax" | "panoramic" | "cylinder"
                | "spherical" | "mesh_camera" => {
                    return self.unsupported(t.span, &w, "a perspective or orthographic camera")
                }
                "location" => location = Some(self.vector()?),
                "look_at" => look_at = Some(self.vector_sp()?),
                "angle" => {
                    let (a, s) = self.float_sp()?;
                    if !(a > 0.0 && a < 180.0) {
                        return self.err(
                            ErrorKind::InvalidValue,
                            "camera angle must be > 0 and < 180 degrees",
                            s,
                            "out of range",
                        );
                    }
                    angle = Some((a, s));
                    // `angle H, V` is not read: POV-Ray takes the second for spherical cameras.
                }
                "right" => right = Some(zero_check(self, "right")?.0),
                "up" => up = Some(zero_check(self, "up")?.0),
                "sky" => sky = Some(zero_check(self, "sky")?),
                "direction" => direction = Some(zero_check(self, "direction")?.0),
                "aperture" | "blur_samples" | "focal_point" | "confidence" | "variance" => {
                    if &*w == "focal_point" {
                        self.vector()?;
                    } else {
                        self.float()?;
                    }
                    self.stand_in(t.span, &w, "a pinhole camera (no focal blur)")?;
                }
                "normal" => {
                    self.normal_block(t.span)?;
                    self.stand_in(t.span, "camera normal", "an unperturbed camera")?;
                }
                _ => return self.unexpected(&t, "a camera item or `}`"),
            }
        }
        let location = location.unwrap_or(base.location);
        let mut direction = direction.unwrap_or(base.direction);
        let (had_right, had_up) = (right.is_some(), up.is_some());
        let mut right = right.unwrap_or(base.right);
        let mut up = up.unwrap_or(base.up);
        let sky_v = sky.map_or(DVec3::Y, |s| s.0);
        if let Some((a, _)) = angle {
            direction =
                direction.normalize() * (right.length() / (a.to_radians() / 2.0).tan() / 2.0);
        }
        if let Some((look, lspan)) = look_at {
            let direction_length = direction.length();
            let up_length = up.length();
            let right_length = right.length();
            let handedness = up.cross(direction).dot(right);
            let dir = look - location;
            if dir.length_squared() < POV_EPSILON {
                return self.err(
                    ErrorKind::InvalidValue,
                    "camera location and look_at must be different",
                    lspan,
                    "same point as location",
                );
            }
            let dir = dir.normalize();
            let mut new_right = sky_v.cross(dir);
            if new_right.abs().max_element() < POV_EPSILON {
                // POV-Ray warns and keeps the given right vector.
                eprintln!(
                    "{}: warning: camera location to look_at direction and sky direction should differ; using the right vector",
                    self.sources.place(sky.map_or(lspan, |s| s.1))
                );
                new_right = right;
            }
            let r = new_right.normalize();
            up = dir.cross(r) * up_length;
            direction = dir * direction_length;
            right = if handedness > 0.0 {
                r * right_length
            } else {
                -r * right_length
            };
        }
        if projection == Projection::Orthographic && ((!had_up && !had_right) || angle.is_some()) {
            // The image plane sized to cover what the perspective camera would at look_at.
            let k1 = look_at.map_or(0.0, |(l, _)| (l - location).length());
            let k2 = direction.length();
            if k1 > POV_EPSILON && k2 > POV_EPSILON {
                right *= k1 / k2;
                up *= k1 / k2;
            }
        }
        let mut cam = Camera {
            location,
            direction,
            right,
            up,
            projection,
        };
        for tr in &transforms {
            cam.location = tr.transform_point(cam.location);
            cam.direction = tr.transform_direction(cam.direction);
            cam.right = tr.transform_direction(cam.right);
            cam.up = tr.transform_direction(cam.up);
        }
        if cam.right.cross(cam.up).length() <= 1.0e-10 || cam.direction.length() <= 1.0e-10 {
            return self.err(
                ErrorKind::InvalidValue,
                "camera right and up must not be parallel",
                span,
                "degenerate camera",
            );
        }
        Ok(cam)
    }

    /// `light_source { <position>, COLOR ... }` (the keyword taken).
    pub(super) fn light_source(&mut self, span: Span) -> PResult<Light> {
        self.expect(Tok::LBrace, "`{` after `light_source`")?;
        let t = self.peek()?;
        let mut l = if let Tok::Ident(w) = &t.kind {
            if let Some(Value::Light(l)) = self.lookup(w) {
                let l = **l;
                self.next()?;
                l
            } else {
                self.light_head()?
            }
        } else {
            self.light_head()?
        };
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::RBrace => break,
                Tok::Ident(w) => w.clone(),
                _ => return self.unexpected(&t, "a light_source item or `}`"),
            };
            if let Some(tr) = self.transform_item(&w, t.span)? {
                super::object::transform_light(&mut l, &tr);
                continue;
            }
            match &*w {
                "color" | "colour" | "rgb" => {
                    self.unget(t);
                    l.color = self.rgb()?;
                }
                "spotlight" => {
                    l.kind = LightKind::Spot {
                        point_at: DVec3::Z,
                        radius: 30.0,
                        falloff: 45.0,
                        tightness: 0.0,
                    }
                }
                "cylinder" => {
                    l.kind = LightKind::Cylinder {
                        point_at: DVec3::Z,
                        radius: 0.75,
                        falloff: 1.0,
                        tightness: 0.0,
                    }
                }
                "point_at" => {
                    let p = self.vector()?;
                    match &mut l.kind {
                        LightKind::Spot { point_at, .. } | LightKind::Cylinder { point_at, .. } => {
                            *point_at = p
                        }
                        LightKind::Point => {}
                    }
                    if l.parallel.is_some() {
                        l.parallel = Some(p);
                    }
                }
                "radius" | "falloff" | "tightness" => {
                    let v = self.float()?;
                    match &mut l.kind {
                        LightKind::Spot {
                            radius,
                            falloff,
                            tightness,
                            ..
                        }
                        | LightKind::Cylinder {
                            radius,
                            falloff,
                            tightness,
                            ..
                        } => match &*w {
                            "radius" => *radius = v,
                            "falloff" => *falloff = v,
                            _ => *tightness = v,
                        },
                        LightKind::Point => {}
                    }
                }
                "parallel" => {
                    let at = match l.kind {
                        LightKind::Spot { point_at, .. } | LightKind::Cylinder { point_at, .. } => {
                            point_at
                        }
                        LightKind::Point => DVec3::ZERO,
                    };
                    l.parallel = Some(at);
                }
                "area_light" => {
                    let axis1 = self.vector()?;
                    self.eat(&Tok::Comma)?;
                    let axis2 = self.vector()?;
                    self.eat(&Tok::Comma)?;
                    let (s1, s1s) = self.float_sp()?;
                    self.eat(&Tok::Comma)?;
                    let s2 = self.float()?;
                    if !(1.0..=1024.0).contains(&s1) || !(1.0..=1024.0).contains(&s2) {
                        return self.err(
                            ErrorKind::InvalidValue,
                            "area_light sizes must be 1 to 1024",
                            s1s,
                            "out of range",
                        );
                    }
                    l.area = Some(AreaLight {
                        axis1,
                        axis2,
                        size1: s1 as u32,
                        size2: s2 as u32,
                        circular: false,
                        orient: false,
                    });
                }
                "adaptive" | "jitter" | "area_illumination" => {
                    if &*w == "adaptive" {
                        self.float()?;
                    } else {
                        self.opt_bool()?;
                    }
                    // Adaptive subdivision only speeds POV-Ray's sampling up; every sample is
                    // traced here. Jitter is random: the grid is sampled at its centres.
                    if &*w == "jitter" {
                        self.stand_in(t.span, "jitter", "the regular grid of samples")?;
                    }
                }
                "circular" => {
                    if let Some(a) = &mut l.area {
                        a.circular = true;
                    }
                }
                "orient" => {
                    if let Some(a) = &mut l.area {
                        a.orient = true;
                    }
                }
                "shadowless" => l.shadowless = true,
                "fade_distance" => l.fade_distance = self.float()?,
                "fade_power" => l.fade_power = self.float()?,
                "media_interaction" | "media_attenuation" => {
                    self.opt_bool()?;
                }
                "looks_like" | "projected_through" => {
                    self.skip_block(&w)?;
                    self.stand_in(t.span, &w, "an invisible light")?;
                }
                "photons" => {
                    self.skip_block(&w)?;
                    self.stand_in(t.span, "photons", "nothing (no photon map)")?;
                }
                _ => return self.unexpected(&t, "a light_source item or `}`"),
            }
        }
        let _ = span;
        Ok(l)
    }

    fn light_head(&mut self) -> PResult<Light> {
        let position = self.vector()?;
        self.eat(&Tok::Comma)?;
        let color = self.rgb()?;
        Ok(Light::point(position, color))
    }

    /// `global_settings { ... }` (the keyword taken).
    pub(super) fn global_settings(&mut self, g: &mut Globals) -> PResult<()> {
        self.expect(Tok::LBrace, "`{` after `global_settings`")?;
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::RBrace => return Ok(()),
                Tok::Ident(w) => w.clone(),
                _ => return self.unexpected(&t, "a global setting or `}`"),
            };
            match &*w {
                "assumed_gamma" => {
                    let (v, s) = self.float_sp()?;
                    if v <= 0.0 {
                        return self.err(
                            ErrorKind::InvalidValue,
                            "assumed_gamma must be > 0",
                            s,
                            "not positive",
                        );
                    }
                    g.assumed_gamma = Some(v);
                    self.assumed_gamma = Some(v);
                }
                "ambient_light" => g.ambient_light = self.rgb()?,
                "max_trace_level" => g.max_trace_level = self.float()?.clamp(1.0, 256.0) as u32,
                "adc_bailout" => g.adc_bailout = self.float()?,
                "number_of_waves" | "noise_generator" | "max_intersections" | "hf_gray_16"
                | "irid_wavelength" | "charset" | "string_encoding" => match &*w {
                    "irid_wavelength" => {
                        self.rgb()?;
                    }
                    "charset" => {
                        self.next()?;
                    }
                    "string_encoding" => {
                        self.string_expr()?;
                    }
                    "hf_gray_16" => {
                        self.opt_bool()?;
                    }
                    _ => {
                        self.float()?;
                    }
                },
                "radiosity" | "photons" | "subsurface" | "mm_per_unit" => {
                    if &*w == "mm_per_unit" {
                        self.float()?;
                    } else {
                        self.skip_block(&w)?;
                    }
                    self.stand_in(
                        t.span,
                        &w,
                        "nothing (ambient light only, no global illumination)",
                    )?;
                }
                _ => return self.unexpected(&t, "a global setting or `}`"),
            }
        }
    }

    /// `fog { ... }` (the keyword taken): constant fog only.
    pub(super) fn fog(&mut self, span: Span) -> PResult<Fog> {
        self.expect(Tok::LBrace, "`{` after `fog`")?;
        let mut f = Fog {
            distance: 0.0,
            color: [0.0; 5],
        };
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::RBrace => break,
                Tok::Ident(w) => w.clone(),
                _ => return self.unexpected(&t, "a fog item or `}`"),
            };
            match &*w {
                "distance" => f.distance = self.float()?,
                _ if !super::keywords::is_keyword(&w)
                    || matches!(&*w, "red" | "green" | "blue" | "filter" | "transmit") =>
                {
                    self.unget(t);
                    f.color = self.color5()?;
                }
                "color" | "colour" | "rgb" | "rgbf" | "rgbt" | "rgbft" => {
                    self.unget(t);
                    f.color = self.color5()?;
                }
                "fog_type" => {
                    let (v, s) = self.float_sp()?;
                    if v != 1.0 {
                        return self.unsupported(s, "fog_type 2 (ground fog)", "constant fog");
                    }
                }
                "turbulence" | "omega" | "lambda" | "octaves" | "turb_depth" => {
                    if &*w == "turbulence" {
                        self.vector()?;
                    } else {
                        self.float()?;
                    }
                    self.stand_in(t.span, "fog turbulence", "constant fog")?;
                }
                _ => return self.unexpected(&t, "a fog item or `}`"),
            }
        }
        if f.distance <= 0.0 {
            return self.err(
                ErrorKind::InvalidValue,
                "fog distance must be > 0",
                span,
                "no distance",
            );
        }
        Ok(f)
    }

    /// `sky_sphere { pigment {...} ... }` (the keyword taken).
    pub(super) fn sky_sphere(&mut self) -> PResult<Vec<super::description::PigmentDef>> {
        self.expect(Tok::LBrace, "`{` after `sky_sphere`")?;
        let mut out = Vec::new();
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::RBrace => return Ok(out),
                Tok::Ident(w) => w.clone(),
                _ => return self.unexpected(&t, "pigment or `}` in `sky_sphere`"),
            };
            if let Some(tr) = self.transform_item(&w, t.span)? {
                for p in &mut out {
                    super::material::transform_pigment(p, &tr);
                }
                continue;
            }
            if let Some(Value::SkySphere(sky)) = self.lookup(&w) {
                out = (**sky).clone();
                continue;
            }
            match &*w {
                "pigment" => out.push(self.pigment_block(t.span)?),
                "emission" => {
                    self.rgb()?;
                }
                _ => return self.unexpected(&t, "pigment or `}` in `sky_sphere`"),
            }
        }
    }
}
