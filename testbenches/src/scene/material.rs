//! Surfaces as parsed: `texture` (plain, layered, `texture_map`, list patterns), `pigment`
//! (colours, patterns with `color_map`, `pigment_map`, list patterns), `normal`, `finish`,
//! `interior`, `material`, the maps, and the pattern modifiers (turbulence, waves,
//! transforms).

use glam::DVec3;

use super::description::{Finish, Interior, NormalDef, PatternDef, PigmentDef, TextureDef};
use super::error::{ErrorKind, Span};
use super::lexer::Tok;
use super::parser::{PResult, Parser};
use super::value::Value;
use crate::geometry::Transform;
use crate::pattern::{ColorMap, NoiseGenerator, Pattern, Warps, WaveModifiers, WaveType};

/// What a pattern's values select.
enum Selects {
    Pigment,
    Normal,
    Texture,
}

/// A pattern statement's pieces before they are assembled.
struct PatternParts {
    pattern: Pattern,
    transform: Transform,
    warps: Warps,
    wave: WaveModifiers,
}

impl Parser {
    /// A texture from the `#default` settings.
    pub(super) fn default_texture(&self) -> TextureDef {
        TextureDef::Plain {
            pigment: self.defaults.pigment.clone(),
            normal: self.defaults.normal.clone(),
            finish: self.defaults.finish,
        }
    }

    /// `texture { ... }` whose keyword was taken.
    pub(super) fn texture_block(&mut self, span: Span) -> PResult<TextureDef> {
        let open = self.expect(Tok::LBrace, "`{` after `texture`")?;
        self.enter(open.span)?;
        let t = self.texture_body(span)?;
        self.expect(Tok::RBrace, "`}` to close `texture`")?;
        self.leave();
        Ok(t)
    }

    /// The inside of `texture { }` (also a `texture_map` entry).
    fn texture_body(&mut self, span: Span) -> PResult<TextureDef> {
        let mut tex = self.default_texture();
        let first = self.peek()?;
        if let Tok::Ident(w) = &first.kind {
            if let Some(Value::Texture(t)) = self.lookup(w) {
                tex = (**t).clone();
                let w = w.clone();
                self.next()?;
                self.used(&w)?;
            } else if let Some(pattern) = self.pattern_start(w)? {
                self.next()?;
                return self
                    .patterned(pattern, first.span, Selects::Texture)
                    .map(|p| match p {
                        Patterned::Texture(t) => t,
                        _ => unreachable!("texture patterns yield textures"),
                    });
            } else if matches!(&**w, "material_map" | "tiles" | "image_pattern") {
                return self.unsupported(first.span, w, "a texture rtaccel implements");
            }
        }
        loop {
            let Some((w, t)) = self.next_word()? else {
                return Ok(tex);
            };
            if let Some(tr) = self.transform_item(&w, t.span)? {
                transform_texture(&mut tex, &tr);
                continue;
            }
            let TextureDef::Plain {
                pigment,
                normal,
                finish,
            } = &mut tex
            else {
                self.unget(t);
                return Ok(tex);
            };
            match &*w {
                "pigment" => *pigment = self.pigment_block_from(t.span, Some(pigment.clone()))?,
                "normal" => *normal = Some(self.normal_block_from(t.span, normal.clone())?),
                "finish" => *finish = self.finish_block(*finish)?,
                "uv_mapping" => {
                    return self.unsupported(t.span, &w, "a texture modifier rtaccel implements")
                }
                _ => {
                    self.unget(t);
                    let _ = span;
                    return Ok(tex);
                }
            }
        }
    }

    /// `pigment { ... }` whose keyword was taken.
    pub(super) fn pigment_block(&mut self, span: Span) -> PResult<PigmentDef> {
        self.pigment_block_from(span, None)
    }

    /// `pigment { ... }` starting from `base` when the block only modifies it.
    pub(super) fn pigment_block_from(
        &mut self,
        span: Span,
        base: Option<PigmentDef>,
    ) -> PResult<PigmentDef> {
        let open = self.expect(Tok::LBrace, "`{` after `pigment`")?;
        self.enter(open.span)?;
        let p = self.pigment_body(span, base)?;
        self.expect(Tok::RBrace, "`}` to close `pigment`")?;
        self.leave();
        Ok(p)
    }

