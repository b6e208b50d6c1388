//! POV-Ray 3.7's lattice noise: the scalar `Noise` in its three `noise_generator` flavours and
//! the vector-valued `DNoise`.
//!
//! Generators 1 and 2 share one lattice noise (a hashed table of per-corner linear functions
//! blended with a cubic s-curve); 1 shifts it by 0.5, 2 (the 3.7 default) stretches its measured
//! range onto [0, 1]. Generator 3 is a Perlin gradient noise on its own permutation and gradient
//! tables. Every table is rebuilt here from POV-Ray's seeded generator, except the per-corner
//! coefficient table, which is data taken from POV-Ray 3.7 (`texture.cpp`, `RTable`).

use glam::DVec3;
use std::sync::OnceLock;

/// POV-Ray's `EPSILON` (`configbackend.h`).
pub(crate) const EPSILON: f64 = 1.0e-10;

/// Which of POV-Ray's noise functions a pattern uses (`noise_generator 1|2|3`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NoiseGenerator {
    /// `noise_generator 1`: the original noise, offset by 0.5 and clamped (POV-Ray < 3.5).
    Original,
    /// `noise_generator 2`: the same noise rescaled to fill [0, 1] (POV-Ray 3.7's default).
    #[default]
    RangeCorrected,
    /// `noise_generator 3`: Perlin gradient noise.
    Perlin,
}

impl NoiseGenerator {
    /// The generator for POV-Ray's `noise_generator` number (0 means the scene default, 2).
    pub fn from_number(n: i32) -> Self {
        match n {
            1 => NoiseGenerator::Original,
            3 => NoiseGenerator::Perlin,
            _ => NoiseGenerator::RangeCorrected,
        }
    }

    /// POV-Ray's number for this generator.
    pub fn number(self) -> i32 {
        match self {
            NoiseGenerator::Original => 1,
            NoiseGenerator::RangeCorrected => 2,
            NoiseGenerator::Perlin => 3,
        }
    }
}

/// POV-Ray's linear congruential generator, as used to build its noise tables: a 32-bit state
/// stepped by `s * 1812433253 + 12345`, yielding bits 16..30.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PovRand(i32);

impl PovRand {
    pub(crate) fn new(seed: i32) -> Self {
        PovRand(seed)
    }

    /// The next 15-bit value.
    pub(crate) fn next15(&mut self) -> i32 {
        self.0 = self.0.wrapping_mul(1_812_433_253).wrapping_add(12_345);
        (self.0 >> 16) & 0x7FFF
    }
}

