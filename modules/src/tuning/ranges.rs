//! Range analysis: how large each signal group gets ([`Ranges`]), observed over a scene's
//! `f64` pass and bounded statically from the scene's coordinate range, and the integer bits
//! that follow ([`int_bits`]).
//!
//! # Observed ranges
//! [`Ranges::observe`] runs the test's steps in `f64` (the steps of [`super::mixed`], no
//! rounding) for one ray and one shape and keeps each group's largest magnitude, along the
//! branch the `f64` values take: a test that misses at the discriminant sees no root. The
//! depth `t` and the hit point are observed only for the root the test picks (a hit in
//! `(t_min, +inf)`): quotients of misses (a plane nearly parallel to the ray, robust's `c/q`
//! for a small `q`) may be arbitrarily large, and the datapath turns their overflow into a
//! miss anyway. Run over every primary and shadow ray of the render at the requested size.
//!
//! # Static bounds
//! With `R` the scene's coordinate range ([`crate::format::coordinate_range`]: the largest
//! `|centre coordinate| + radius`, `|plane distance|` and ray-origin coordinate) and unit
//! directions and normals, per component: `|O|, |C|, r, |dist| <= R`; `|D|, |N| <= 1`;
//! `|m| <= 2R`; `|b| <= 2√3·R`; `|c| <= 12R²`; `Δ <= 24R²` (textbook; `b² + |c|`), `<= R²`
//! (robust, `r² − v·v`); `s <= √(24)·R` or `R`; `|v| <= (2 + 2√3)·R`; `|q| <= (2√3 + 1)·R`;
//! `|N·D| <= √3`; `|num| <= (1 + √3)·R`. The depth and the hit point have **no static bound**
//! (`t = num/den` with `|den|` down to the parallel tolerance, `c/q` with `q` near 0): they
//! use the observed range only, and a larger value overflows the divider (a miss, counted
//! apart) or saturates the point register (counted in `point`).
//!
//! # Integer bits
//! A group's magnitude bound is `min(static, 2 · observed)` (one bit of margin over what the
//! scene showed, never more than can occur); `I` is the least integer bits (sign included)
//! whose range holds it, `I = floor(log2 v) + 2` (`1` below 1). A wide group's `I` is the
//! least whose accumulator (`2I + 1` integer bits beyond the sign, module docs of
//! [`super::signals`]) holds it. A group the scene never exercised gets `I = 2`.

use crate::algorithm::Algorithm;
use crate::geom::{Ray, Shape};

use crate::arith::signals::{Signal, SIGNALS};

/// The largest magnitude each group took (0 where never seen).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ranges {
    /// Per group, in [`Signal::ALL`]'s order.
    pub max_abs: [f64; SIGNALS],
}

impl Ranges {
    fn see(&mut self, s: Signal, x: f64) {
        let a = x.abs();
        if a.is_finite() && a > self.max_abs[s.index()] {
            self.max_abs[s.index()] = a;
        }
    }

    fn see3(&mut self, s: Signal, v: [f64; 3]) {
        for x in v {
            self.see(s, x);
        }
    }

    /// The group's largest magnitude.
    pub fn get(&self, s: Signal) -> f64 {
        self.max_abs[s.index()]
    }

    /// Takes the larger of each group's ranges.
    pub fn merge(&mut self, o: &Ranges) {
        for (a, b) in self.max_abs.iter_mut().zip(o.max_abs.iter()) {
            *a = a.max(*b);
        }
    }

    /// Observes one test of `ray` against `shape` with `algorithm` (module docs); `t_min` is
    /// the depth tolerance.
    pub fn observe(&mut self, ray: &Ray, shape: &Shape, algorithm: Algorithm, t_min: f64) {
        use Signal as G;
        let o = ray.origin.to_array();
        let d = ray.dir.to_array();
        self.see3(G::Origin, o);
        self.see3(G::Dir, d);
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let t = match *shape {
            Shape::Sphere { center, radius } => {
                let c = center.to_array();
                self.see3(G::Shape, c);
                self.see(G::Shape, radius);
                let m = [o[0] - c[0], o[1] - c[1], o[2] - c[2]];
                self.see3(G::M, m);
                let b = dot(m, d);
                self.see(G::B, b);
                let r2 = radius * radius;
                let cc = dot(m, m) - r2;
                self.see(G::C, cc);
                let pick = |t0: f64, t1: f64| {
                    let (lo, hi) = if t1 < t0 { (t1, t0) } else { (t0, t1) };
                    if lo > t_min {
                        Some(lo)
                    } else if hi > t_min {
                        Some(hi)
                    } else {
                        None
                    }
                };
                match algorithm {
                    Algorithm::Textbook => {
                        if cc > 0.0 && b > 0.0 {
                            return;
                        }
                        let disc = b * b - cc;
                        self.see(G::Disc, disc);
                        if disc < 0.0 {
                            return;
                        }
                        let s = disc.sqrt();
                        self.see(G::Sqrt, s);
                        pick(-b - s, -b + s)
                    }
                    Algorithm::Robust => {
                        let v = [m[0] - b * d[0], m[1] - b * d[1], m[2] - b * d[2]];
                        self.see3(G::V, v);
                        let disc = r2 - dot(v, v);
                        self.see(G::Disc, disc);
                        if disc < 0.0 || (cc > 0.0 && b > 0.0) {
                            return;
                        }
                        let s = disc.sqrt();
                        self.see(G::Sqrt, s);
                        let q = if b < 0.0 { -b + s } else { -b - s };
                        self.see(G::Q, q);
                        if q == 0.0 {
                            return;
                        }
                        pick(cc / q, q)
                    }
                }
            }
            Shape::Plane { normal, distance } => {
                let n = normal.to_array();
                self.see3(G::Normal, n);
                self.see(G::Shape, distance);
                let den = dot(n, d);
                self.see(G::Den, den);
                let num = distance - dot(n, o);
                self.see(G::Num, num);
                if den == 0.0 {
                    return;
                }
                let t = num / den;
                (t >= t_min).then_some(t)
            }
            Shape::Triangle { p1, p2, p3 } => {
                // Triangles are not tested per signal group: only the groups they share.
                for p in [p1, p2, p3] {
                    self.see3(G::Shape, p.to_array());
                }
                None
            }
        };
        if let Some(t) = t {
            self.see(G::T, t);
            self.see3(
                G::Point,
                [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]],
            );
        }
    }
}

