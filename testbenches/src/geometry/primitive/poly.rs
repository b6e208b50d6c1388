//! `poly`, `cubic` and `quartic` (POV-Ray 3.7, poly.cpp): an implicit polynomial surface of
//! order 2 to 35 in x, y and z. The ray is put into the polynomial, which gives a polynomial
//! in the ray parameter solved by POV-Ray's solver (order 2 by POV-Ray's own quadratic
//! formula). The coefficients are in POV-Ray's order: the powers of x falling from the order,
//! for each those of y, for each those of z (`x⁴, x³y, x³z, x³, x²y², ...` for a quartic).

use super::super::solver::{solve_polynomial, MAX_ORDER};
use super::super::{Ray, MAX_DISTANCE};
use glam::DVec3;

/// Minimal intersection depth (POV-Ray 3.7, poly.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-4;
/// A point is inside where the polynomial is below this (poly.cpp `INSIDE_TOLERANCE`).
const INSIDE_TOLERANCE: f64 = 1.0e-4;
/// Order reduction tolerance handed to the solver (poly.cpp `ROOT_TOLERANCE`).
const ROOT_TOLERANCE: f64 = 1.0e-4;
/// Quadratic coefficients below this are zero (poly.cpp `COEFF_LIMIT`).
const COEFF_LIMIT: f64 = 1.0e-20;

/// The number of coefficients of a polynomial of `order` in three variables.
pub fn term_count(order: usize) -> usize {
    (order + 1) * (order + 2) * (order + 3) / 6
}

/// Binomial coefficients up to `MAX_ORDER` (Pascal's triangle).
const BINOMIALS: [[u64; MAX_ORDER + 1]; MAX_ORDER + 1] = {
    let mut t = [[0u64; MAX_ORDER + 1]; MAX_ORDER + 1];
    let mut n = 0;
    while n <= MAX_ORDER {
        t[n][0] = 1;
        let mut k = 1;
        while k <= n {
            t[n][k] = t[n - 1][k - 1] + t[n - 1][k];
            k += 1;
        }
        n += 1;
    }
    t
};

fn binomial(n: usize, k: usize) -> f64 {
    BINOMIALS[n][k] as f64
}

#[derive(Clone, Debug)]
pub struct Poly {
    order: usize,
    coeffs: Vec<f64>,
    sturm: bool,
}

impl Poly {
    /// `coeffs` must hold [`term_count`]`(order)` values, `order` in `2..=MAX_ORDER`.
    pub fn new(order: usize, coeffs: &[f64], sturm: bool) -> Self {
        Self {
            order,
            coeffs: coeffs.to_vec(),
            sturm,
        }
    }