    fn pigment_body(&mut self, span: Span, base: Option<PigmentDef>) -> PResult<PigmentDef> {
        let _ = base;
        let first = self.peek()?;
        let mut pig = PigmentDef::default();
        match &first.kind {
            Tok::RBrace => return Ok(pig),
            Tok::Ident(w) => {
                let w = w.clone();
                if let Some(Value::Pigment(p)) = self.lookup(&w) {
                    pig = (**p).clone();
                    self.next()?;
                    self.used(&w)?;
                } else if let Some(pattern) = self.pattern_start(&w)? {
                    self.next()?;
                    return self.patterned(pattern, first.span, Selects::Pigment).map(
                        |p| match p {
                            Patterned::Pigment(p) => p,
                            _ => unreachable!("pigment patterns yield pigments"),
                        },
                    );
                } else if matches!(
                    &*w,
                    "image_map"
                        | "function"
                        | "image_pattern"
                        | "density_file"
                        | "pigment_pattern"
                        | "object"
                        | "slope"
                        | "aoi"
                        | "average"
                        | "julia"
                        | "mandel"
                        | "magnet"
                        | "facets"
                        | "tiling"
                        | "pavement"
                        | "cubic"
                        | "density"
                ) {
                    self.next()?;
                    if self.peek()?.kind == Tok::LBrace {
                        self.skip_block(&w)?;
                    }
                    self.stand_in(first.span, &w, "the pattern's mid colour (grey)")?;
                    pig = PigmentDef::Solid([0.5, 0.5, 0.5, 0.0, 0.0]);
                    self.pattern_modifiers_skip()?;
                    return Ok(pig);
                } else if !matches!(
                    &*w,
                    "translate"
                        | "rotate"
                        | "scale"
                        | "matrix"
                        | "transform"
                        | "quick_color"
                        | "quick_colour"
                ) {
                    let c = self.color5()?;
                    pig = PigmentDef::Solid(c);
                }
            }
            _ => {
                let c = self.color5()?;
                pig = PigmentDef::Solid(c);
            }
        }
        // Modifiers of a solid or declared pigment.
        loop {
            let Some((w, t)) = self.next_word()? else {
                return Ok(pig);
            };
            if let Some(tr) = self.transform_item(&w, t.span)? {
                transform_pigment(&mut pig, &tr);
                continue;
            }
            match &*w {
                "quick_color" | "quick_colour" => {
                    self.color5()?;
                }
                "color_map" | "colour_map" => {
                    // A declared patterned pigment with a new colour map.
                    let map = self.color_map_block()?;
                    pig = match pig {
                        PigmentDef::Map(pd, _)
                        | PigmentDef::List(pd, _)
                        | PigmentDef::PigmentMap(pd, _) => PigmentDef::Map(pd, map),
                        PigmentDef::Solid(_) => {
                            return self.unsupported(
                                t.span,
                                "color_map",
                                "a pattern before its color_map",
                            )
                        }
                    };
                }
                _ => {
                    // Pattern modifiers on a declared patterned pigment.
                    if let PigmentDef::Map(pd, _)
                    | PigmentDef::List(pd, _)
                    | PigmentDef::PigmentMap(pd, _) = &mut pig
                    {
                        let mut parts = PatternParts {
                            pattern: pd.pattern,
                            transform: pd.transform,
                            warps: pd.warps,
                            wave: pd.wave,
                        };
                        if self.pattern_modifier(&w, t.span, &mut parts)? {
                            pd.warps = parts.warps;
                            pd.wave = parts.wave;
                            pd.pattern = parts.pattern;
                            continue;
                        }
                    }
                    self.unget(t);
                    let _ = span;
                    return Ok(pig);
                }
            }
        }
    }

    fn pattern_modifiers_skip(&mut self) -> PResult<()> {
        loop {
            let Some((w, t)) = self.next_word()? else {
                return Ok(());
            };
            if self.transform_item(&w, t.span)?.is_some() {
                continue;
            }
            let mut parts = PatternParts {
                pattern: Pattern::Bozo,
                transform: Transform::identity(),
                warps: Warps::default(),
                wave: WaveModifiers::default(),
            };
            if !self.pattern_modifier(&w, t.span, &mut parts)? {
                if matches!(&*w, "color_map" | "colour_map" | "pigment_map") {
                    self.skip_block(&w)?;
                    continue;
                }
                self.unget(t);
                return Ok(());
            }
        }
    }