/// The 267 per-corner coefficients, data from POV-Ray 3.7, `texture.cpp` (`RTable`, even slots).
/// The table the noise indexes interleaves each value with its half.
#[rustfmt::skip]
const CORNER_COEFFS: [f64; 267] = [
    -1.0, 0.604974, -0.937102, 0.414115, 0.576226, -0.0161593,
    0.432334, 0.103685, 0.590539, 0.0286412, 0.46981, -0.84622,
    -0.0734112, -0.304097, -0.40206, -0.210132, -0.919127, 0.652033,
    -0.83151, -0.183948, -0.671107, 0.852476, 0.043595, -0.404532,
    0.75494, -0.335653, 0.618433, 0.605707, 0.708583, -0.477195,
    0.899474, 0.490623, 0.221729, -0.400381, -0.853727, -0.932586,
    0.659113, 0.961303, 0.325948, -0.750851, 0.842466, 0.734401,
    -0.649866, 0.394491, -0.466056, -0.434073, 0.109026, 0.0847028,
    -0.738857, 0.241505, 0.16228, -0.71426, -0.883665, -0.150408,
    -0.90396, -0.686549, -0.785214, 0.488548, 0.0246433, 0.142473,
    -0.602136, 0.375845, -0.00779736, 0.498955, -0.268147, 0.856382,
    -0.386007, -0.596094, -0.867735, -0.570977, -0.914366, 0.28896,
    0.672206, -0.233783, 0.94815, 0.895262, 0.343252, -0.173388,
    -0.767971, -0.314748, 0.824308, -0.342092, 0.721431, -0.24004,
    -0.63653, 0.553277, 0.376272, 0.158984, -0.452659, 0.396323,
    -0.420676, -0.454154, 0.122179, 0.295857, 0.0664225, -0.202075,
    -0.724788, 0.453513, 0.224567, -0.908812, 0.176349, -0.320516,
    -0.697139, 0.742702, -0.900786, 0.471489, -0.133532, 0.119127,
    -0.889769, -0.23183, -0.669673, -0.046891, -0.803433, -0.966735,
    0.475578, -0.652644, 0.0112459, -0.730007, 0.128283, 0.145647,
    -0.619318, 0.272023, 0.392966, 0.646418, -0.0207675, -0.315908,
    0.480797, 0.535668, -0.250172, -0.83093, -0.653773, -0.443809,
    0.119982, -0.897642, 0.89453, 0.165789, 0.633875, -0.886839,
    0.930877, -0.537194, 0.587732, 0.722011, -0.209461, -0.0424659,
    -0.814267, -0.919432, 0.280262, -0.66302, -0.558099, -0.537469,
    -0.598779, 0.929656, -0.170794, -0.537163, 0.312581, 0.959442,
    0.722652, 0.499931, 0.175616, -0.534874, -0.685115, 0.444999,
    0.17171, 0.108202, -0.768704, -0.463828, 0.254231, 0.546014,
    0.869474, 0.875212, -0.944427, 0.130724, -0.110185, 0.312184,
    -0.33138, -0.629206, 0.0606546, 0.722866, -0.0979477, 0.821561,
    0.0931258, -0.972808, 0.0318151, -0.867033, -0.387228, 0.280995,
    -0.218189, -0.539178, -0.427359, -0.602075, 0.311971, 0.277974,
    0.773159, 0.592493, -0.0331884, -0.630854, -0.269947, 0.339132,
    0.581079, 0.209461, -0.317433, -0.284993, 0.181323, 0.341634,
    0.804959, -0.229572, -0.758907, -0.336721, 0.605463, -0.991272,
    -0.0188754, -0.300191, 0.368307, -0.176135, -0.3832, -0.749569,
    0.62356, -0.573938, 0.278309, -0.971313, 0.839994, -0.830686,
    0.439078, 0.66128, 0.694514, 0.0565042, 0.54342, -0.438804,
    -0.0228428, -0.687068, 0.857267, 0.301991, -0.494255, -0.941039,
    0.775509, 0.410575, -0.362081, -0.671534, -0.348379, 0.932433,
    0.886442, 0.868681, -0.225666, -0.062211, -0.0976425, -0.641444,
    -0.848112, 0.724697, 0.473503, 0.998749, 0.174701, 0.559625,
    -0.029099, -0.337392, -0.958129, -0.659785, 0.236042, -0.246937,
    0.659449, -0.027512, 0.821897, -0.226215, 0.0181735, 0.500481,
    -0.420127, -0.427878, 0.566186,
];

/// Size of the Perlin tables (a power of two).
const SOLID_ENTRIES: usize = 2048;
/// Offset added to coordinates before the Perlin lattice lookup.
const SOLID_ROLLOVER: f64 = 10_000_000.023_157_213;
/// Offset subtracted from lattice coordinates before hashing (POV-Ray's `MINX`).
const LATTICE_MIN: i32 = -10_000;

struct Tables {
    /// 4096 shuffled entries, repeated once.
    hash: [u16; 8192],
    /// `CORNER_COEFFS` with every value followed by its half.
    coeffs: [f64; 534],
    /// Perlin permutation, `2 * (SOLID_ENTRIES + 1)` entries.
    perm: Vec<usize>,
    /// Perlin gradients, same length as `perm`.
    grads: Vec<DVec3>,
}

fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(build_tables)
}

