//! POV-Ray 3.7's polynomial solver (polysolv.cpp `Solve_Polynomial`): closed forms up to the
//! quartic, and a Sturm sequence with bisection and regula falsi otherwise (or when asked,
//! or when the quartic's coefficients differ too much in size). Coefficients are given
//! highest power first, as POV-Ray gives them; the Sturm path only finds roots in
//! `[0, MAX_DISTANCE]`, the closed forms find all real roots.

use super::MAX_DISTANCE;

/// The highest order handled (POV-Ray 3.7, polysolv.h `MAX_ORDER`).
pub const MAX_ORDER: usize = 35;

/// Ratio of the largest to a smaller non-zero coefficient beyond which a quartic goes to the
/// Sturm solver (POV-Ray 3.7, polysolv.cpp `FUDGE_FACTOR1`).
const FUDGE_FACTOR1: f64 = 1.0e12;
/// Maximum number of iterations (polysolv.cpp `MAX_ITERATIONS`).
const MAX_ITERATIONS: usize = 50;
/// Coefficients below this are zero (polysolv.cpp `SMALL_ENOUGH`).
const SMALL_ENOUGH: f64 = 1.0e-10;
/// The relative error aimed at (polysolv.cpp `RELERROR`).
const RELERROR: f64 = 1.0e-12;
/// 2π/3 and 4π/3 (polysolv.cpp `TWO_M_PI_3`, `FOUR_M_PI_3`).
const TWO_M_PI_3: f64 = 2.094_395_102_393_195_5;
const FOUR_M_PI_3: f64 = 4.188_790_204_786_391;

/// A polynomial, lowest power first, with its order.
#[derive(Clone, Copy)]
struct Poly {
    ord: usize,
    coef: [f64; MAX_ORDER + 1],
}

impl Poly {
    const ZERO: Poly = Poly {
        ord: 0,
        coef: [0.0; MAX_ORDER + 1],
    };

    fn eval(&self, x: f64) -> f64 {
        horner(&self.coef[..=self.ord], x)
    }
}

/// `c[n] x^n + ... + c[0]` (lowest first) by Horner's rule.
fn horner(c: &[f64], x: f64) -> f64 {
    let mut v = c[c.len() - 1];
    for &a in c[..c.len() - 1].iter().rev() {
        v = v * x + a;
    }
    v
}

/// The real roots of `c[0] x^n + c[1] x^(n-1) + ... + c[n]` (`n = c.len() - 1`, at most
/// [`MAX_ORDER`]) written into `roots` (which must hold `n` values); returns how many.
/// `sturm` forces the Sturm solver for cubics and quartics; `epsilon > 0` lets a nearly-zero
/// constant term drop the order by one (POV-Ray's "root elimination"), as the torus does.
pub fn solve_polynomial(c: &[f64], roots: &mut [f64], sturm: bool, epsilon: f64) -> usize {
    let n_full = c.len() - 1;
    assert!(n_full <= MAX_ORDER, "polynomial order above {MAX_ORDER}");
    // Drop negligible leading coefficients.
    let mut i = 0;
    while c[i].abs() < SMALL_ENOUGH && i < n_full {
        i += 1;
    }
    let n = n_full - i;
    let c = &c[i..];
    match n {
        0 => 0,
        1 => {
            if c[0] != 0.0 {
                roots[0] = -c[1] / c[0];
                1
            } else {
                0
            }
        }
        2 => solve_quadratic(c, roots),
        3 => {
            if epsilon > 0.0 && c[2] != 0.0 && (c[3] / c[2]).abs() < epsilon {
                return solve_quadratic(c, roots);
            }
            if sturm {
                polysolve(3, c, roots)
            } else {
                solve_cubic(c, roots)
            }
        }
        4 => {
            if epsilon > 0.0 && c[3] != 0.0 && (c[4] / c[3]).abs() < epsilon {
                return if sturm {
                    polysolve(3, c, roots)
                } else {
                    solve_cubic(c, roots)
                };
            }
            if sturm || difficult_coeffs(&c[..5]) {
                polysolve(4, c, roots)
            } else {
                solve_quartic(c, roots)
            }
        }
        // POV-Ray 3.7 computes the order-reduced solution here too, then overwrites it with
        // the full-order one: only the latter matters.
        _ => polysolve(n, c, roots),
    }
}