/// The static magnitude bound of each group for a scene of coordinate range `r` (module
/// docs; `+inf` for `t` and `point`).
pub fn static_bounds(r: f64, algorithm: Algorithm) -> [f64; SIGNALS] {
    let s3 = 3f64.sqrt();
    Signal::ALL.map(|s| match s {
        Signal::Origin | Signal::Shape => r,
        Signal::Dir | Signal::Normal => 1.0,
        Signal::M => 2.0 * r,
        Signal::B => 2.0 * s3 * r,
        Signal::C => 12.0 * r * r,
        Signal::Disc => match algorithm {
            Algorithm::Textbook => 24.0 * r * r,
            Algorithm::Robust => r * r,
        },
        Signal::Sqrt => match algorithm {
            Algorithm::Textbook => 24f64.sqrt() * r,
            Algorithm::Robust => r,
        },
        Signal::V => (2.0 + 2.0 * s3) * r,
        Signal::Q => (2.0 * s3 + 1.0) * r,
        Signal::Den => s3,
        Signal::Num => (1.0 + s3) * r,
        Signal::T | Signal::Point => f64::INFINITY,
    })
}

/// Integer bits (sign included) of a `W`-bit register that holds magnitudes up to `v`.
fn bits_for(v: f64) -> u32 {
    if v.is_nan() || v < 1.0 {
        1
    } else {
        (v.log2().floor() as i64 + 2).clamp(1, 64) as u32
    }
}

/// Each group's integer bits from observed ranges and static bounds (module docs).
pub fn int_bits(
    observed: &Ranges,
    static_bounds: &[f64; SIGNALS],
    algorithm: Algorithm,
) -> [u32; SIGNALS] {
    Signal::ALL.map(|s| {
        let seen = observed.get(s);
        if seen == 0.0 {
            return 2;
        }
        let v = (2.0 * seen).min(static_bounds[s.index()]);
        if s.is_wide(algorithm) {
            // The accumulator holds magnitudes below 2^(2I + 1).
            let need = bits_for(v); // bits of a plain register: v < 2^(need - 1)
            (1..=63).find(|&i| 2 * i + 2 >= need).unwrap_or(63)
        } else {
            bits_for(v)
        }
    })
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;

    #[test]
    fn integer_bits_follow_the_rule() {
        assert_eq!(bits_for(0.5), 1);
        assert_eq!(bits_for(1.0), 2);
        assert_eq!(bits_for(1.99), 2);
        assert_eq!(bits_for(2.0), 3);
        assert_eq!(bits_for(100.0), 8);
        let mut r = Ranges::default();
        let ray = Ray::new(DVec3::new(0.0, 0.0, -10.0), DVec3::Z);
        r.observe(
            &ray,
            &Shape::Sphere {
                center: DVec3::new(0.0, 0.0, 5.0),
                radius: 1.0,
            },
            Algorithm::Robust,
            1e-6,
        );
        assert_eq!(r.get(Signal::M), 15.0);
        assert_eq!(r.get(Signal::T), 14.0);
        assert_eq!(r.get(Signal::Point), 10.0 - 6.0);
        let st = static_bounds(16.0, Algorithm::Robust);
        let i = int_bits(&r, &st, Algorithm::Robust);
        // |m| = 15, margin 30 -> 6 bits; dir: static bound 1 -> 2 bits.
        assert_eq!(i[Signal::M.index()], 6);
        assert_eq!(i[Signal::Dir.index()], 2);
        // c = 224 (wide): 2·224 = 448 needs 10 plain bits -> I = 4 (2·4 + 2 = 10).
        assert_eq!(i[Signal::C.index()], 4);
        // Never seen: 2.
        assert_eq!(i[Signal::Den.index()], 2);
    }
}