fn build_tables() -> Tables {
    // Hash table: the identity on 0..4096, shuffled from the top down, then duplicated.
    let mut hash = [0u16; 8192];
    for (i, h) in hash.iter_mut().take(4096).enumerate() {
        *h = i as u16;
    }
    let mut rng = PovRand::new(0);
    for i in (0..4096).rev() {
        let j = (rng.next15() % 4096) as usize;
        hash.swap(i, j);
    }
    let (lo, hi) = hash.split_at_mut(4096);
    hi.copy_from_slice(lo);

    let mut coeffs = [0.0; 534];
    for (i, c) in CORNER_COEFFS.iter().enumerate() {
        coeffs[2 * i] = *c;
        coeffs[2 * i + 1] = *c * 0.5;
    }

    // Perlin gradients: rejection-sampled in the unit ball, then normalised.
    let n = SOLID_ENTRIES;
    let mut grads = vec![DVec3::ZERO; 2 * (n + 1)];
    let mut rng = PovRand::new(1);
    for g in grads.iter_mut().take(n) {
        let v = loop {
            let mut c = [0.0; 3];
            for x in &mut c {
                *x = ((rng.next15() % (2 * n as i32)) - n as i32) as f64 / n as f64;
            }
            let s = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
            if (1.0e-5..=1.0).contains(&s) {
                let k = 1.0 / s.sqrt();
                break DVec3::new(c[0] * k, c[1] * k, c[2] * k);
            }
        };
        *g = v;
    }
    // Permutation: swaps from the top, two slots at a time; slot `n` starts out as zero.
    let mut perm = vec![0usize; 2 * (n + 1)];
    for (i, p) in perm.iter_mut().take(n).enumerate() {
        *p = i;
    }
    let mut i = n;
    while i > 0 {
        let k = perm[i];
        let j = (rng.next15() % n as i32) as usize;
        perm[i] = perm[j];
        perm[j] = k;
        i -= 2;
    }
    for i in 0..n + 2 {
        perm[n + i] = perm[i];
        grads[n + i] = grads[i];
    }

    Tables {
        hash,
        coeffs,
        perm,
        grads,
    }
}

/// POV-Ray's `Hash3d`: the shuffled hash applied to the low 12 bits of three integers, in 0..4096.
pub(crate) fn hash3(a: i32, b: i32, c: i32) -> usize {
    let h = &tables().hash;
    let i = h[(a & 0xFFF) as usize] as usize ^ (b & 0xFFF) as usize;
    let j = h[i] as usize ^ (c & 0xFFF) as usize;
    h[j] as usize
}

/// Integer lattice cell (hashed range 0..4096) and offset within it for one coordinate.
#[inline]
fn lattice(x: f64) -> (usize, f64) {
    let cell = if x >= 0.0 {
        x as i32
    } else {
        (x - (1.0 - EPSILON)) as i32
    };
    (
        (cell.wrapping_sub(LATTICE_MIN) & 0xFFF) as usize,
        x - cell as f64,
    )
}