    /// Each term's coefficient with its powers of x, y and z, in POV-Ray's order.
    fn terms(&self) -> impl Iterator<Item = (f64, usize, usize, usize)> + '_ {
        let n = self.order;
        (0..=n)
            .rev()
            .flat_map(move |i| {
                (0..=n - i)
                    .rev()
                    .flat_map(move |j| (0..=n - i - j).rev().map(move |k| (i, j, k)))
            })
            .zip(self.coeffs.iter())
            .map(|((i, j, k), &c)| (c, i, j, k))
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        let len = ray.dir.length();
        let d = ray.dir / len;
        let p = ray.origin;
        let mut depths = [0.0; MAX_ORDER];
        let n = if self.order == 2 {
            self.quadratic_depths(p, d, &mut depths)
        } else {
            self.depths(p, d, &mut depths)
        };
        for i in 0..n {
            let depth = depths[i];
            // poly.cpp skips a root equal to an earlier one.
            if depth > DEPTH_TOLERANCE && depth < MAX_DISTANCE && !depths[..i].contains(&depth) {
                emit(depth / len, self.gradient(p + d * depth));
            }
        }
    }

    /// The roots along a unit-direction ray for order 3 and up (poly.cpp `intersect`).
    fn depths(&self, p: DVec3, d: DVec3, out: &mut [f64; MAX_ORDER]) -> usize {
        let n = self.order;
        let pw = |v: f64| {
            let mut a = [1.0; MAX_ORDER + 1];
            for i in 1..=n {
                a[i] = a[i - 1] * v;
            }
            a
        };
        let (px, py, pz) = (pw(p.x), pw(p.y), pw(p.z));
        let (dx, dy, dz) = (pw(d.x), pw(d.y), pw(d.z));
        // eqn[h]: the coefficient of t^(order - h).
        let mut eqn = [0.0; MAX_ORDER + 1];
        let expand = |e: usize, pv: &[f64; MAX_ORDER + 1], dv: &[f64; MAX_ORDER + 1]| {
            let mut t = [0.0; MAX_ORDER + 1];
            for h in 0..=e {
                t[h] = binomial(e, h) * dv[e - h] * pv[h];
            }
            t
        };
        for (c, i, j, k) in self.terms() {
            if c == 0.0 {
                continue;
            }
            let tx = expand(i, &px, &dx);
            let ty = expand(j, &py, &dy);
            let tz = expand(k, &pz, &dz);
            let offset = n - (i + j + k);
            for (i1, &a) in tx[..=i].iter().enumerate() {
                for (j1, &b) in ty[..=j].iter().enumerate() {
                    for (k1, &e) in tz[..=k].iter().enumerate() {
                        eqn[offset + i1 + j1 + k1] += c * a * b * e;
                    }
                }
            }
        }
        let first = eqn[..=n].iter().position(|&v| v != 0.0).unwrap_or(n + 1);
        if first + 1 >= n {
            // What is left is linear or constant: poly.cpp reports no root.
            return 0;
        }
        solve_polynomial(&eqn[first..=n], out, self.sturm, ROOT_TOLERANCE)
    }

    /// The roots for order 2 (poly.cpp `intersect_quadratic`).
    fn quadratic_depths(&self, p: DVec3, d: DVec3, out: &mut [f64; MAX_ORDER]) -> usize {
        let a = &self.coeffs;
        let (x, y, z) = (p.x, p.y, p.z);
        let (xx, yy, zz) = (d.x, d.y, d.z);
        let ac = a[0] * xx * xx
            + a[1] * xx * yy
            + a[2] * xx * zz
            + a[4] * yy * yy
            + a[5] * yy * zz
            + a[7] * zz * zz;
        let bc = 2.0 * a[0] * x * xx
            + a[1] * (x * yy + xx * y)
            + a[2] * (x * zz + xx * z)
            + a[3] * xx
            + 2.0 * a[4] * y * yy
            + a[5] * (y * zz + yy * z)
            + a[6] * yy
            + 2.0 * a[7] * z * zz
            + a[8] * zz;
        let cc = a[0] * x * x
            + a[1] * x * y
            + a[2] * x * z
            + a[3] * x
            + a[4] * y * y
            + a[5] * y * z
            + a[6] * y
            + a[7] * z * z
            + a[8] * z
            + a[9];
        if ac.abs() < COEFF_LIMIT {
            if bc.abs() < COEFF_LIMIT {
                return 0;
            }
            out[0] = -cc / bc;
            return 1;
        }
        let disc = bc * bc - 4.0 * ac * cc;
        if disc < 0.0 {
            return 0;
        }
        let s = disc.sqrt();
        out[0] = (-bc + s) / (2.0 * ac);
        out[1] = (-bc - s) / (2.0 * ac);
        2
    }

    /// The polynomial's value at `p` (poly.cpp `inside`).
    fn value(&self, p: DVec3) -> f64 {
        self.terms()
            .filter(|t| t.0 != 0.0)
            .map(|(c, i, j, k)| c * p.x.powi(i as i32) * p.y.powi(j as i32) * p.z.powi(k as i32))
            .sum()
    }

    /// The gradient (poly.cpp `normal0`/`normal1`); +x where it vanishes.
    fn gradient(&self, p: DVec3) -> DVec3 {
        let pw = |v: f64, e: usize| v.powi(e as i32);
        let mut n = DVec3::ZERO;
        for (c, i, j, k) in self.terms() {
            if c == 0.0 {
                continue;
            }
            if i >= 1 {
                n.x += i as f64 * c * pw(p.x, i - 1) * pw(p.y, j) * pw(p.z, k);
            }
            if j >= 1 {
                n.y += j as f64 * c * pw(p.x, i) * pw(p.y, j - 1) * pw(p.z, k);
            }
            if k >= 1 {
                n.z += k as f64 * c * pw(p.x, i) * pw(p.y, j) * pw(p.z, k - 1);
            }
        }
        if n.length_squared() > 0.0 {
            n
        } else {
            DVec3::X
        }
    }

    pub fn inside(&self, p: DVec3) -> bool {
        self.value(p) < INSIDE_TOLERANCE
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::{Ray, Solid};
    use super::super::test_util::*;
    use super::super::Primitive;
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    /// The coefficients of `f` (given as a list of `(coefficient, i, j, k)`) in POV-Ray's
    /// order for `order`.
    fn coefficients(order: usize, terms: &[(f64, usize, usize, usize)]) -> Vec<f64> {
        let mut out = Vec::new();
        for i in (0..=order).rev() {
            for j in (0..=order - i).rev() {
                for k in (0..=order - i - j).rev() {
                    out.push(
                        terms
                            .iter()
                            .filter(|t| (t.1, t.2, t.3) == (i, j, k))
                            .map(|t| t.0)
                            .sum(),
                    );
                }
            }
        }
        out
    }

    /// The torus `(x² + y² + z² + R² - r²)² - 4R²(x² + z²)` as a quartic.
    fn torus_quartic(big: f64, small: f64, sturm: bool) -> Primitive {
        let k = big * big - small * small;
        let f = 4.0 * big * big;
        let terms = [
            (1.0, 4, 0, 0),
            (1.0, 0, 4, 0),
            (1.0, 0, 0, 4),
            (2.0, 2, 2, 0),
            (2.0, 2, 0, 2),
            (2.0, 0, 2, 2),
            (2.0 * k - f, 2, 0, 0),
            (2.0 * k, 0, 2, 0),
            (2.0 * k - f, 0, 0, 2),
            (k * k, 0, 0, 0),
        ];
        Primitive::Poly {
            order: 4,
            coefficients: coefficients(4, &terms),
            sturm,
        }
    }

    #[test]
    fn term_order_is_povrays() {
        assert_eq!(term_count(2), 10);
        assert_eq!(term_count(3), 20);
        assert_eq!(term_count(4), 35);
        let p = Poly::new(4, &[0.0; 35], false);
        let t: Vec<_> = p.terms().map(|(_, i, j, k)| (i, j, k)).collect();
        assert_eq!(t[0], (4, 0, 0));
        assert_eq!(t[1], (3, 1, 0));
        assert_eq!(t[3], (3, 0, 0));
        assert_eq!(t[4], (2, 2, 0));
        assert_eq!(t[10], (1, 3, 0));
        assert_eq!(t[20], (0, 4, 0));
        assert_eq!(t[30], (0, 0, 4));
        assert_eq!(t[34], (0, 0, 0));
    }

    #[test]
    fn quartic_torus_matches_the_torus() {
        let seed = 0x5eed_0101_u64;
        let mut rng = Pcg64::seed_from_u64(seed);
        for sturm in [false, true] {
            let quartic = Solid::primitive(torus_quartic(2.0, 0.5, sturm)).unwrap();
            let torus = Solid::primitive(Primitive::Torus {
                major: 2.0,
                minor: 0.5,
                sturm,
            })
            .unwrap();
            let mut compared = 0;
            for case in 0..300 {
                let o = DVec3::new(
                    rng.random_range(-4.0..4.0),
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-4.0..4.0),
                );
                let target = DVec3::new(
                    rng.random_range(-2.5..2.5),
                    rng.random_range(-0.6..0.6),
                    rng.random_range(-2.5..2.5),
                );
                let r = Ray::new(o, (target - o) * rng.random_range(0.5..2.0));
                let a = hits_of(&quartic, &r);
                let b = hits_of(&torus, &r);
                // Grazing rays may see a double root differently: compare clear cases.
                let grazing = b.windows(2).any(|w| (w[1].t - w[0].t).abs() < 1e-3);
                if grazing {
                    continue;
                }
                compared += 1;
                assert_eq!(
                    a.len(),
                    b.len(),
                    "seed {seed:#x} case {case} sturm {sturm}: {a:?} vs {b:?}"
                );
                for (x, y) in a.iter().zip(&b) {
                    assert!(
                        (x.t - y.t).abs() < 1e-6,
                        "seed {seed:#x} case {case}: {} vs {}",
                        x.t,
                        y.t
                    );
                    assert!(
                        (x.normal - y.normal).length() < 1e-6,
                        "seed {seed:#x} case {case}: {:?} vs {:?}",
                        x.normal,
                        y.normal
                    );
                }
                for _ in 0..4 {
                    let q = DVec3::new(
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-3.0..3.0),
                    );
                    let rr = (q.x * q.x + q.z * q.z).sqrt() - 2.0;
                    let d = (rr * rr + q.y * q.y).sqrt() - 0.5;
                    if d.abs() > 1e-3 {
                        assert_eq!(quartic.inside(q), torus.inside(q), "seed {seed:#x} {q:?}");
                    }
                }
            }
            assert!(compared > 200);
        }
    }

    #[test]
    fn quadratic_and_cubic() {
        // Order 2: the unit sphere x² + y² + z² - 1.
        let sphere = Primitive::Poly {
            order: 2,
            coefficients: coefficients(
                2,
                &[
                    (1.0, 2, 0, 0),
                    (1.0, 0, 2, 0),
                    (1.0, 0, 0, 2),
                    (-1.0, 0, 0, 0),
                ],
            ),
            sturm: false,
        };
        let h = hits(sphere.clone(), DVec3::new(0.0, 0.0, -3.0), DVec3::Z * 2.0);
        assert_eq!(h.len(), 2);
        near(h[0].t, 1.0);
        near(h[1].t, 2.0);
        close(h[0].normal, -DVec3::Z);
        let s = Solid::primitive(sphere).unwrap();
        assert!(s.inside(DVec3::splat(0.5)) && !s.inside(DVec3::splat(0.6)));
        assert!(s.clone().inverted().inside(DVec3::splat(0.6)));
        // Order 3: the plane-cubic x³ - 1 = 0 is the plane x = 1 (with complex roots).
        for sturm in [false, true] {
            let cubic = Primitive::Poly {
                order: 3,
                coefficients: coefficients(3, &[(1.0, 3, 0, 0), (-1.0, 0, 0, 0)]),
                sturm,
            };
            let h = hits(cubic, DVec3::new(-2.0, 0.3, 0.1), DVec3::X);
            assert_eq!(h.len(), 1, "sturm {sturm}");
            assert!((h[0].t - 3.0).abs() < 1e-7);
            close(h[0].normal, DVec3::X);
        }
        // Along the ray the cubic x³ + y is linear when the ray runs along y: no hit, as in
        // POV-Ray.
        let cubic = Primitive::Poly {
            order: 3,
            coefficients: coefficients(3, &[(1.0, 3, 0, 0), (1.0, 0, 1, 0)]),
            sturm: false,
        };
        assert!(hits(cubic, DVec3::new(0.5, -3.0, 0.0), DVec3::Y).is_empty());
    }

    #[test]
    fn a_sextic() {
        // (x² + y² + z²)³ - 1: the unit sphere as a sixth-order poly.
        let mut terms = Vec::new();
        for (a, b, c, m) in [
            (6, 0, 0, 1.0),
            (0, 6, 0, 1.0),
            (0, 0, 6, 1.0),
            (4, 2, 0, 3.0),
            (4, 0, 2, 3.0),
            (2, 4, 0, 3.0),
            (0, 4, 2, 3.0),
            (2, 0, 4, 3.0),
            (0, 2, 4, 3.0),
            (2, 2, 2, 6.0),
        ] {
            terms.push((m, a, b, c));
        }
        terms.push((-1.0, 0, 0, 0));
        let p = Primitive::Poly {
            order: 6,
            coefficients: coefficients(6, &terms),
            sturm: false,
        };
        let d = DVec3::new(1.0, 0.5, -0.2).normalize();
        let h = hits(p, -d * 3.0, d);
        assert_eq!(h.len(), 2, "{h:?}");
        assert!((h[0].t - 2.0).abs() < 1e-6 && (h[1].t - 4.0).abs() < 1e-6);
        assert!((h[0].normal + d).length() < 1e-6);
    }
}