/// `x[0] t² + x[1] t + x[2]` (polysolv.cpp `solve_quadratic`, including its treatment of a
/// near-zero discriminant as a double root).
fn solve_quadratic(x: &[f64], y: &mut [f64]) -> usize {
    let a = x[0];
    let mut b = -x[1];
    let mut c = x[2];
    if a == 0.0 {
        if b == 0.0 {
            return 0;
        }
        y[0] = c / b;
        return 1;
    }
    b /= a;
    c /= a;
    let d = b * b - 4.0 * c;
    if d > -SMALL_ENOUGH && d < SMALL_ENOUGH {
        y[0] = 0.5 * b;
        return 1;
    }
    if d < 0.0 {
        return 0;
    }
    let d = d.sqrt();
    y[0] = (b + d) / 2.0;
    y[1] = (b - d) / 2.0;
    2
}

/// The cubic by the trigonometric / Cardano forms (polysolv.cpp `solve_cubic`).
fn solve_cubic(x: &[f64], y: &mut [f64]) -> usize {
    let a0 = x[0];
    if a0 == 0.0 {
        return solve_quadratic(&x[1..], y);
    }
    let (a1, a2, a3) = if a0 != 1.0 {
        (x[1] / a0, x[2] / a0, x[3] / a0)
    } else {
        (x[1], x[2], x[3])
    };
    let a1_sq = a1 * a1;
    let q = (a1_sq - 3.0 * a2) / 9.0;
    let r = (a1 * (a1_sq - 4.5 * a2) + 13.5 * a3) / 27.0;
    let q3 = q * q * q;
    let r2 = r * r;
    let d = q3 - r2;
    let an = a1 / 3.0;
    if d >= 0.0 {
        let d = r / q3.sqrt();
        let theta = d.acos() / 3.0;
        let sq = -2.0 * q.sqrt();
        y[0] = sq * theta.cos() - an;
        y[1] = sq * (theta + TWO_M_PI_3).cos() - an;
        y[2] = sq * (theta + FOUR_M_PI_3).cos() - an;
        3
    } else {
        let sq = ((r2 - q3).sqrt() + r.abs()).powf(1.0 / 3.0);
        y[0] = if r < 0.0 {
            (sq + q / sq) - an
        } else {
            -(sq + q / sq) - an
        };
        1
    }
}

/// Whether the coefficients differ too much in size for the closed-form quartic
/// (polysolv.cpp `difficult_coeffs`, the default variant: note it keeps the signed value of
/// the largest coefficient).
fn difficult_coeffs(x: &[f64]) -> bool {
    let mut biggest = 0.0;
    for &v in x {
        if v.abs() > biggest {
            biggest = v;
        }
    }
    if biggest == 0.0 {
        return false;
    }
    x.iter()
        .any(|&v| v != 0.0 && (biggest / v).abs() > FUDGE_FACTOR1)
}

