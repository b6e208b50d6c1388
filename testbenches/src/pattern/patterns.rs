//! The raw value of each pattern at a (warped) point, before frequency, phase and wave type:
//! POV-Ray 3.7's `*_pattern` functions.

use super::noise::{noise_with, EPSILON};
use super::random::pattern_rand;
use super::warp::{dturbulence, turbulence, Warps};
use super::wave::{cycloidal, single, triangle_wave, WaveModifiers};
use super::wave_sources::WaveSources;
use super::Pattern;
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// POV-Ray's `FLOOR`: `floor`, except that negative integers map one lower (FLOOR(-1) = -2).
#[inline]
pub(crate) fn pov_floor(x: f64) -> f64 {
    if x >= 0.0 {
        x.floor()
    } else {
        0.0 - (0.0 - x).floor() - 1.0
    }
}

/// The shuffled 4096-entry noise hash applied to three integers.
#[inline]
fn hash3(a: i64, b: i64, c: i64) -> usize {
    super::noise::hash3(a as i32, b as i32, c as i32)
}

/// POV-Ray's `CLIP_DENSITY`: 1 at the centre falling to 0 at distance 1, 0 beyond (1 below 0).
#[inline]
fn clip_density(r: f64) -> f64 {
    if r < 0.0 {
        1.0
    } else if r > 1.0 {
        0.0
    } else {
        1.0 - r
    }
}

/// The raw value of `pattern` at the already-warped point `p`.
pub(crate) fn raw_value(
    pattern: &Pattern,
    p: DVec3,
    warps: &Warps,
    waves: &WaveModifiers,
    sources: &WaveSources,
) -> f64 {
    let generator = warps.noise_generator;
    match *pattern {
        Pattern::Agate { turb } => agate(p, turb, warps),
        Pattern::Bozo | Pattern::Spotted | Pattern::Bumps => noise_with(p, generator),
        Pattern::Boxed => clip_density(p.x.abs().max(p.y.abs().max(p.z.abs()))),
        Pattern::Brick { size, mortar } => brick(p, size, mortar),
        Pattern::Cells => pattern_rand(hash3(
            (p.x + EPSILON).floor() as i64,
            (p.y + EPSILON).floor() as i64,
            (p.z + EPSILON).floor() as i64,
        ))
        .min(1.0),
        Pattern::Checker => checker(p),
        Pattern::Crackle {
            form,
            metric,
            offset,
            solid,
        } => crackle(p, form, metric, offset, solid, warps),
        Pattern::Cylindrical => clip_density((p.x * p.x + p.z * p.z).sqrt()),
        Pattern::Dents => {
            let n = noise_with(p, generator);
            n * n * n
        }
        Pattern::Gradient(g) => {
            let r = p.dot(g.normalize());
            if r > 1.0 {
                r % 1.0
            } else {
                r
            }
        }
        Pattern::Granite => granite(p, warps),
        Pattern::Hexagon => hexagon(p),
        Pattern::Leopard => {
            let s = (p.x.sin() + p.y.sin() + p.z.sin()) / 3.0;
            s * s
        }
        Pattern::Mandel {
            iterations,
            exterior_type,
            exterior_factor,
            interior_type,
            interior_factor,
        } => mandel(
            p,
            iterations,
            (exterior_type, exterior_factor),
            (interior_type, interior_factor),
        ),
        Pattern::Marble => p.x + warps.strength().x * turbulence(p, warps),
        Pattern::Onion => (p.x * p.x + p.y * p.y + p.z * p.z).sqrt() % 1.0,
        Pattern::Planar => clip_density(p.y.abs()),
        Pattern::Quilted { control0, control1 } => {
            let v = quilted_offset(p, control0, control1);
            (v.x.abs() + v.y.abs() + v.z.abs()) / 3.0
        }
        Pattern::Radial => {
            if p.x.abs() < 0.001 && p.z.abs() < 0.001 {
                0.25
            } else {
                0.25 + (p.x.atan2(p.z) + PI) / TAU
            }
        }
        Pattern::Ripples => {
            let (f, ph) = (single(waves.frequency), single(waves.phase));
            let mut sum = 0.0;
            for c in &sources.centres {
                let mut len = (p - *c).length();
                if len == 0.0 {
                    len = 1.0;
                }
                sum += cycloidal(len * f + ph);
            }
            0.5 * (1.0 + sum / sources.len() as f64)
        }
        Pattern::Spherical => clip_density(p.length()),
        Pattern::Spiral1(arms) => {
            let (phi, rad) = spiral_angle(p);
            p.z + rad + arms as i16 as f64 * phi / TAU + spiral_turb(p, warps)
        }
        Pattern::Spiral2(arms) => {
            let (phi, rad) = spiral_angle(p);
            let t =
                triangle_wave(p.z + rad + arms as i16 as f64 * phi / TAU + spiral_turb(p, warps));
            triangle_wave(rad) + t
        }
        Pattern::Waves => {
            let (f, ph) = (single(waves.frequency), single(waves.phase));
            let mut sum = 0.0;
            for (c, wf) in sources.centres.iter().zip(&sources.frequencies) {
                let mut len = (p - *c).length();
                if len == 0.0 {
                    len = 1.0;
                }
                sum += cycloidal(len * f * wf + ph) / wf;
            }
            0.2 * (2.5 + sum / sources.len() as f64)
        }
        Pattern::Wood => wood(p, warps),
        Pattern::Wrinkles => wrinkles(p, warps),
    }
}