    /// The pattern a keyword names (its parameters read), or `None` (nothing taken).
    fn pattern_start(&mut self, w: &str) -> PResult<Option<Pattern>> {
        Ok(Some(match w {
            "agate" => Pattern::agate(),
            "bozo" => Pattern::Bozo,
            "boxed" => Pattern::Boxed,
            "brick" => Pattern::brick(),
            "bumps" => Pattern::Bumps,
            "cells" => Pattern::Cells,
            "checker" => Pattern::Checker,
            "crackle" => Pattern::crackle(),
            "cylindrical" => Pattern::Cylindrical,
            "dents" => Pattern::Dents,
            "gradient" => Pattern::Gradient(DVec3::Y),
            "granite" => Pattern::Granite,
            "hexagon" => Pattern::Hexagon,
            "leopard" => Pattern::Leopard,
            "marble" => Pattern::Marble,
            "onion" => Pattern::Onion,
            "planar" => Pattern::Planar,
            "quilted" => Pattern::quilted(),
            "radial" => Pattern::Radial,
            "ripples" => Pattern::Ripples,
            "spherical" => Pattern::Spherical,
            "spiral1" => Pattern::Spiral1(1),
            "spiral2" => Pattern::Spiral2(1),
            "spotted" => Pattern::Spotted,
            "waves" => Pattern::Waves,
            "wood" => Pattern::Wood,
            "wrinkles" => Pattern::Wrinkles,
            _ => return Ok(None),
        }))
    }

