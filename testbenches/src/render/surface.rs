//! A texture at a point: the pigment's colour (with filter and transmit), the finish, and the
//! normal after the texture's normal pattern. Patterns are looked up in pattern space (the
//! inverse of the pattern's accumulated transforms), as POV-Ray 3.7 looks them up.
//!
//! Texture maps and layered textures blend their parts' colours (`texture_map` at the
//! pattern's value, layers through the upper layer's filter and transmit) and shade with the
//! finish of the part that weighs most; POV-Ray shades each part and blends the results,
//! which differs where the parts' finishes differ.

use glam::DVec3;

use crate::pattern::{block_index, evaluate, perturb_normal};
use crate::scene::{Color5, Finish, NormalDef, PatternDef, PigmentDef, TextureDef};

/// What shading needs of a surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Surface {
    /// Colour with filter and transmit.
    pub color: Color5,
    /// The finish.
    pub finish: Finish,
    /// The unit normal after the normal pattern (the geometric one without a pattern).
    pub normal: DVec3,
}

/// The pattern's value at scene point `p`.
fn value(pd: &PatternDef, p: DVec3) -> f64 {
    let q = pd.transform.inverse_transform_point(p);
    evaluate(&pd.pattern, q, &pd.warps, &pd.wave)
}

fn block(pd: &PatternDef, p: DVec3, n: usize) -> usize {
    let q = pd.transform.inverse_transform_point(p);
    block_index(&pd.pattern, q, &pd.warps)
        .unwrap_or(0)
        .min(n.saturating_sub(1))
}

/// The two map entries around `v` and the weight of the second.
fn bracket<T>(map: &[(f64, T)], v: f64) -> (usize, usize, f64) {
    if map.len() == 1 || v <= map[0].0 {
        return (0, 0, 0.0);
    }
    for i in 1..map.len() {
        if v <= map[i].0 {
            let (a, b) = (map[i - 1].0, map[i].0);
            let w = if b > a { (v - a) / (b - a) } else { 1.0 };
            return (i - 1, i, w);
        }
    }
    let last = map.len() - 1;
    (last, last, 0.0)
}

fn mix(a: Color5, b: Color5, w: f64) -> Color5 {
    let mut c = [0.0; 5];
    for i in 0..5 {
        c[i] = a[i] * (1.0 - w) + b[i] * w;
    }
    c
}

/// A pigment's colour at scene point `p`.
pub(crate) fn pigment_color(pig: &PigmentDef, p: DVec3) -> Color5 {
    match pig {
        PigmentDef::Solid(c) => *c,
        PigmentDef::Map(pd, map) => map.lookup(value(pd, p)),
        PigmentDef::List(pd, list) => pigment_color(&list[block(pd, p, list.len())], p),
        PigmentDef::PigmentMap(pd, map) => {
            let (i, j, w) = bracket(map, value(pd, p));
            let a = pigment_color(&map[i].1, p);
            if w == 0.0 {
                return a;
            }
            mix(a, pigment_color(&map[j].1, p), w)
        }
    }
}

/// The normal `n` at `p` after a normal pattern.
fn perturbed(nd: &NormalDef, p: DVec3, n: DVec3) -> DVec3 {
    if nd.amount == 0.0 {
        return n;
    }
    let t = &nd.pattern.transform;
    let q = t.inverse_transform_point(p);
    let nq = t.inverse_transform_normal(n).normalize_or_zero();
    let m = perturb_normal(
        &nd.pattern.pattern,
        nd.amount,
        q,
        nq,
        &nd.pattern.warps,
        &nd.pattern.wave,
    );
    let back = t.transform_normal(m).normalize_or_zero();
    if back == DVec3::ZERO {
        n
    } else {
        back
    }
}

/// The texture at scene point `p` with geometric normal `n` (unit).
pub(crate) fn surface(tex: &TextureDef, p: DVec3, n: DVec3) -> Surface {
    match tex {
        TextureDef::Plain {
            pigment,
            normal,
            finish,
        } => Surface {
            color: pigment_color(pigment, p),
            finish: *finish,
            normal: normal.as_ref().map_or(n, |nd| perturbed(nd, p, n)),
        },
        TextureDef::List(pd, list) => surface(&list[block(pd, p, list.len())], p, n),
        TextureDef::Map(pd, map) => {
            let (i, j, w) = bracket(map, value(pd, p));
            let a = surface(&map[i].1, p, n);
            if w == 0.0 {
                return a;
            }
            let b = surface(&map[j].1, p, n);
            let main = if w < 0.5 { a } else { b };
            Surface {
                color: mix(a.color, b.color, w),
                finish: main.finish,
                normal: (a.normal * (1.0 - w) + b.normal * w).normalize_or(main.normal),
            }
        }
        TextureDef::Layered(layers) => {
            let mut out = surface(&layers[0], p, n);
            for layer in &layers[1..] {
                let top = surface(layer, p, n);
                let (f, t) = (top.color[3], top.color[4]);
                let through = (f + t).clamp(0.0, 1.0);
                let mut c = [0.0; 5];
                for (k, ck) in c.iter_mut().enumerate().take(3) {
                    let below = out.color[k] * (f * top.color[k] + t);
                    *ck = top.color[k] * (1.0 - through) + below;
                }
                c[3] = out.color[3] * through;
                c[4] = out.color[4] * through;
                out = Surface {
                    color: c,
                    finish: if through < 1.0 {
                        top.finish
                    } else {
                        out.finish
                    },
                    normal: if through < 1.0 {
                        top.normal
                    } else {
                        out.normal
                    },
                };
            }
            out
        }
    }
}

/// Whether a texture lets light through anywhere (some filter or transmit), so that shadow
/// rays must look at the colour where they cross it.
pub(crate) fn may_transmit(tex: &TextureDef) -> bool {
    fn pig(p: &PigmentDef) -> bool {
        match p {
            PigmentDef::Solid(c) => c[3] > 0.0 || c[4] > 0.0,
            PigmentDef::Map(_, m) => m.entries().iter().any(|(_, c)| c[3] > 0.0 || c[4] > 0.0),
            PigmentDef::List(_, l) => l.iter().any(pig),
            PigmentDef::PigmentMap(_, l) => l.iter().any(|(_, p)| pig(p)),
        }
    }
    match tex {
        TextureDef::Plain { pigment, .. } => pig(pigment),
        TextureDef::List(_, l) => l.iter().any(may_transmit),
        TextureDef::Map(_, l) => l.iter().any(|(_, t)| may_transmit(t)),
        TextureDef::Layered(l) => l.iter().all(may_transmit),
    }
}