fn agate(p: DVec3, turb_scale: f64, warps: &Warps) -> f64 {
    let t = single(turb_scale) * turbulence(p, warps);
    let n = 0.5 * (cycloidal(1.3 * t + 1.1 * p.z) + 1.0);
    if n < 0.0 {
        0.0
    } else {
        n.min(1.0).powf(0.77)
    }
}

/// Fractional part as POV-Ray's brick takes it: truncate, then lift negatives by one.
#[inline]
fn brick_frac(v: f64) -> f64 {
    let f = v - (v as i64) as f64;
    if f < 0.0 {
        f + 1.0
    } else {
        f
    }
}

fn brick(p: DVec3, size: DVec3, mortar: f64) -> f64 {
    let mortar = single(mortar);
    let fudge = EPSILON + mortar;
    let (x, y, z) = (p.x + fudge, p.y + fudge, p.z + fudge);
    let (mw, mh, md) = (mortar / size.x, mortar / size.y, mortar / size.z);

    // Horizontal mortar between courses.
    if brick_frac(y / size.y) <= mh {
        return 0.0;
    }
    // Which of a pair of courses: the two are offset by half a brick.
    let course = brick_frac((y / size.y) * 0.5);
    let odd = course <= 0.5;
    // Vertical joints at the brick ends.
    if brick_frac(x / size.x) <= mw && odd {
        return 0.0;
    }
    if brick_frac(x / size.x + 0.5) <= mw && !odd {
        return 0.0;
    }
    // Vertical joints seen from the side.
    if brick_frac(z / size.z) <= md && !odd {
        return 0.0;
    }
    if brick_frac(z / size.z + 0.5) <= md && odd {
        return 0.0;
    }
    1.0
}

fn checker(p: DVec3) -> f64 {
    let s = (p.x + EPSILON).floor() + (p.y + EPSILON).floor() + (p.z + EPSILON).floor();
    if (s as i64) & 1 != 0 {
        1.0
    } else {
        0.0
    }
}

/// Offsets of the 81 cells crackle searches: within two cells on each axis, at most one axis at
/// distance two; in POV-Ray's order (x outermost, z innermost).
fn crackle_cells() -> impl Iterator<Item = (i64, i64, i64)> {
    (-2..=2i64).flat_map(|x| {
        (-2..=2i64).flat_map(move |y| {
            (-2..=2i64).filter_map(move |z| {
                let far = (x.abs() == 2) as i32 + (y.abs() == 2) as i32 + (z.abs() == 2) as i32;
                (far <= 1).then_some((x, y, z))
            })
        })
    })
}

/// The random feature point of integer cell (x, y, z).
fn cell_point(x: i64, y: i64, z: i64) -> DVec3 {
    let seed = hash3(x & 0xFFF, y & 0xFFF, z & 0xFFF);
    DVec3::new(
        x as f64 + pattern_rand(seed),
        y as f64 + pattern_rand(seed + 1),
        z as f64 + pattern_rand(seed + 2),
    )
}

