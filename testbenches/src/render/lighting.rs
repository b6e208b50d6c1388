//! POV-Ray 3.7's lighting at a surface point (`trace.cpp`: `ComputeLightedTexture`,
//! `ComputeDiffuseLight`, `Diffuse`, `Phong`, `Specular`, `ComputeReflectivity`): emission and
//! ambient, each light's diffuse, phong and specular terms (spotlights, cylinder and parallel
//! lights, fading, area lights sampled on their grid), reflectivity with fresnel and falloff,
//! the transmitted colour, and the fading of light inside an interior.

use glam::DVec3;

use super::rows::LIGHT_EPSILON;
use crate::scene::{Color5, Finish, Interior, Light, LightKind};

/// A surface point ready to be lit.
pub(crate) struct LitPoint {
    /// Unit normal facing the eye.
    pub normal: DVec3,
    /// Direction of the incoming (eye) ray.
    pub eye: DVec3,
    pub color: Color5,
    pub finish: Finish,
    /// Language version below 3.7: POV-Ray 3.6's opacity (`1 - filter·max(rgb) - transmit`).
    pub legacy: bool,
}

/// Where a light is seen from a point.
pub(crate) struct Toward {
    /// Unit direction to the light.
    pub dir: DVec3,
    /// Distance to the light along `dir`.
    pub distance: f64,
    /// The light's colour at the point (spot, cylinder and distance fading applied).
    pub color: DVec3,
}

impl LitPoint {
    fn rgb(&self) -> DVec3 {
        DVec3::new(self.color[0], self.color[1], self.color[2])
    }

    /// How much of the surface's own colour shows (the rest is filtered or transmitted).
    fn opacity(&self) -> f64 {
        let c = &self.color;
        if self.legacy {
            1.0 - (c[3] * c[0].max(c[1]).max(c[2]) + c[4])
        } else {
            1.0 - c[3] - c[4]
        }
    }

    /// Emission and ambient: `pigment · (emission + ambient · ambient_light) · opacity`.
    pub fn emitted(&self, ambient_light: DVec3) -> DVec3 {
        let f = &self.finish;
        let att = self.opacity();
        let e = if f.emission == DVec3::ZERO {
            f.ambient * ambient_light
        } else {
            f.emission + f.ambient * ambient_light
        };
        if att == 1.0 {
            e * self.rgb()
        } else {
            e * self.rgb() * att
        }
    }

    /// The diffuse, phong and specular light `light` adds, seen `toward` it; `None` when the
    /// light is behind the surface (`N·L < EPSILON`: no shadow ray).
    pub fn lit_by(&self, toward: &Toward) -> Option<DVec3> {
        let f = &self.finish;
        let l = toward.dir;
        let cos = self.normal.dot(l);
        if cos < LIGHT_EPSILON {
            return None;
        }
        let att = self.opacity();
        let lc = toward.color;
        let pigment = self.rgb();
        let intensity = if f.brilliance == 1.0 {
            cos
        } else {
            cos.powf(f.brilliance)
        };
        let mut out = if att == 1.0 {
            f.diffuse * intensity * pigment * lc
        } else {
            f.diffuse * intensity * att * pigment * lc
        };
        let highlight = |i: f64| {
            if f.metallic > 0.0 {
                i * lc * (DVec3::ONE + f.metallic * (pigment - DVec3::ONE))
            } else {
                i * lc
            }
        };
        if f.phong > 0.0 {
            let reflected = self.eye - 2.0 * self.eye.dot(self.normal) * self.normal;
            let rl = reflected.dot(l);
            if rl > 0.0 && (f.phong_size < 60.0 || rl > 0.0008) {
                out += highlight(f.phong * rl.powf(f.phong_size));
            }
        }
        if f.specular > 0.0 {
            let halfway = (l - self.eye) * 0.5;
            let len = halfway.length();
            if len > 0.0 {
                let c = halfway.dot(self.normal) / len;
                if c > 0.0 {
                    out += highlight(f.specular * c.powf(1.0 / f.roughness));
                }
            }
        }
        Some(out)
    }

