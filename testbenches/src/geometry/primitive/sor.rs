//! `sor` (POV-Ray 3.7, sor.cpp, and the checks of parse.cpp `Parse_Sor`): a surface of
//! revolution about the y axis whose squared radius is a cubic in the height on each
//! segment (`r² = A h³ + B h² + C h + D`), interpolating the points with the slopes of their
//! neighbours. A ray gives a cubic in the ray parameter per segment. Closed unless `open`:
//! flat caps at the lowest and highest height.

use super::super::solver::solve_polynomial;
use super::super::{Aabb, Ray, BOUND_HUGE, EPSILON, MAX_DISTANCE};
use super::spline::BoundingCylinders;
use super::GeometryError;
use glam::{DVec2, DVec3};

/// Minimal intersection depth (POV-Ray 3.7, sor.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-4;

#[derive(Clone, Copy, Debug)]
struct Segment {
    /// `A, B, C, D` of `r²(h)`.
    k: [f64; 4],
    r1: f64,
    r2: f64,
    h1: f64,
    h2: f64,
}

impl Segment {
    fn r2_at(&self, h: f64) -> f64 {
        let [a, b, c, d] = self.k;
        h * (h * (h * a + b) + c) + d
    }
}

#[derive(Clone, Debug)]
pub struct Sor {
    segments: Vec<Segment>,
    cylinders: BoundingCylinders,
    radius2: f64,
    height1: f64,
    height2: f64,
    base_radius_squared: f64,
    cap_radius_squared: f64,
    closed: bool,
    sturm: bool,
}

impl Sor {
    pub fn new(points: &[DVec2], open: bool, sturm: bool) -> Result<Self, GeometryError> {
        let n = points.len();
        if n < 4 {
            return Err(GeometryError::SorTooFewPoints);
        }
        for i in 0..n {
            if points[i].x < 0.0 || (i > 1 && i < n - 1 && points[i].y <= points[i - 1].y) {
                return Err(GeometryError::SorPoint);
            }
        }
        let p = points;
        let mut segments = Vec::with_capacity(n - 3);
        let mut xmax = -BOUND_HUGE;
        let (mut ymin, mut ymax) = (BOUND_HUGE, -BOUND_HUGE);
        for i in 0..n - 3 {
            if (p[i + 2].y - p[i].y).abs() < EPSILON || (p[i + 3].y - p[i + 1].y).abs() < EPSILON {
                return Err(GeometryError::SorPoint);
            }
            // The squared radii at both ends and their slopes from the neighbours.
            let k = [
                p[i + 1].x * p[i + 1].x,
                p[i + 2].x * p[i + 2].x,
                (p[i + 2].x - p[i].x) / (p[i + 2].y - p[i].y) * (2.0 * p[i + 1].x),
                (p[i + 3].x - p[i + 1].x) / (p[i + 3].y - p[i + 1].y) * (2.0 * p[i + 2].x),
            ];
            let row = |w: f64| [w * w * w, w * w, w, 1.0];
            let slope = |w: f64| [3.0 * w * w, 2.0 * w, 1.0, 0.0];
            let rows = [
                row(p[i + 1].y),
                row(p[i + 2].y),
                slope(p[i + 1].y),
                slope(p[i + 2].y),
            ];
            let inv = inverse(&rows);
            let c = inv.map(|r| r[0] * k[0] + r[1] * k[1] + r[2] * k[2] + r[3] * k[3]);
            let mut coef = c;
            for v in &mut coef {
                if v.abs() < EPSILON {
                    *v = 0.0;
                }
            }
            let (y0, y1) = (p[i + 1].y, p[i + 2].y);
            let mut x = [p[i + 1].x, p[i + 2].x, p[i + 1].x, p[i + 2].x];
            let mut r = [0.0; 2];
            let [a, b, cc, _] = coef;
            let nr = solve_polynomial(&[3.0 * a, 2.0 * b, cc], &mut r, false, 0.0);
            let mut seg = Segment {
                k: coef,
                r1: 0.0,
                r2: 0.0,
                h1: y0,
                h2: y1,
            };
            for j in (0..nr).rev() {
                if r[j] >= y0 && r[j] <= y1 {
                    x[j] = seg.r2_at(r[j]).sqrt();
                }
            }
            seg.r1 = x[0].min(x[1]).min(x[2].min(x[3]));
            seg.r2 = x[0].max(x[1]).max(x[2].max(x[3]));
            xmax = xmax.max(seg.r2);
            ymin = ymin.min(y0);
            ymax = ymax.max(y1);
            segments.push(seg);
        }
        let last = segments[segments.len() - 1];
        let cap = last.r2_at(last.h2).max(0.0);
        let base = segments[0].r2_at(segments[0].h1).max(0.0);
        let shells: Vec<_> = segments.iter().map(|s| (s.r1, s.r2, s.h1, s.h2)).collect();
        Ok(Sor {
            cylinders: BoundingCylinders::new(&shells),
            segments,
            radius2: xmax,
            height1: ymin,
            height2: ymax,
            base_radius_squared: base,
            cap_radius_squared: cap,
            closed: !open,
            sturm,
        })
    }