    /// A pattern whose keyword was taken, its parameters, maps and modifiers; yields a pigment,
    /// a normal or a texture.
    fn patterned(
        &mut self,
        mut pattern: Pattern,
        span: Span,
        selects: Selects,
    ) -> PResult<Patterned> {
        // Parameters right after the keyword.
        match &mut pattern {
            Pattern::Gradient(v) => {
                let (g, gs) = self.vector_sp()?;
                if g.length() == 0.0 {
                    return self.err(
                        ErrorKind::InvalidValue,
                        "gradient vector must not be zero",
                        gs,
                        "zero vector",
                    );
                }
                *v = g;
            }
            Pattern::Spiral1(n) | Pattern::Spiral2(n) => *n = self.float()? as i32,
            _ => {}
        }
        // `spiral1 5, 1.6` in a normal: the arms, then the amount.
        let mut amount: Option<f64> = None;
        if matches!(selects, Selects::Normal)
            && matches!(pattern, Pattern::Spiral1(_) | Pattern::Spiral2(_))
            && self.eat(&Tok::Comma)?
        {
            amount = Some(self.float()?);
        }
        let block = pattern.is_block();
        let mut parts = PatternParts {
            pattern,
            transform: Transform::identity(),
            warps: Warps::default(),
            wave: pattern.default_waves(),
        };
        // Block patterns: the list right after (colours, pigments, normals or textures).
        let mut list_pig: Vec<PigmentDef> = Vec::new();
        let mut list_tex: Vec<TextureDef> = Vec::new();
        let mut color_map: Option<ColorMap> = None;
        let mut pigment_map: Option<Vec<(f64, PigmentDef)>> = None;
        let mut texture_map: Option<Vec<(f64, TextureDef)>> = None;
        if block {
            let n = parts.pattern.block_count();
            for i in 0..n {
                if i > 0 {
                    self.eat(&Tok::Comma)?;
                }
                let t = self.peek()?;
                let word = match &t.kind {
                    Tok::Ident(w) => Some(w.clone()),
                    _ => None,
                };
                match (&selects, word.as_deref()) {
                    (_, Some("texture")) => {
                        self.next()?;
                        list_tex.push(self.texture_block(t.span)?);
                    }
                    (_, Some("pigment")) => {
                        self.next()?;
                        list_pig.push(self.pigment_block(t.span)?);
                    }
                    (Selects::Normal, _) => break,
                    (_, Some(w)) if matches!(self.lookup(w), Some(Value::Texture(_))) => {
                        self.next()?;
                        if let Some(Value::Texture(tx)) = self.lookup(w) {
                            list_tex.push((**tx).clone());
                        }
                    }
                    (_, Some(w))
                        if !super::keywords::is_keyword(w)
                            || matches!(
                                w,
                                "color"
                                    | "colour"
                                    | "rgb"
                                    | "rgbf"
                                    | "rgbt"
                                    | "rgbft"
                                    | "srgb"
                                    | "red"
                                    | "green"
                                    | "blue"
                            ) =>
                    {
                        list_pig.push(PigmentDef::Solid(self.color5()?));
                    }
                    (_, None)
                        if matches!(
                            t.kind,
                            Tok::LAngle | Tok::Number(_) | Tok::LParen | Tok::Minus
                        ) =>
                    {
                        list_pig.push(PigmentDef::Solid(self.color5()?));
                    }
                    _ => break,
                }
            }
        }
        if matches!(selects, Selects::Normal) && amount.is_none() {
            // `bumps 0.5`: the amount right after the pattern.
            let t = self.peek()?;
            if matches!(t.kind, Tok::Number(_) | Tok::LParen | Tok::Minus)
                || matches!(&t.kind, Tok::Ident(w) if matches!(self.lookup(w), Some(Value::Num(n)) if n.is_float()))
            {
                amount = Some(self.float()?);
            }
        }
        while let Some((w, t)) = self.next_word()? {
            if let Some(tr) = self.transform_item(&w, t.span)? {
                parts.transform = parts.transform.then(&tr);
                for p in &mut list_pig {
                    transform_pigment(p, &tr);
                }
                for x in &mut list_tex {
                    transform_texture(x, &tr);
                }
                if let Some(m) = &mut pigment_map {
                    for (_, p) in m.iter_mut() {
                        transform_pigment(p, &tr);
                    }
                }
                if let Some(m) = &mut texture_map {
                    for (_, x) in m.iter_mut() {
                        transform_texture(x, &tr);
                    }
                }
                continue;
            }
            if self.pattern_modifier(&w, t.span, &mut parts)? {
                continue;
            }
            match &*w {
                "color_map" | "colour_map" => color_map = Some(self.color_map_block()?),
                "pigment_map" => pigment_map = Some(self.map_block(&w, |p, s| p.pigment_entry(s))?),
                "texture_map" => texture_map = Some(self.map_block(&w, |p, s| p.texture_entry(s))?),
                "normal_map" | "slope_map" => {
                    self.skip_block(&w)?;
                    self.stand_in(t.span, &w, "the pattern's own normal")?;
                }
                "bump_size" => amount = Some(self.float()?),
                "quick_color" | "quick_colour" => {
                    self.color5()?;
                }
                "accuracy" => {
                    self.float()?;
                }
                _ => {
                    self.unget(t);
                    break;
                }
            }
        }
        let pd = PatternDef {
            pattern: parts.pattern,
            transform: parts.transform,
            warps: parts.warps,
            wave: parts.wave,
        };
        Ok(match selects {
            Selects::Pigment => Patterned::Pigment(if let Some(m) = pigment_map {
                PigmentDef::PigmentMap(pd, m)
            } else if block && color_map.is_none() {
                let mut l = list_pig;
                let n = pd.pattern.block_count();
                while l.len() < n {
                    // POV-Ray's defaults for missing block colours.
                    let defaults = [
                        [0.0, 0.0, 1.0, 0.0, 0.0],
                        [0.0, 1.0, 0.0, 0.0, 0.0],
                        [1.0, 0.0, 0.0, 0.0, 0.0],
                    ];
                    l.push(PigmentDef::Solid(defaults[l.len() % 3]));
                }
                PigmentDef::List(pd, l)
            } else {
                let map = color_map.unwrap_or_else(|| ColorMap::default_for(&pd.pattern));
                PigmentDef::Map(pd, map)
            }),
            Selects::Normal => Patterned::Normal(NormalDef {
                pattern: pd,
                amount: amount.unwrap_or(0.5),
            }),
            Selects::Texture => Patterned::Texture(if let Some(m) = texture_map {
                TextureDef::Map(pd, m)
            } else if block && !list_tex.is_empty() {
                TextureDef::List(pd, list_tex)
            } else {
                let _ = span;
                return self.err(
                    ErrorKind::Syntax,
                    "a patterned texture needs a texture_map or a texture per block",
                    span,
                    "no textures",
                );
            }),
        })
    }