#[inline]
fn s_curve(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

/// The shared setup of the lattice noise: per-axis offsets, blend weights and the 2-D hashes of
/// the four (x, y) corners.
struct Cell {
    x0: f64,
    y0: f64,
    z0: f64,
    iz: usize,
    sx: f64,
    sy: f64,
    sz: f64,
    /// Hashes of (ix, iy), (ix+1, iy), (ix, iy+1), (ix+1, iy+1).
    h00: usize,
    h10: usize,
    h01: usize,
    h11: usize,
}

impl Cell {
    #[inline]
    fn new(t: &Tables, p: DVec3) -> Self {
        let (ix, x0) = lattice(p.x);
        let (iy, y0) = lattice(p.y);
        let (iz, z0) = lattice(p.z);
        let h2 = |a: usize, b: usize| t.hash[t.hash[a] as usize ^ b] as usize;
        Cell {
            x0,
            y0,
            z0,
            iz,
            sx: s_curve(x0),
            sy: s_curve(y0),
            sz: s_curve(z0),
            h00: h2(ix, iy),
            h10: h2(ix + 1, iy),
            h01: h2(ix, iy + 1),
            h11: h2(ix + 1, iy + 1),
        }
    }
}

/// Start of a corner's coefficient block in `Tables::coeffs`.
#[inline]
fn coeff_index(t: &Tables, h: usize, z: usize) -> usize {
    ((t.hash[h ^ z] & 0xFF) as usize) * 2
}

/// One corner's weighted linear function.
#[inline]
fn corner(c: &[f64], m: usize, w: f64, x: f64, y: f64, z: f64) -> f64 {
    w * (c[m + 1] + c[m + 2] * x + c[m + 4] * y + c[m + 6] * z)
}

/// The raw lattice noise, about [-1.05, 0.99], before a generator maps it.
fn lattice_noise(p: DVec3) -> f64 {
    let t = tables();
    let k = Cell::new(t, p);
    let c = &t.coeffs;
    let (x0, y0, z0) = (k.x0, k.y0, k.z0);
    let (x1, y1, z1) = (x0 - 1.0, y0 - 1.0, z0 - 1.0);
    let (tx, ty, tz) = (1.0 - k.sx, 1.0 - k.sy, 1.0 - k.sz);
    let txty = tx * ty;
    let sxty = k.sx * ty;
    let txsy = tx * k.sy;
    let sxsy = k.sx * k.sy;
    let iz = k.iz;

    let mut sum = corner(c, coeff_index(t, k.h00, iz), txty * tz, x0, y0, z0);
    sum += corner(c, coeff_index(t, k.h10, iz), sxty * tz, x1, y0, z0);
    sum += corner(c, coeff_index(t, k.h01, iz), txsy * tz, x0, y1, z0);
    sum += corner(c, coeff_index(t, k.h11, iz), sxsy * tz, x1, y1, z0);
    sum += corner(c, coeff_index(t, k.h00, iz + 1), txty * k.sz, x0, y0, z1);
    sum += corner(c, coeff_index(t, k.h10, iz + 1), sxty * k.sz, x1, y0, z1);
    sum += corner(c, coeff_index(t, k.h01, iz + 1), txsy * k.sz, x0, y1, z1);
    sum += corner(c, coeff_index(t, k.h11, iz + 1), sxsy * k.sz, x1, y1, z1);
    sum
}

/// Perlin gradient noise (generator 3 before its remapping), about [-1, 1].
fn solid_noise(p: DVec3) -> f64 {
    let t = tables();
    let setup = |v: f64| {
        let s = v + SOLID_ROLLOVER;
        let i = s.floor() as i32;
        let b0 = (i & (SOLID_ENTRIES as i32 - 1)) as usize;
        let b1 = (b0 + 1) & (SOLID_ENTRIES - 1);
        let r0 = s - i as f64;
        (b0, b1, r0, r0 - 1.0)
    };
    let (bx0, bx1, rx0, rx1) = setup(p.x);
    let (by0, by1, ry0, ry1) = setup(p.y);
    let (bz0, bz1, rz0, rz1) = setup(p.z);
    let i = t.perm[bx0];
    let j = t.perm[bx1];
    let b00 = t.perm[i + by0];
    let b10 = t.perm[j + by0];
    let b01 = t.perm[i + by1];
    let b11 = t.perm[j + by1];
    let sx = s_curve(rx0);
    let sy = s_curve(ry0);
    let sz = s_curve(rz0);
    let at = |g: usize, x: f64, y: f64, z: f64| {
        let q = t.grads[g];
        x * q.x + y * q.y + z * q.z
    };
    let lerp = |w: f64, a: f64, b: f64| a + w * (b - a);

    let a = lerp(
        sx,
        at(b00 + bz0, rx0, ry0, rz0),
        at(b10 + bz0, rx1, ry0, rz0),
    );
    let b = lerp(
        sx,
        at(b01 + bz0, rx0, ry1, rz0),
        at(b11 + bz0, rx1, ry1, rz0),
    );
    let c = lerp(sy, a, b);
    let a = lerp(
        sx,
        at(b00 + bz1, rx0, ry0, rz1),
        at(b10 + bz1, rx1, ry0, rz1),
    );
    let b = lerp(
        sx,
        at(b01 + bz1, rx0, ry1, rz1),
        at(b11 + bz1, rx1, ry1, rz1),
    );
    let d = lerp(sy, a, b);
    lerp(sz, c, d)
}

/// POV-Ray 3.7's `Noise` with the default generator (2, range-corrected): in [0, 1].
pub fn noise(p: DVec3) -> f64 {
    noise_with(p, NoiseGenerator::RangeCorrected)
}

/// POV-Ray 3.7's `Noise` with a chosen generator: in [0, 1].
pub fn noise_with(p: DVec3, generator: NoiseGenerator) -> f64 {
    let v = match generator {
        NoiseGenerator::Perlin => 0.5 * (1.59 * solid_noise(p) + 0.985),
        NoiseGenerator::RangeCorrected => (lattice_noise(p) + 1.05242) * 0.48985582,
        NoiseGenerator::Original => lattice_noise(p) + 0.5,
    };
    v.clamp(0.0, 1.0)
}

/// POV-Ray 3.7's `DNoise`: a vector-valued lattice noise, each component about [-1, 1]. It is the
/// same for every generator.
pub fn dnoise(p: DVec3) -> DVec3 {
    let t = tables();
    let k = Cell::new(t, p);
    let c = &t.coeffs;
    let (x0, y0, z0) = (k.x0, k.y0, k.z0);
    let (x1, y1, z1) = (x0 - 1.0, y0 - 1.0, z0 - 1.0);
    let (tx, ty, tz) = (1.0 - k.sx, 1.0 - k.sy, 1.0 - k.sz);
    let txty = tx * ty;
    let sxty = k.sx * ty;
    let txsy = tx * k.sy;
    let sxsy = k.sx * k.sy;
    let iz = k.iz;

    // Each corner feeds three consecutive coefficient blocks, one per component; the corners are
    // summed in POV-Ray's order so the rounding matches.
    let corners = [
        (k.h00, iz, txty * tz, x0, y0, z0),
        (k.h10, iz, sxty * tz, x1, y0, z0),
        (k.h11, iz, sxsy * tz, x1, y1, z0),
        (k.h01, iz, txsy * tz, x0, y1, z0),
        (k.h01, iz + 1, txsy * k.sz, x0, y1, z1),
        (k.h11, iz + 1, sxsy * k.sz, x1, y1, z1),
        (k.h10, iz + 1, sxty * k.sz, x1, y0, z1),
        (k.h00, iz + 1, txty * k.sz, x0, y0, z1),
    ];
    let mut r = [0.0f64; 3];
    for (n, &(h, z, w, x, y, zz)) in corners.iter().enumerate() {
        let m = coeff_index(t, h, z);
        for (axis, acc) in r.iter_mut().enumerate() {
            let v = corner(c, m + 8 * axis, w, x, y, zz);
            if n == 0 {
                *acc = v;
            } else {
                *acc += v;
            }
        }
    }
    DVec3::new(r[0], r[1], r[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rng_matches_povray_sequence() {
        // First outputs of POV-Ray's generator from seed 0: (s * 1812433253 + 12345) >> 16 & 0x7FFF.
        let mut r = PovRand::new(0);
        assert_eq!(r.next15(), 0);
        let s1: i32 = 12345;
        let s2 = s1.wrapping_mul(1_812_433_253).wrapping_add(12_345);
        assert_eq!(r.next15(), (s2 >> 16) & 0x7FFF);
    }

    #[test]
    fn hash_table_is_a_permutation() {
        let t = tables();
        let mut seen = vec![false; 4096];
        for &h in &t.hash[..4096] {
            assert!(!seen[h as usize]);
            seen[h as usize] = true;
        }
        assert_eq!(&t.hash[..4096], &t.hash[4096..]);
    }

    #[test]
    fn noise_is_in_range_and_continuous() {
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 40.0 - 20.0
        };
        for _ in 0..2000 {
            let p = DVec3::new(next(), next(), next());
            for g in [
                NoiseGenerator::Original,
                NoiseGenerator::RangeCorrected,
                NoiseGenerator::Perlin,
            ] {
                let v = noise_with(p, g);
                assert!((0.0..=1.0).contains(&v));
                let w = noise_with(p + DVec3::splat(1e-7), g);
                assert!((v - w).abs() < 1e-4, "{g:?} jumps at {p}");
            }
            let d = dnoise(p);
            assert!(d.abs().max_element() < 2.0);
        }
    }

    #[test]
    fn lattice_points_use_one_corner() {
        // At an integer point only the (ix, iy, iz) corner has weight, and its linear terms
        // vanish: the raw noise is that corner's half-coefficient.
        let t = tables();
        let p = DVec3::new(3.0, -2.0, 5.0);
        let k = Cell::new(t, p);
        let m = coeff_index(t, k.h00, k.iz);
        assert_eq!(lattice_noise(p), t.coeffs[m + 1]);
        let d = dnoise(p);
        assert_eq!(
            d,
            DVec3::new(t.coeffs[m + 1], t.coeffs[m + 9], t.coeffs[m + 17])
        );
    }

    /// Values POV-Ray 3.7 renders for `pigment { bozo noise_generator N }` (16-bit output, so
    /// accurate to about 8e-6) at three points.
    #[test]
    fn matches_povray_renders() {
        let points = [
            DVec3::new(-3.0125, 1.8625, 0.37),
            DVec3::new(1.3625, -1.0125, 0.37),
            DVec3::new(-1.0125, -2.7625, 0.37),
        ];
        let expected = [
            (
                NoiseGenerator::RangeCorrected,
                [0.791592, 0.503029, 0.517510],
            ),
            (NoiseGenerator::Original, [1.0, 0.474479, 0.504036]),
            (NoiseGenerator::Perlin, [0.404257, 0.817533, 0.624552]),
        ];
        for (g, values) in expected {
            for (p, v) in points.iter().zip(values) {
                let got = noise_with(*p, g);
                assert!((got - v).abs() < 1e-5, "{g:?} at {p}: {got} vs {v}");
            }
        }
    }
}