    /// The reflected share (`reflection`, with fresnel or falloff, and metallic).
    pub fn reflectivity(&self, ior: f64) -> DVec3 {
        let f = &self.finish;
        if f.reflection_max == DVec3::ZERO && f.reflection_min == DVec3::ZERO {
            return DVec3::ZERO;
        }
        let cos = (-self.eye.dot(self.normal)).clamp(0.0, 1.0);
        let mut r = if f.reflection_fresnel {
            f.reflection_min + (f.reflection_max - f.reflection_min) * fresnel(cos, ior)
        } else if f.reflection_min == f.reflection_max {
            f.reflection_min
        } else {
            f.reflection_min
                + (f.reflection_max - f.reflection_min) * (1.0 - cos).powf(f.reflection_falloff)
        };
        if f.reflection_exponent != 1.0 {
            r = DVec3::new(
                r.x.max(0.0).powf(f.reflection_exponent),
                r.y.max(0.0).powf(f.reflection_exponent),
                r.z.max(0.0).powf(f.reflection_exponent),
            );
        }
        if f.reflection_metallic > 0.0 {
            let pigment = self.rgb();
            let m = f.reflection_metallic * (1.0 - cos).powi(5).mul_add(-1.0, 1.0);
            r *= DVec3::ONE + m * (pigment - DVec3::ONE);
        }
        r
    }

    /// The colour that passes through: `filter · pigment + transmit`.
    pub fn transmitted(&self) -> DVec3 {
        let c = &self.color;
        if c[3] == 0.0 && c[4] == 0.0 {
            return DVec3::ZERO;
        }
        self.rgb() * c[3] + DVec3::splat(c[4])
    }
}

/// The fresnel reflectance of a dielectric of relative index `ior` at incidence cosine `c`.
fn fresnel(c: f64, ior: f64) -> f64 {
    let g2 = ior * ior + c * c - 1.0;
    if g2 < 0.0 {
        return 1.0;
    }
    let g = g2.sqrt();
    let a = (g - c) / (g + c);
    let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    0.5 * a * a * (1.0 + b * b)
}

/// Where `light` is seen from `p` (its centre for an area light).
pub(crate) fn toward(light: &Light, p: DVec3) -> Option<Toward> {
    let (dir, distance) = match light.parallel {
        Some(at) => {
            let d = (light.position - at).normalize_or_zero();
            if d == DVec3::ZERO {
                return None;
            }
            (d, (light.position - p).dot(d))
        }
        None => {
            let to = light.position - p;
            let distance = to.length();
            if distance <= super::SHADOW_TOLERANCE {
                return None;
            }
            (to / distance, distance)
        }
    };
    if distance <= super::SHADOW_TOLERANCE {
        return None;
    }
    let mut scale = 1.0;
    match light.kind {
        LightKind::Point => {}
        LightKind::Spot {
            point_at,
            radius,
            falloff,
            tightness,
        } => {
            let axis = (point_at - light.position).normalize_or_zero();
            let cos = (-dir).dot(axis);
            let (cr, cf) = (radius.to_radians().cos(), falloff.to_radians().cos());
            if cos < cf {
                return Some(Toward {
                    dir,
                    distance,
                    color: DVec3::ZERO,
                });
            }
            if tightness != 0.0 {
                scale *= cos.max(0.0).powf(tightness);
            }
            if cos < cr {
                scale *= cubic_step(cf, cr, cos);
            }
        }
        LightKind::Cylinder {
            point_at,
            radius,
            falloff,
            tightness,
        } => {
            let axis = (point_at - light.position).normalize_or_zero();
            let along = (p - light.position).dot(axis);
            if along < 0.0 {
                return Some(Toward {
                    dir,
                    distance,
                    color: DVec3::ZERO,
                });
            }
            let off = ((p - light.position) - along * axis).length();
            if off > falloff {
                return Some(Toward {
                    dir,
                    distance,
                    color: DVec3::ZERO,
                });
            }
            if tightness != 0.0 {
                scale *= (1.0 - off / falloff.max(1e-12)).max(0.0).powf(tightness);
            }
            if off > radius {
                scale *= cubic_step(falloff, radius, off);
            }
        }
    }
    if light.fade_power > 0.0 && light.fade_distance.abs() > 1.0e-10 {
        scale *= 2.0 / (1.0 + (distance / light.fade_distance).powf(light.fade_power));
    }
    Some(Toward {
        dir,
        distance,
        color: if scale == 1.0 {
            light.color
        } else {
            light.color * scale
        },
    })
}