/// The quartic by Ferrari's method through the resolvent cubic (polysolv.cpp
/// `solve_quartic`, the default variant).
fn solve_quartic(x: &[f64], results: &mut [f64]) -> usize {
    let c0 = x[0];
    let (c1, c2, c3, c4) = if c0 != 1.0 {
        (x[1] / c0, x[2] / c0, x[3] / c0, x[4] / c0)
    } else {
        (x[1], x[2], x[3], x[4])
    };
    let c12 = c1 * c1;
    let p = -0.375 * c12 + c2;
    let q = 0.125 * c12 * c1 - 0.5 * c1 * c2 + c3;
    let r = -0.011_718_75 * c12 * c12 + 0.0625 * c12 * c2 - 0.25 * c1 * c3 + c4;
    let cubic = [1.0, -0.5 * p, -r, 0.5 * r * p - 0.125 * q * q];
    let mut roots = [0.0; 3];
    if solve_cubic(&cubic, &mut roots) == 0 {
        return 0;
    }
    let z = roots[0];
    let mut d1 = 2.0 * z - p;
    if d1 < 0.0 {
        if d1 > -SMALL_ENOUGH {
            d1 = 0.0;
        } else {
            return 0;
        }
    }
    let d2;
    if d1 < SMALL_ENOUGH {
        let t = z * z - r;
        if t < 0.0 {
            return 0;
        }
        d2 = t.sqrt();
    } else {
        d1 = d1.sqrt();
        d2 = 0.5 * q / d1;
    }
    let q1 = d1 * d1;
    let q2 = -0.25 * c1;
    let mut i = 0;
    let p = q1 - 4.0 * (z - d2);
    if p == 0.0 {
        results[i] = -0.5 * d1 - q2;
        i += 1;
    } else if p > 0.0 {
        let p = p.sqrt();
        results[i] = -0.5 * (d1 + p) + q2;
        results[i + 1] = -0.5 * (d1 - p) + q2;
        i += 2;
    }
    let p = q1 - 4.0 * (z + d2);
    if p == 0.0 {
        results[i] = 0.5 * d1 - q2;
        i += 1;
    } else if p > 0.0 {
        let p = p.sqrt();
        results[i] = 0.5 * (d1 + p) + q2;
        results[i + 1] = 0.5 * (d1 - p) + q2;
        i += 2;
    }
    i
}

/// `u mod v` into `r` for the Sturm sequence; returns the order of the remainder
/// (polysolv.cpp `modp`).
fn modp(u: &Poly, v: &Poly, r: &mut Poly) -> usize {
    *r = *u;
    let (uo, vo) = (u.ord, v.ord);
    if v.coef[vo] < 0.0 {
        let mut k = uo as isize - vo as isize - 1;
        while k >= 0 {
            r.coef[k as usize] = -r.coef[k as usize];
            k -= 2;
        }
        for k in (0..=uo - vo).rev() {
            for j in (k..vo + k).rev() {
                r.coef[j] = -r.coef[j] - r.coef[vo + k] * v.coef[j - k];
            }
        }
    } else {
        for k in (0..=uo - vo).rev() {
            for j in (k..vo + k).rev() {
                r.coef[j] -= r.coef[vo + k] * v.coef[j - k];
            }
        }
    }
    let mut k = vo as isize - 1;
    while k >= 0 && r.coef[k as usize].abs() < SMALL_ENOUGH {
        r.coef[k as usize] = 0.0;
        k -= 1;
    }
    r.ord = if k < 0 { 0 } else { k as usize };
    r.ord
}

/// Builds the Sturm sequence of `seq[0]` (order `ord`); returns the index of its last member
/// (polysolv.cpp `buildsturm`).
fn buildsturm(ord: usize, seq: &mut [Poly]) -> usize {
    seq[0].ord = ord;
    seq[1].ord = ord - 1;
    let f = (seq[0].coef[ord] * ord as f64).abs();
    for i in 1..=ord {
        seq[1].coef[i - 1] = seq[0].coef[i] * i as f64 / f;
    }
    let mut s = 2;
    loop {
        let (head, tail) = seq.split_at_mut(s);
        if modp(&head[s - 2], &head[s - 1], &mut tail[0]) == 0 {
            break;
        }
        let p = &mut tail[0];
        let f = -p.coef[p.ord].abs();
        for c in p.coef[..=p.ord].iter_mut().rev() {
            *c /= f;
        }
        s += 1;
    }
    seq[s].coef[0] = -seq[s].coef[0];
    s
}

/// Sign changes of the sequence at `a` (polysolv.cpp `numchanges`).
fn numchanges(np: usize, seq: &[Poly], a: f64) -> i32 {
    let mut changes = 0;
    let mut lf = seq[0].eval(a);
    for s in &seq[1..=np] {
        let f = s.eval(a);
        if lf == 0.0 || lf * f < 0.0 {
            changes += 1;
        }
        lf = f;
    }
    changes
}