fn crackle(p: DVec3, form: DVec3, metric: f64, offset: f64, solid: bool, warps: &Warps) -> f64 {
    let fx = (p.x - EPSILON).floor() as i64;
    let fy = (p.y - EPSILON).floor() as i64;
    let fz = (p.z - EPSILON).floor() as i64;
    let square = metric == 2.0;
    let unity = metric == 1.0;
    let dist = |q: DVec3| {
        let d = q - p;
        if square {
            d.x * d.x + d.y * d.y + d.z * d.z
        } else if unity {
            d.x.abs() + d.y.abs() + d.z.abs()
        } else {
            d.x.abs().powf(metric) + d.y.abs().powf(metric) + d.z.abs().powf(metric)
        }
    };
    let mut points = [DVec3::ZERO; 81];
    for (slot, (x, y, z)) in points.iter_mut().zip(crackle_cells()) {
        *slot = cell_point(fx + x, fy + y, fz + z);
    }

    // Keep the three smallest distances, m1 <= m2 <= m3, and the nearest point.
    let (mut m1, mut m2, mut m3) = (dist(points[0]), dist(points[1]), dist(points[2]));
    let mut nearest = 0;
    if m2 < m1 {
        std::mem::swap(&mut m1, &mut m2);
        nearest = 1;
    }
    if m3 < m1 {
        std::mem::swap(&mut m1, &mut m3);
        nearest = 2;
    }
    if m3 < m2 {
        std::mem::swap(&mut m2, &mut m3);
    }
    for (i, q) in points.iter().enumerate().skip(3) {
        let s = dist(*q);
        if s < m1 {
            m3 = m2;
            m2 = m1;
            m1 = s;
            nearest = i;
        } else if s < m2 {
            m3 = m2;
            m2 = s;
        } else if s < m3 {
            m3 = s;
        }
    }
    if offset != 0.0 {
        let o = if square {
            offset * offset
        } else if unity {
            offset
        } else {
            offset.powf(metric)
        };
        m1 += o;
        m2 += o;
        m3 += o;
    }
    let t = if solid {
        noise_with(points[nearest], warps.noise_generator)
    } else if square {
        form.x * m1.sqrt() + form.y * m2.sqrt() + form.z * m3.sqrt()
    } else if unity {
        form.x * m1 + form.y * m2 + form.z * m3
    } else {
        let e = 1.0 / metric;
        form.x * m1.powf(e) + form.y * m2.powf(e) + form.z * m3.powf(e)
    };
    t.clamp(0.0, 1.0)
}

fn granite(p: DVec3, warps: &Warps) -> f64 {
    let generator = warps.noise_generator;
    let original = generator == super::noise::NoiseGenerator::Original;
    let base = p * 4.0;
    let mut sum = 0.0;
    let mut freq = 1.0;
    for _ in 0..6 {
        let n = noise_with(base * freq, generator);
        let t = if original {
            (0.5 - n).abs()
        } else {
            (1.0 - 2.0 * n).abs().min(0.5)
        };
        sum += t / freq;
        freq *= 2.0;
    }
    sum
}

fn hexagon(p: DVec3) -> f64 {
    const X_FACTOR: f64 = 0.5;
    const Z_FACTOR: f64 = 0.866025404;
    let x = p.x.abs();
    // Shift negative z by the grid height (6 rows) rather than mirroring.
    let z = if p.z < 0.0 {
        5.196152424 - p.z.abs()
    } else {
        p.z
    };
    let mut xs = x / X_FACTOR;
    let mut zs = z / Z_FACTOR;
    xs -= (xs / 6.0).floor() * 6.0;
    zs -= (zs / 6.0).floor() * 6.0;
    let xm = (pov_floor(xs) as i64) % 6;
    let zm = (pov_floor(zs) as i64) % 6;
    let value = match xm {
        0 | 5 => match zm {
            1 | 2 => 1,
            3 | 4 => 2,
            _ => 0,
        },
        2 | 3 => match zm {
            0 | 1 => 2,
            4 | 5 => 1,
            _ => 0,
        },
        _ => {
            // Cells split by a hexagon edge: mirror the falling diagonals, then compare with
            // the rising one.
            let mut xl = xs - xm as f64;
            let zl = zs - zm as f64;
            if (xm + zm) % 2 == 1 {
                xl = 1.0 - xl;
            }
            if xl == 0.0 {
                xl = 0.0001;
            }
            if zl / xl < 1.0 {
                match zm {
                    2 | 5 => 1,
                    1 | 4 => 2,
                    _ => 0,
                }
            } else {
                match zm {
                    0 | 3 => 2,
                    1 | 4 => 1,
                    _ => 0,
                }
            }
        }
    };
    value as f64
}