/// POV-Ray's `cubic_spline`: 0 at `low`, 1 at `high`, smooth between.
fn cubic_step(low: f64, high: f64, x: f64) -> f64 {
    if high == low {
        return 1.0;
    }
    let t = ((x - low) / (high - low)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The points a light's shadow rays aim at from `p`: its position, or an area light's grid
/// (`size1 x size2` points spanning its axes, centred on its position; `circular` maps the
/// grid onto a disc; `orient` turns the grid to face `p`).
pub(crate) fn shadow_targets(light: &Light, p: DVec3) -> Vec<DVec3> {
    let Some(a) = &light.area else {
        return vec![light.position];
    };
    let (mut ax1, mut ax2) = (a.axis1, a.axis2);
    if a.orient {
        let d = (light.position - p).normalize_or_zero();
        let (l1, l2) = (ax1.length(), ax2.length());
        let u = d.any_orthonormal_vector();
        let v = d.cross(u);
        ax1 = u * l1;
        ax2 = v * l2;
    }
    let (n1, n2) = (a.size1.max(1), a.size2.max(1));
    let mut out = Vec::with_capacity((n1 * n2) as usize);
    for j in 0..n2 {
        for i in 0..n1 {
            let mut s = if n1 > 1 {
                i as f64 / (n1 - 1) as f64 - 0.5
            } else {
                0.0
            };
            let mut t = if n2 > 1 {
                j as f64 / (n2 - 1) as f64 - 0.5
            } else {
                0.0
            };
            if a.circular {
                // The square's point on the disc of the same extent (concentric mapping).
                let (x, y) = (2.0 * s, 2.0 * t);
                let (r, phi) = if x.abs() > y.abs() {
                    (x, std::f64::consts::FRAC_PI_4 * (y / x))
                } else if y != 0.0 {
                    (
                        y,
                        std::f64::consts::FRAC_PI_2 - std::f64::consts::FRAC_PI_4 * (x / y),
                    )
                } else {
                    (0.0, 0.0)
                };
                s = 0.5 * r * phi.cos();
                t = 0.5 * r * phi.sin();
            }
            out.push(light.position + s * ax1 + t * ax2);
        }
    }
    out
}

/// How much of a colour survives `t` units inside `interior` (`fade_distance`, `fade_power`,
/// `fade_color`).
pub(crate) fn fade(interior: &Interior, t: f64) -> DVec3 {
    if !(interior.fade_power > 0.0 && interior.fade_distance.abs() > 1.0e-10) {
        return DVec3::ONE;
    }
    let fc = interior.fade_color;
    if interior.fade_power < 1000.0 {
        let att = 1.0 + (t / interior.fade_distance).powf(interior.fade_power);
        fc + (DVec3::ONE - fc) / att
    } else {
        let k = -(t / interior.fade_distance);
        DVec3::new(
            ((1.0 - fc.x) * k).exp(),
            ((1.0 - fc.y) * k).exp(),
            ((1.0 - fc.z) * k).exp(),
        )
    }
}