/// Regula falsi on `[a, b]` (polysolv.cpp `regula_falsa`).
fn regula_falsa(p: &Poly, mut a: f64, mut b: f64) -> Option<f64> {
    let mut fa = p.eval(a);
    let mut fb = p.eval(b);
    if fa * fb > 0.0 {
        return None;
    }
    if fa.abs() < SMALL_ENOUGH {
        return Some(a);
    }
    if fb.abs() < SMALL_ENOUGH {
        return Some(b);
    }
    let mut lfx = fa;
    for _ in 0..MAX_ITERATIONS {
        let x = (fb * a - fa * b) / (fb - fa);
        let fx = p.eval(x);
        if x.abs() > RELERROR {
            if (fx / x).abs() < RELERROR {
                return Some(x);
            }
        } else if fx.abs() < RELERROR {
            return Some(x);
        }
        if fa < 0.0 {
            if fx < 0.0 {
                a = x;
                fa = fx;
                if lfx * fx > 0.0 {
                    fb /= 2.0;
                }
            } else {
                b = x;
                fb = fx;
                if lfx * fx > 0.0 {
                    fa /= 2.0;
                }
            }
        } else if fx < 0.0 {
            b = x;
            fb = fx;
            if lfx * fx > 0.0 {
                fa /= 2.0;
            }
        } else {
            a = x;
            fa = fx;
            if lfx * fx > 0.0 {
                fb /= 2.0;
            }
        }
        if (b - a).abs() < RELERROR {
            return Some(x);
        }
        lfx = fx;
    }
    None
}

/// Whether bisection has narrowed `[lo, hi]` around `mid` enough.
fn narrow(lo: f64, hi: f64, mid: f64) -> bool {
    if mid.abs() > RELERROR {
        ((hi - lo) / mid).abs() < RELERROR
    } else {
        (hi - lo).abs() < RELERROR
    }
}