    pub fn bounds(&self) -> Aabb {
        let r = self.radius2;
        Aabb::new(
            DVec3::new(-r, self.height1, -r),
            DVec3::new(r, self.height2, r),
        )
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        let len = ray.dir.length();
        let d = ray.dir / len;
        let p = ray.origin;
        if (d.y >= 0.0 && p.y > self.height2)
            || (d.y <= 0.0 && p.y < self.height1)
            || (d.x >= 0.0 && p.x > self.radius2)
            || (d.x <= 0.0 && p.x < -self.radius2)
        {
            return;
        }
        // sor.cpp keeps the sign of this distance to the axis.
        let a = d.x * d.x + d.z * d.z;
        let mut r0 = p.x * d.z - p.z * d.x;
        if a > 0.0 {
            r0 /= a.sqrt();
        }
        if r0 > self.radius2 {
            return;
        }
        let mut hit = |t: f64, normal: DVec3| {
            if t > DEPTH_TOLERANCE && t < MAX_DISTANCE {
                emit(t, normal);
            }
        };
        if self.closed && d.y.abs() > EPSILON {
            for (h, r2, n) in [
                (self.height1, self.base_radius_squared, -DVec3::Y),
                (self.height2, self.cap_radius_squared, DVec3::Y),
            ] {
                if r2 > DEPTH_TOLERANCE {
                    let k = (h - p.y) / d.y;
                    let u = p.x + k * d.x;
                    let v = p.z + k * d.z;
                    if u * u + v * v <= r2 {
                        hit(k / len, n);
                    }
                }
            }
        }
        let mut tested = Vec::new();
        self.cylinders.segments_hit(p, d, &mut tested);
        for (s, _) in self.segments.iter().zip(&tested).filter(|(_, &t)| t) {
            let [ka, kb, kc, kd] = s.k;
            let x = [
                ka * d.y * d.y * d.y,
                d.y * d.y * (3.0 * ka * p.y + kb) - a,
                d.y * (p.y * (3.0 * ka * p.y + 2.0 * kb) + kc) - 2.0 * (p.x * d.x + p.z * d.z),
                p.y * (p.y * (ka * p.y + kb) + kc) + kd - p.x * p.x - p.z * p.z,
            ];
            let mut y = [0.0; 3];
            let n = solve_polynomial(&x, &mut y, self.sturm, 0.0);
            for &k in y[..n].iter().rev() {
                let h = p.y + k * d.y;
                if h >= s.h1 && h <= s.h2 {
                    let q = p + d * k;
                    let slope = 0.5 * (q.y * (3.0 * ka * q.y + 2.0 * kb) + kc);
                    hit(k / len, DVec3::new(q.x, -slope, q.z));
                }
            }
        }
    }

    pub fn inside(&self, p: DVec3) -> bool {
        if p.y < self.height1 || p.y > self.height2 {
            return false;
        }
        let r0 = p.x * p.x + p.z * p.z;
        if r0 > self.radius2 * self.radius2 {
            return false;
        }
        // The first segment holding the height decides.
        match self.segments.iter().find(|s| p.y >= s.h1 && p.y <= s.h2) {
            Some(s) => r0 <= s.r2_at(p.y),
            None => false,
        }
    }
}