    /// A pattern modifier (warps, waves, pattern parameters); `false` if `w` is not one.
    fn pattern_modifier(&mut self, w: &str, span: Span, parts: &mut PatternParts) -> PResult<bool> {
        match w {
            "turbulence" => parts.warps.turbulence = Some(self.vector()?),
            "octaves" => parts.warps.octaves = (self.float()? as i32).clamp(1, 10),
            "omega" => parts.warps.omega = self.float()?,
            "lambda" => parts.warps.lambda = self.float()?,
            "noise_generator" => {
                parts.warps.noise_generator = NoiseGenerator::from_number(self.float()? as i32)
            }
            "frequency" => parts.wave.frequency = self.float()?,
            "phase" => parts.wave.phase = self.float()?,
            "ramp_wave" => parts.wave.wave = WaveType::Ramp,
            "sine_wave" => parts.wave.wave = WaveType::Sine,
            "triangle_wave" => parts.wave.wave = WaveType::Triangle,
            "scallop_wave" => parts.wave.wave = WaveType::Scallop,
            "cubic_wave" => parts.wave.wave = WaveType::Cubic,
            "poly_wave" => {
                let e = self.opt_float(1.0)?;
                parts.wave.wave = WaveType::Poly(e);
            }
            "agate_turb" => {
                let v = self.float()?;
                if let Pattern::Agate { turb } = &mut parts.pattern {
                    *turb = v;
                }
            }
            "brick_size" => {
                let v = self.vector()?;
                if let Pattern::Brick { size, .. } = &mut parts.pattern {
                    *size = v;
                }
            }
            "mortar" => {
                let v = self.float()?;
                if let Pattern::Brick { mortar, .. } = &mut parts.pattern {
                    *mortar = v;
                }
            }
            "control0" | "control1" => {
                let v = self.float()?;
                if let Pattern::Quilted { control0, control1 } = &mut parts.pattern {
                    if w == "control0" {
                        *control0 = v;
                    } else {
                        *control1 = v;
                    }
                }
            }
            "form" | "metric" | "offset" | "solid" => {
                if let Pattern::Crackle {
                    form,
                    metric,
                    offset,
                    solid,
                } = &mut parts.pattern
                {
                    match w {
                        "form" => *form = self.vector()?,
                        "metric" => *metric = self.float()?,
                        "offset" => *offset = self.float()?,
                        _ => *solid = true,
                    }
                } else {
                    return Ok(false);
                }
            }
            "warp" => {
                let open = self.expect(Tok::LBrace, "`{` after `warp`")?;
                let t = self.next()?;
                match &t.kind {
                    Tok::Ident(k) if &**k == "turbulence" => {
                        parts.warps.turbulence = Some(self.vector()?);
                        loop {
                            let t = self.next()?;
                            match &t.kind {
                                Tok::Ident(k) if &**k == "octaves" => {
                                    parts.warps.octaves = (self.float()? as i32).clamp(1, 10)
                                }
                                Tok::Ident(k) if &**k == "omega" => {
                                    parts.warps.omega = self.float()?
                                }
                                Tok::Ident(k) if &**k == "lambda" => {
                                    parts.warps.lambda = self.float()?
                                }
                                Tok::RBrace => break,
                                _ => {
                                    return self.unexpected(
                                        &t,
                                        "octaves, omega, lambda or `}` in `warp { turbulence }`",
                                    )
                                }
                            }
                        }
                    }
                    Tok::Ident(k) => {
                        let k = k.clone();
                        self.unget(t);
                        let _ = open;
                        return self.unsupported(
                            span,
                            &format!("warp {{ {k} }}"),
                            "warp { turbulence }",
                        );
                    }
                    _ => return self.unexpected(&t, "a warp type"),
                }
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// `color_map { [v COLOR] ... }` or `color_map { IDENT }` (the keyword taken).
    pub(super) fn color_map_block(&mut self) -> PResult<ColorMap> {
        let open = self.expect(Tok::LBrace, "`{` after `color_map`")?;
        let mut entries = Vec::new();
        loop {
            let t = self.next()?;
            match &t.kind {
                Tok::RBrace => break,
                Tok::Ident(w) => match self.lookup(w) {
                    Some(Value::ColorMap(m)) => entries.extend(m.entries().iter().copied()),
                    _ => return self.unexpected(&t, "`[` of a color_map entry"),
                },
                Tok::LBracket => {
                    let v = self.float()?;
                    self.eat(&Tok::Comma)?;
                    // The old form `[a, b color C1 color C2]`.
                    let p = self.peek()?;
                    if matches!(p.kind, Tok::Number(_)) {
                        let v2 = self.float()?;
                        let c1 = self.color5()?;
                        self.eat(&Tok::Comma)?;
                        let c2 = self.color5()?;
                        entries.push((v, c1));
                        entries.push((v2, c2));
                    } else {
                        let c = self.color5()?;
                        entries.push((v, c));
                    }
                    self.expect(Tok::RBracket, "`]` to close the color_map entry")?;
                }
                _ => return self.unexpected(&t, "`[` of a color_map entry or `}`"),
            }
        }
        if entries.is_empty() {
            return self.err(
                ErrorKind::InvalidValue,
                "a color_map needs at least one entry",
                open.span,
                "empty",
            );
        }
        if entries.len() > 256 {
            return self.err(
                ErrorKind::Limit,
                "a color_map has at most 256 entries (POV-Ray's limit)",
                open.span,
                "too many entries",
            );
        }
        Ok(ColorMap::new(entries))
    }

    /// `KEYWORD { [v ENTRY] ... }` for pigment and texture maps.
    fn map_block<T: Clone>(
        &mut self,
        what: &str,
        mut entry: impl FnMut(&mut Parser, Span) -> PResult<T>,
    ) -> PResult<Vec<(f64, T)>> {
        let open = self.expect(Tok::LBrace, &format!("`{{` after `{what}`"))?;
        let mut out = Vec::new();
        loop {
            let t = self.next()?;
            match &t.kind {
                Tok::RBrace => break,
                Tok::LBracket => {
                    let v = self.float()?;
                    self.eat(&Tok::Comma)?;
                    let e = entry(self, t.span)?;
                    self.expect(Tok::RBracket, &format!("`]` to close the {what} entry"))?;
                    out.push((v, e));
                }
                _ => return self.unexpected(&t, &format!("`[` of a {what} entry or `}}`")),
            }
        }
        if out.is_empty() {
            return self.err(
                ErrorKind::InvalidValue,
                format!("a {what} needs at least one entry"),
                open.span,
                "empty",
            );
        }
        Ok(out)
    }

    fn pigment_entry(&mut self, span: Span) -> PResult<PigmentDef> {
        self.pigment_body(span, None)
    }

    fn texture_entry(&mut self, span: Span) -> PResult<TextureDef> {
        self.texture_body(span)
    }

    /// `normal { ... }` whose keyword was taken.
    pub(super) fn normal_block(&mut self, span: Span) -> PResult<NormalDef> {
        self.normal_block_from(span, None)
    }

    fn normal_block_from(&mut self, span: Span, base: Option<NormalDef>) -> PResult<NormalDef> {
        let open = self.expect(Tok::LBrace, "`{` after `normal`")?;
        self.enter(open.span)?;
        let first = self.next()?;
        let mut n = match &first.kind {
            Tok::Ident(w) => {
                let w = w.clone();
                if let Some(Value::Normal(n)) = self.lookup(&w) {
                    let n = (**n).clone();
                    self.used(&w)?;
                    n
                } else if let Some(pattern) = self.pattern_start(&w)? {
                    match self.patterned(pattern, first.span, Selects::Normal)? {
                        Patterned::Normal(n) => n,
                        _ => unreachable!("normal patterns yield normals"),
                    }
                } else if matches!(
                    &*w,
                    "bump_map"
                        | "function"
                        | "image_pattern"
                        | "facets"
                        | "slope"
                        | "average"
                        | "crackle"
                        | "spiral1"
                        | "spiral2"
                ) {
                    if self.peek()?.kind == Tok::LBrace {
                        self.skip_block(&w)?;
                    }
                    self.stand_in(first.span, &w, "no perturbation")?;
                    self.pattern_modifiers_skip()?;
                    self.float_opt()?;
                    self.pattern_modifiers_skip()?;
                    self.expect(Tok::RBrace, "`}` to close `normal`")?;
                    self.leave();
                    return Ok(NormalDef {
                        pattern: none_pattern(),
                        amount: 0.0,
                    });
                } else if let Some(b) = base.clone() {
                    self.unget(first);
                    b
                } else {
                    return self.unexpected(&first, "a normal pattern");
                }
            }
            _ => {
                let _ = span;
                return self.unexpected(&first, "a normal pattern");
            }
        };
        while let Some((w, t)) = self.next_word()? {
            if let Some(tr) = self.transform_item(&w, t.span)? {
                n.pattern.transform = n.pattern.transform.then(&tr);
                continue;
            }
            let mut parts = PatternParts {
                pattern: n.pattern.pattern,
                transform: n.pattern.transform,
                warps: n.pattern.warps,
                wave: n.pattern.wave,
            };
            if self.pattern_modifier(&w, t.span, &mut parts)? {
                n.pattern.pattern = parts.pattern;
                n.pattern.warps = parts.warps;
                n.pattern.wave = parts.wave;
                continue;
            }
            if &*w == "bump_size" {
                n.amount = self.float()?;
                continue;
            }
            self.unget(t);
            break;
        }
        self.expect(Tok::RBrace, "`}` to close `normal`")?;
        self.leave();
        Ok(n)
    }

    fn float_opt(&mut self) -> PResult<Option<f64>> {
        let t = self.peek()?;
        if matches!(t.kind, Tok::Number(_)) {
            Ok(Some(self.float()?))
        } else {
            Ok(None)
        }
    }

    /// `finish { ... }` (the keyword taken), starting from `base`.
    pub(super) fn finish_block(&mut self, base: Finish) -> PResult<Finish> {
        let open = self.expect(Tok::LBrace, "`{` after `finish`")?;
        self.enter(open.span)?;
        let mut f = base;
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::RBrace => break,
                Tok::Ident(w) => w.clone(),
                _ => return self.unexpected(&t, "a finish item or `}`"),
            };
            if let Some(Value::Finish(d)) = self.lookup(&w) {
                f = **d;
                self.used(&w)?;
                continue;
            }
            match &*w {
                "ambient" => f.ambient = self.rgb()?,
                "emission" => f.emission = self.rgb()?,
                "diffuse" => {
                    self.eat_word("albedo")?;
                    f.diffuse = self.float()?;
                    if self.eat(&Tok::Comma)? {
                        self.float()?;
                        self.stand_in(t.span, "diffuse (back side)", "no back-side diffuse")?;
                    }
                }
                "brilliance" => f.brilliance = self.float()?,
                "phong" => {
                    self.eat_word("albedo")?;
                    f.phong = self.float()?;
                }
                "phong_size" => f.phong_size = self.float()?,
                "specular" => {
                    self.eat_word("albedo")?;
                    f.specular = self.float()?;
                }
                "roughness" => {
                    let (r, rs) = self.float_sp()?;
                    if r <= 0.0 {
                        return self.err(
                            ErrorKind::InvalidValue,
                            "roughness must be > 0",
                            rs,
                            "not positive",
                        );
                    }
                    f.roughness = r;
                }
                "metallic" => f.metallic = self.opt_float(1.0)?,
                "reflection" => {
                    if self.peek()?.kind == Tok::LBrace {
                        self.reflection_block(&mut f)?;
                    } else {
                        let c = self.rgb()?;
                        f.reflection_min = c;
                        f.reflection_max = c;
                        f.reflection_fresnel = false;
                    }
                }
                "reflection_exponent" => f.reflection_exponent = self.float()?,
                "conserve_energy" => f.conserve_energy = self.opt_bool()?,
                "crand" => f.crand = self.float()?,
                "irid" | "subsurface" => {
                    self.skip_block(&w)?;
                    self.stand_in(t.span, &w, "nothing (the finish without it)")?;
                }
                "fresnel" => {
                    f.reflection_fresnel = self.opt_bool()?;
                }
                _ => return self.unexpected(&t, "a finish item or `}`"),
            }
        }
        self.leave();
        Ok(f)
    }

    fn reflection_block(&mut self, f: &mut Finish) -> PResult<()> {
        self.expect(Tok::LBrace, "`{` after `reflection`")?;
        let first = self.rgb()?;
        let p = self.peek()?;
        let (min, max) = if p.kind == Tok::Comma {
            self.next()?;
            (first, self.rgb()?)
        } else if matches!(p.kind, Tok::Number(_) | Tok::LAngle)
            || matches!(&p.kind, Tok::Ident(w) if matches!(&**w, "rgb" | "color" | "colour"))
        {
            (first, self.rgb()?)
        } else {
            (first, first)
        };
        f.reflection_min = min;
        f.reflection_max = max;
        loop {
            let t = self.next()?;
            match &t.kind {
                Tok::RBrace => return Ok(()),
                Tok::Ident(w) => match &**w {
                    "fresnel" => f.reflection_fresnel = self.opt_bool()?,
                    "falloff" => f.reflection_falloff = self.float()?,
                    "exponent" => f.reflection_exponent = self.float()?,
                    "metallic" => f.reflection_metallic = self.float()?,
                    _ => return self.unexpected(&t, "fresnel, falloff, exponent, metallic or `}`"),
                },
                _ => return self.unexpected(&t, "fresnel, falloff, exponent, metallic or `}`"),
            }
        }
    }

    /// `interior { ... }` (the keyword taken), starting from `base`.
    pub(super) fn interior_block(&mut self, base: Interior) -> PResult<Interior> {
        self.expect(Tok::LBrace, "`{` after `interior`")?;
        let mut i = base;
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::RBrace => return Ok(i),
                Tok::Ident(w) => w.clone(),
                _ => return self.unexpected(&t, "an interior item or `}`"),
            };
            if let Some(Value::Interior(d)) = self.lookup(&w) {
                i = **d;
                self.used(&w)?;
                continue;
            }
            match &*w {
                "ior" => i.ior = self.float()?,
                "fade_distance" => i.fade_distance = self.float()?,
                "fade_power" => i.fade_power = self.float()?,
                "fade_color" | "fade_colour" => i.fade_color = self.rgb()?,
                "caustics" | "dispersion" | "dispersion_samples" => {
                    self.float()?;
                    self.stand_in(t.span, &w, "nothing (no caustics or dispersion)")?;
                }
                "media" => {
                    self.skip_block(&w)?;
                    self.stand_in(t.span, &w, "nothing (an empty interior)")?;
                }
                _ => return self.unexpected(&t, "an interior item or `}`"),
            }
        }
    }

    /// `material { texture {} interior {} }` (the keyword taken).
    pub(super) fn material_block(
        &mut self,
        span: Span,
    ) -> PResult<(Option<TextureDef>, Option<Interior>)> {
        self.expect(Tok::LBrace, "`{` after `material`")?;
        let mut tex: Option<TextureDef> = None;
        let mut int: Option<Interior> = None;
        loop {
            let t = self.next()?;
            let w = match &t.kind {
                Tok::RBrace => return Ok((tex, int)),
                Tok::Ident(w) => w.clone(),
                _ => return self.unexpected(&t, "texture, interior or `}` in `material`"),
            };
            if let Some(tr) = self.transform_item(&w, t.span)? {
                if let Some(x) = &mut tex {
                    transform_texture(x, &tr);
                }
                continue;
            }
            match &*w {
                "texture" => {
                    let x = self.texture_block(t.span)?;
                    tex = Some(match tex.take() {
                        Some(TextureDef::Layered(mut l)) => {
                            l.push(x);
                            TextureDef::Layered(l)
                        }
                        Some(old) => TextureDef::Layered(vec![old, x]),
                        None => x,
                    });
                }
                "interior" => {
                    int = Some(self.interior_block(int.unwrap_or(self.defaults.interior))?)
                }
                _ => match self.lookup(&w) {
                    Some(Value::Material(m)) => {
                        tex = m.0.clone();
                        int = m.1;
                        self.used(&w)?;
                    }
                    _ => {
                        let _ = span;
                        return self.unexpected(&t, "texture, interior or `}` in `material`");
                    }
                },
            }
        }
    }
}