/// Isolates the roots in `[lo, hi]` by bisection on the sign changes (polysolv.cpp
/// `sbisect`).
fn sbisect(
    np: usize,
    seq: &[Poly],
    mut lo: f64,
    mut hi: f64,
    atmin: i32,
    atmax: i32,
    roots: &mut [f64],
) -> usize {
    let mut mid = lo;
    if atmin - atmax == 1 {
        if let Some(r) = regula_falsa(&seq[0], lo, hi) {
            roots[0] = r;
            return 1;
        }
        for _ in 0..MAX_ITERATIONS {
            mid = (lo + hi) / 2.0;
            let atmid = numchanges(np, seq, mid);
            // POV-Ray notes this only happens through a bug: give up on the interval.
            if atmid < atmax || atmid > atmin {
                return 0;
            }
            if narrow(lo, hi, mid) {
                roots[0] = mid;
                return 1;
            }
            if atmin - atmid == 0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        roots[0] = mid;
        return 1;
    }
    for _ in 0..MAX_ITERATIONS {
        mid = (lo + hi) / 2.0;
        let atmid = numchanges(np, seq, mid);
        if atmid < atmax || atmid > atmin {
            return 0;
        }
        if narrow(lo, hi, mid) {
            roots[0] = mid;
            return 1;
        }
        let n1 = atmin - atmid;
        let n2 = atmid - atmax;
        if n1 != 0 && n2 != 0 {
            let k1 = sbisect(np, seq, lo, mid, atmin, atmid, roots);
            let k2 = sbisect(np, seq, mid, hi, atmid, atmax, &mut roots[k1..]);
            return k1 + k2;
        }
        if n1 == 0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    roots[0] = mid;
    1
}

/// The roots in `[0, MAX_DISTANCE]` through the Sturm sequence (polysolv.cpp `polysolve`).
fn polysolve(order: usize, c: &[f64], roots: &mut [f64]) -> usize {
    let mut seq = [Poly::ZERO; MAX_ORDER + 1];
    for i in 0..=order {
        seq[0].coef[order - i] = c[i] / c[0];
    }
    let np = buildsturm(order, &mut seq);
    // POV-Ray first counts the roots over the whole line (sign changes of the leading and of
    // the constant coefficients) and stops when there are none.
    let mut at_inf = 0;
    let mut at_zero = 0;
    let mut lf = seq[0].coef[seq[0].ord];
    for s in &seq[1..=np] {
        let f = s.coef[s.ord];
        if lf == 0.0 || lf * f < 0.0 {
            at_inf += 1;
        }
        lf = f;
    }
    let mut lf = seq[0].coef[0];
    for s in &seq[1..=np] {
        let f = s.coef[0];
        if lf == 0.0 || lf * f < 0.0 {
            at_zero += 1;
        }
        lf = f;
    }
    if at_zero - at_inf == 0 {
        return 0;
    }
    let atmin = numchanges(np, &seq, 0.0);
    let atmax = numchanges(np, &seq, MAX_DISTANCE);
    if atmin - atmax == 0 {
        return 0;
    }
    sbisect(np, &seq, 0.0, MAX_DISTANCE, atmin, atmax, roots)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(mut v: Vec<f64>) -> Vec<f64> {
        v.sort_by(f64::total_cmp);
        v
    }

    fn solve(c: &[f64], sturm: bool) -> Vec<f64> {
        let mut r = [0.0; MAX_ORDER];
        let n = solve_polynomial(c, &mut r, sturm, 0.0);
        sorted(r[..n].to_vec())
    }

    fn assert_roots(got: &[f64], want: &[f64]) {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-7, "{got:?} vs {want:?}");
        }
    }

    #[test]
    fn low_orders() {
        assert_roots(&solve(&[2.0, -4.0], false), &[2.0]);
        // (t - 1)(t - 3)
        assert_roots(&solve(&[1.0, -4.0, 3.0], false), &[1.0, 3.0]);
        assert_roots(&solve(&[1.0, 0.0, 1.0], false), &[]);
        // (t - 1)(t - 2)(t - 3)
        assert_roots(&solve(&[1.0, -6.0, 11.0, -6.0], false), &[1.0, 2.0, 3.0]);
        assert_roots(&solve(&[1.0, -6.0, 11.0, -6.0], true), &[1.0, 2.0, 3.0]);
        // t³ - 8: one real root.
        assert_roots(&solve(&[1.0, 0.0, 0.0, -8.0], false), &[2.0]);
    }

    #[test]
    fn quartic_both_ways() {
        // (t - 1)(t - 2)(t - 4)(t - 5) = t⁴ - 12t³ + 49t² - 78t + 40
        let c = [1.0, -12.0, 49.0, -78.0, 40.0];
        assert_roots(&solve(&c, false), &[1.0, 2.0, 4.0, 5.0]);
        assert_roots(&solve(&c, true), &[1.0, 2.0, 4.0, 5.0]);
        // (t² + 1)(t - 1)(t - 3): two real roots.
        let c = [1.0, -4.0, 4.0, -4.0, 3.0];
        assert_roots(&solve(&c, false), &[1.0, 3.0]);
        assert_roots(&solve(&c, true), &[1.0, 3.0]);
    }

    #[test]
    fn sturm_sees_only_positive_roots() {
        // (t + 1)(t - 2)(t - 3)(t + 4)
        let c = [1.0, 0.0, -15.0, 10.0, 24.0];
        assert_roots(&solve(&c, true), &[2.0, 3.0]);
        assert_roots(&solve(&c, false), &[-4.0, -1.0, 2.0, 3.0]);
        // A sixth order: (t-1)(t-2)(t-3)(t-4)(t-5)(t-6)
        let c = [1.0, -21.0, 175.0, -735.0, 1624.0, -1764.0, 720.0];
        assert_roots(&solve(&c, false), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }

    #[test]
    fn leading_zeros_drop_the_order() {
        assert_roots(&solve(&[0.0, 0.0, 1.0, -4.0, 3.0], false), &[1.0, 3.0]);
    }
}