/// The inverse of a 4x4 matrix by its cofactors, each 3x3 minor expanded by the rule of
/// Sarrus, in the order of POV-Ray 3.7's matrices.cpp `MInvers` (so that the segments'
/// coefficients come out as in POV-Ray to the last bit).
fn inverse(m: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let others = |i: usize| -> [usize; 3] {
        match i {
            0 => [1, 2, 3],
            1 => [0, 2, 3],
            2 => [0, 1, 3],
            _ => [0, 1, 2],
        }
    };
    let minor = |row: usize, col: usize| {
        let [a, b, c] = others(row).map(|r| m[r]);
        let [p, q, r] = others(col);
        a[p] * b[q] * c[r] + a[q] * b[r] * c[p] + a[r] * b[p] * c[q]
            - c[p] * b[q] * a[r]
            - c[q] * b[r] * a[p]
            - c[r] * b[p] * a[q]
    };
    let det = m[0][0] * minor(0, 0) - m[0][1] * minor(0, 1) + m[0][2] * minor(0, 2)
        - m[0][3] * minor(0, 3);
    let mut out = [[0.0; 4]; 4];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            let d = minor(j, i);
            *v = if (i + j) % 2 == 0 { d / det } else { -d / det };
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::super::Solid;
    use super::super::test_util::*;
    use super::super::Primitive;
    use glam::{DVec2, DVec3};
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    #[test]
    fn constant_radius_is_a_cylinder() {
        let seed = 0x5eed_0401_u64;
        let mut rng = Pcg64::seed_from_u64(seed);
        let points: Vec<DVec2> = [-2.0, -1.0, 0.5, 2.0, 3.0]
            .iter()
            .map(|&y| DVec2::new(1.0, y))
            .collect();
        let sor = Solid::primitive(Primitive::Sor {
            points,
            open: false,
            sturm: false,
        })
        .unwrap();
        let cylinder = Solid::primitive(Primitive::Cylinder {
            base: DVec3::new(0.0, -1.0, 0.0),
            cap: DVec3::new(0.0, 2.0, 0.0),
            radius: 1.0,
            open: false,
        })
        .unwrap();
        for case in 0..400 {
            let (r, target) = ray_toward_unit_shape(&mut rng, -4.0..5.0);
            let a = hits_of(&sor, &r);
            let want = hits_of(&cylinder, &r);
            let rim = want.iter().any(|h| {
                let q = h.point;
                let rr = (q.x * q.x + q.z * q.z).sqrt();
                (rr - 1.0).abs() < 1e-6 && ((q.y + 1.0).abs() < 1e-6 || (q.y - 2.0).abs() < 1e-6)
            });
            if rim {
                continue;
            }
            assert_eq!(
                a.len(),
                want.len(),
                "seed {seed:#x} case {case}: {a:?} vs {want:?}"
            );
            for (x, y) in a.iter().zip(&want) {
                assert!(
                    (x.t - y.t).abs() < 1e-7,
                    "seed {seed:#x} case {case}: {} vs {}",
                    x.t,
                    y.t
                );
                assert!(
                    (x.normal - y.normal).length() < 1e-7,
                    "seed {seed:#x} case {case}: {x:?} vs {y:?}"
                );
            }
            let q = target * 0.97;
            let rr = (q.x * q.x + q.z * q.z).sqrt();
            if (rr - 1.0).abs() > 1e-6 && (q.y + 1.0).abs() > 1e-6 && (q.y - 2.0).abs() > 1e-6 {
                assert_eq!(sor.inside(q), cylinder.inside(q), "seed {seed:#x} {q:?}");
            }
        }
    }

    #[test]
    fn a_cone_profile_and_open() {
        // Radius growing linearly with height, r = y, from y = 1 to 2 (r² is then exact).
        let points: Vec<DVec2> = [0.5, 1.0, 1.5, 2.0, 2.5]
            .iter()
            .map(|&y| DVec2::new(y, y))
            .collect();
        let sor = Primitive::Sor {
            points: points.clone(),
            open: true,
            sturm: true,
        };
        let h = hits(sor, DVec3::new(-5.0, 1.25, 0.0), DVec3::X);
        assert_eq!(h.len(), 2);
        near(h[0].t, 3.75);
        near(h[1].t, 6.25);
        close(h[0].normal, DVec3::new(-1.0, -1.0, 0.0).normalize());
        // Open: nothing down the axis; closed: both caps.
        let open = Primitive::Sor {
            points: points.clone(),
            open: true,
            sturm: false,
        };
        assert!(hits(open, DVec3::new(0.0, 5.0, 0.0), -DVec3::Y).is_empty());
        let shut = Primitive::Sor {
            points,
            open: false,
            sturm: false,
        };
        let h = hits(shut, DVec3::new(0.0, 5.0, 0.0), -DVec3::Y);
        assert_eq!(h.len(), 2);
        near(h[0].t, 3.0);
        close(h[0].normal, DVec3::Y);
        close(h[1].normal, -DVec3::Y);
    }
}