#[allow(clippy::large_enum_variant)] // one value per pattern statement
enum Patterned {
    Pigment(PigmentDef),
    Normal(NormalDef),
    Texture(TextureDef),
}

/// A pattern that perturbs nothing (amount 0).
fn none_pattern() -> PatternDef {
    PatternDef {
        pattern: Pattern::Bumps,
        transform: Transform::identity(),
        warps: Warps::default(),
        wave: WaveModifiers::default(),
    }
}

/// Applies a transform to a pigment's pattern (and its sub-pigments).
pub(crate) fn transform_pigment(p: &mut PigmentDef, t: &Transform) {
    match p {
        PigmentDef::Solid(_) => {}
        PigmentDef::Map(pd, _) => pd.transform = pd.transform.then(t),
        PigmentDef::List(pd, l) => {
            pd.transform = pd.transform.then(t);
            l.iter_mut().for_each(|x| transform_pigment(x, t));
        }
        PigmentDef::PigmentMap(pd, l) => {
            pd.transform = pd.transform.then(t);
            l.iter_mut().for_each(|(_, x)| transform_pigment(x, t));
        }
    }
}

/// Applies a transform to a texture's patterns (pigment, normal, maps, layers).
pub(crate) fn transform_texture(x: &mut TextureDef, t: &Transform) {
    match x {
        TextureDef::Plain {
            pigment, normal, ..
        } => {
            transform_pigment(pigment, t);
            if let Some(n) = normal {
                n.pattern.transform = n.pattern.transform.then(t);
            }
        }
        TextureDef::Map(pd, l) => {
            pd.transform = pd.transform.then(t);
            l.iter_mut().for_each(|(_, x)| transform_texture(x, t));
        }
        TextureDef::List(pd, l) => {
            pd.transform = pd.transform.then(t);
            l.iter_mut().for_each(|x| transform_texture(x, t));
        }
        TextureDef::Layered(l) => l.iter_mut().for_each(|x| transform_texture(x, t)),
    }
}