/// The Mandelbrot set (z -> z^2 + c, c = x + iy) with POV-Ray's exterior and interior colourings.
fn mandel(p: DVec3, iterations: u32, exterior: (u8, f64), interior: (u8, f64)) -> f64 {
    let (x, y) = (p.x, p.y);
    let (mut a, mut b) = (x, y);
    let (mut a2, mut b2) = (a * a, b * b);
    let mut min_dist2 = a2 + b2;
    for n in 0..iterations {
        b = 2.0 * a * b + y;
        a = a2 - b2 + x;
        a2 = a * a;
        b2 = b * b;
        let dist2 = a2 + b2;
        if dist2 < min_dist2 {
            min_dist2 = dist2;
        }
        if dist2 > 4.0 {
            let (kind, f) = exterior;
            return match kind {
                0 => f,
                1 => n as f64 / iterations as f64,
                2 => a * f,
                3 => b * f,
                4 => a * a * f,
                5 => b * b * f,
                6 => (a * a + b * b).sqrt() * f,
                7 => (n % (f as u32).max(1)) as f64 / f,
                8 => (n % (1.0 + f) as u32) as f64 / f,
                _ => 0.0,
            };
        }
    }
    let (kind, f) = interior;
    match kind {
        0 => f,
        1 => min_dist2.sqrt() * f,
        2 => a * f,
        3 => b * f,
        4 => a * a * f,
        5 => b * b * f,
        // POV-Ray scales only the b^2 term here.
        6 => a * a + b * b * f,
        _ => 0.0,
    }
}

/// POV-Ray's quilt cubic: a Bezier-like profile from 0 to 1 with two control values.
fn quilt_cubic(t: f64, c0: f64, c1: f64) -> f64 {
    const INV_SQRT_3_4: f64 = 1.154700538;
    let it = 1.0 - t;
    let it2 = it * it;
    let t2 = t * t;
    let t3 = t * t2;
    (t3 + 3.0 * t * it2 * c0 + 3.0 * t2 * it * c1) * INV_SQRT_3_4
}

/// The offset from the unit cell's centre scaled by the quilt profile (shared with the normal).
pub(crate) fn quilted_offset(p: DVec3, c0: f64, c1: f64) -> DVec3 {
    let v = DVec3::new(
        p.x - pov_floor(p.x) - 0.5,
        p.y - pov_floor(p.y) - 0.5,
        p.z - pov_floor(p.z) - 0.5,
    );
    let t = (v.x * v.x + v.y * v.y + v.z * v.z).sqrt();
    let t = quilt_cubic(t, single(c0), single(c1));
    DVec3::new(v.x * t, v.y * t, v.z * t)
}

/// Angle about the z axis in [0, 2 pi) as POV-Ray's spirals measure it, and the distance from it.
fn spiral_angle(p: DVec3) -> (f64, f64) {
    let rad = (p.x * p.x + p.y * p.y).sqrt();
    let phi = if rad == 0.0 {
        0.0
    } else if p.x < 0.0 {
        3.0 * FRAC_PI_2 - (p.y / rad).asin()
    } else {
        FRAC_PI_2 + (p.y / rad).asin()
    };
    (phi, rad)
}

fn spiral_turb(p: DVec3, warps: &Warps) -> f64 {
    match warps.turbulence {
        Some(t) => t.x * turbulence(p, warps),
        None => 0.0,
    }
}

fn wood(p: DVec3, warps: &Warps) -> f64 {
    let (mut x, mut y) = match warps.turbulence {
        Some(t) => {
            let d = dturbulence(p, warps);
            (cycloidal((p.x + d.x) * t.x), cycloidal((p.y + d.y) * t.y))
        }
        None => (0.0, 0.0),
    };
    x += p.x;
    y += p.y;
    (x * x + y * y).sqrt()
}

fn wrinkles(p: DVec3, warps: &Warps) -> f64 {
    let generator = warps.noise_generator;
    let stretched = generator != super::noise::NoiseGenerator::Original;
    let term = |q: DVec3| {
        let n = noise_with(q, generator);
        if stretched {
            (n * 2.0 - 0.5).clamp(0.0, 1.0)
        } else {
            n
        }
    };
    let mut value = term(p);
    let mut lambda = 2.0;
    let mut omega = 0.5;
    for _ in 1..10 {
        value += omega * term(p * lambda);
        lambda *= 2.0;
        omega *= 0.5;
    }
    value / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crackle_searches_81_cells() {
        assert_eq!(crackle_cells().count(), 81);
        assert_eq!(crackle_cells().next(), Some((-2, -1, -1)));
    }

    #[test]
    fn pov_floor_quirk_at_negative_integers() {
        assert_eq!(pov_floor(1.5), 1.0);
        assert_eq!(pov_floor(-1.5), -2.0);
        assert_eq!(pov_floor(-1.0), -2.0);
        assert_eq!(pov_floor(0.0), 0.0);
    }
}
