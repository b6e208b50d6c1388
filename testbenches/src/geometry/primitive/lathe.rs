//! `lathe` (POV-Ray 3.7, lathe.cpp, and the checks of parse.cpp `Parse_Lathe`): a 2D spline
//! `(radius, height)` rotated about the y axis. Each segment gives a polynomial of order 2, 4
//! or 6 in the segment's parameter, solved by POV-Ray's solver; the inside test counts
//! crossings of the profile. There are no caps.

use super::super::solver::solve_polynomial;
use super::super::{Aabb, Ray, BOUND_HUGE, EPSILON, MAX_DISTANCE};
use super::spline::{segment, BoundingCylinders, Cubic};
use super::{GeometryError, SplineKind};
use glam::{DVec2, DVec3};

/// Minimal intersection depth (POV-Ray 3.7, lathe.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-4;

#[derive(Clone, Copy, Debug)]
struct Segment {
    cubic: Cubic,
    /// Radius and height range.
    lo: DVec2,
    hi: DVec2,
}

#[derive(Clone, Debug)]
pub struct Lathe {
    spline: SplineKind,
    segments: Vec<Segment>,
    cylinders: BoundingCylinders,
    radius1: f64,
    radius2: f64,
    height1: f64,
    height2: f64,
    sturm: bool,
}

impl Lathe {
    pub fn new(spline: SplineKind, points: &[DVec2], sturm: bool) -> Result<Self, GeometryError> {
        let n = points.len();
        let enough = match spline {
            SplineKind::Linear => n >= 2,
            SplineKind::Quadratic => n >= 3,
            SplineKind::Cubic => n >= 4,
            SplineKind::Bezier => n >= 4 && n & 3 == 0,
        };
        if !enough {
            return Err(GeometryError::LathePoints(spline));
        }
        if n > 2 && points[1..n - 1].iter().any(|p| p.x < 0.0) {
            return Err(GeometryError::LathePoint);
        }
        let count = match spline {
            SplineKind::Linear => n - 1,
            SplineKind::Quadratic => n - 2,
            SplineKind::Cubic => n - 3,
            SplineKind::Bezier => n / 4,
        };
        let step = if spline == SplineKind::Bezier { 4 } else { 1 };
        let mut lo = DVec2::splat(BOUND_HUGE);
        let mut hi = DVec2::splat(-BOUND_HUGE);
        let segments: Vec<Segment> = (0..count)
            .map(|s| {
                let (cubic, smin, smax) = segment(spline, points, s * step, false);
                lo = lo.min(smin);
                hi = hi.max(smax);
                Segment {
                    cubic,
                    lo: smin,
                    hi: smax,
                }
            })
            .collect();
        let shells: Vec<_> = segments
            .iter()
            .map(|s| (s.lo.x, s.hi.x, s.lo.y, s.hi.y))
            .collect();
        Ok(Lathe {
            spline,
            cylinders: BoundingCylinders::new(&shells),
            segments,
            radius1: lo.x,
            radius2: hi.x,
            height1: lo.y,
            height2: hi.y,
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
        let dylen = d.y * len;
        if (d.y >= 0.0 && p.y > self.height2)
            || (d.y <= 0.0 && p.y < self.height1)
            || (d.x >= 0.0 && p.x > self.radius2)
            || (d.x <= 0.0 && p.x < -self.radius2)
        {
            return;
        }
        let r = d.x * d.x + d.z * d.z;
        let mut r0 = (p.x * d.z - p.z * d.x).abs();
        if r > 0.0 {
            r0 /= r.sqrt();
        }
        if r0 > self.radius2 {
            return;
        }
        let m = d.x * p.x + d.z * p.z;
        let dy2 = d.y * d.y;
        let pr2 = p.x * p.x + p.z * p.z;
        let mut tested = Vec::new();
        self.cylinders.segments_hit(p, d, &mut tested);
        for (index, s) in self.segments.iter().enumerate() {
            if !tested[index] {
                continue;
            }
            let e = &s.cubic;
            let (a, b, c, dd) = (e.a, e.b, e.c, e.d);
            let dyp = dd.y - p.y;
            let last = dyp * (dyp * r + 2.0 * d.y * m) + dy2 * (pr2 - dd.x * dd.x);
            let lin = 2.0 * (c.y * (dyp * r + d.y * m) - c.x * dd.x * dy2);
            let mut y = [0.0; 6];
            let n = match self.spline {
                SplineKind::Linear => {
                    let x = [c.y * c.y * r - c.x * c.x * dy2, lin, last];
                    solve_polynomial(&x, &mut y, false, 0.0)
                }
                SplineKind::Quadratic => {
                    let x = [
                        b.y * b.y * r - b.x * b.x * dy2,
                        2.0 * (b.y * c.y * r - b.x * c.x * dy2),
                        r * (2.0 * b.y * dyp + c.y * c.y) + 2.0 * b.y * d.y * m
                            - (2.0 * b.x * dd.x + c.x * c.x) * dy2,
                        lin,
                        last,
                    ];
                    solve_polynomial(&x, &mut y, self.sturm, 0.0)
                }
                SplineKind::Cubic | SplineKind::Bezier => {
                    let x = [
                        a.y * a.y * r - a.x * a.x * dy2,
                        2.0 * (a.y * b.y * r - a.x * b.x * dy2),
                        (2.0 * a.y * c.y + b.y * b.y) * r - (2.0 * a.x * c.x + b.x * b.x) * dy2,
                        2.0 * ((a.y * dd.y + b.y * c.y - a.y * p.y) * r + a.y * d.y * m
                            - (a.x * dd.x + b.x * c.x) * dy2),
                        (2.0 * b.y * dyp + c.y * c.y) * r + 2.0 * b.y * d.y * m
                            - (2.0 * b.x * dd.x + c.x * c.x) * dy2,
                        lin,
                        last,
                    ];
                    solve_polynomial(&x, &mut y, self.sturm, 0.0)
                }
            };
            for &w in y[..n].iter().rev() {
                if !(0.0..=1.0).contains(&w) {
                    continue;
                }
                if d.y.abs() > EPSILON {
                    let k = e.y(w) - p.y;
                    self.hit(ray, k / dylen, index, w, emit);
                } else {
                    // A horizontal ray: the circle of the profile's radius at that height.
                    let k = e.x(w);
                    let mut y2 = [0.0; 2];
                    let n2 = solve_polynomial(&[r, 2.0 * m, pr2 - k * k], &mut y2, false, 0.0);
                    for &k in y2[..n2].iter().rev() {
                        self.hit(ray, k / len, index, w, emit);
                    }
                }
            }
        }
    }

    /// lathe.cpp `test_hit` and `Normal`.
    fn hit(&self, ray: &Ray, t: f64, index: usize, w: f64, emit: &mut impl FnMut(f64, DVec3)) {
        if t > DEPTH_TOLERANCE && t < MAX_DISTANCE {
            let q = ray.at(t);
            let r2 = q.x * q.x + q.z * q.z;
            let normal = if r2 > EPSILON {
                let r = r2.sqrt();
                let tan = self.segments[index].cubic.tangent(w);
                DVec3::new(tan.y * q.x, -tan.x * r, tan.y * q.z)
            } else {
                DVec3::Y
            };
            emit(t, normal);
        }
    }

    pub fn inside(&self, p: DVec3) -> bool {
        if p.y < self.height1 || p.y > self.height2 {
            return false;
        }
        let r = (p.x * p.x + p.z * p.z).sqrt();
        if r < self.radius1 || r > self.radius2 {
            return false;
        }
        let mut crossings = 0;
        for s in &self.segments {
            if p.y >= s.lo.y - EPSILON && p.y <= s.hi.y + EPSILON {
                let e = &s.cubic;
                let mut y = [0.0; 3];
                let n =
                    solve_polynomial(&[e.a.y, e.b.y, e.c.y, e.d.y - p.y], &mut y, self.sturm, 0.0);
                for &w in y[..n].iter().rev() {
                    if (0.0..=1.0).contains(&w) && e.x(w) - r >= 0.0 {
                        crossings += 1;
                    }
                }
            }
        }
        crossings & 1 == 1
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::{Ray, Solid};
    use super::super::test_util::*;
    use super::super::{Primitive, SplineKind};
    use glam::{DVec2, DVec3};
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    #[test]
    fn linear_cylinder_profile_is_a_cylinder() {
        let seed = 0x5eed_0301_u64;
        let mut rng = Pcg64::seed_from_u64(seed);
        // The closed profile of a cylinder of radius 1 from y = -1 to y = 2.
        let points = vec![
            DVec2::new(0.0, -1.0),
            DVec2::new(1.0, -1.0),
            DVec2::new(1.0, 2.0),
            DVec2::new(0.0, 2.0),
        ];
        let cylinder = Solid::primitive(Primitive::Cylinder {
            base: DVec3::new(0.0, -1.0, 0.0),
            cap: DVec3::new(0.0, 2.0, 0.0),
            radius: 1.0,
            open: false,
        })
        .unwrap();
        for sturm in [false, true] {
            let lathe = Solid::primitive(Primitive::Lathe {
                spline: SplineKind::Linear,
                points: points.clone(),
                sturm,
            })
            .unwrap();
            let mut compared = 0;
            for case in 0..400 {
                let (r, target) = ray_toward_unit_shape(&mut rng, -4.0..5.0);
                let a = hits_of(&lathe, &r);
                let want = hits_of(&cylinder, &r);
                let rim = want.iter().any(|h| {
                    let q = h.point;
                    let rr = (q.x * q.x + q.z * q.z).sqrt();
                    (rr - 1.0).abs() < 1e-6
                        && ((q.y + 1.0).abs() < 1e-6 || (q.y - 2.0).abs() < 1e-6)
                });
                if rim {
                    continue;
                }
                compared += 1;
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
                    let (m, n) = (x.normal, y.normal);
                    assert!(
                        (m - n).length() < 1e-7 || (m + n).length() < 1e-7,
                        "seed {seed:#x} case {case}: {m:?} vs {n:?}"
                    );
                }
                let q = target * 0.97;
                let rr = (q.x * q.x + q.z * q.z).sqrt();
                if (rr - 1.0).abs() > 1e-6 && (q.y + 1.0).abs() > 1e-6 && (q.y - 2.0).abs() > 1e-6 {
                    assert_eq!(lathe.inside(q), cylinder.inside(q), "seed {seed:#x} {q:?}");
                }
            }
            assert!(compared > 300);
        }
    }

    #[test]
    fn spline_lathes() {
        // A quadratic spline through points of a circle's quarter, and a Bézier one: hits
        // lie on the surface of revolution of the profile, inside changes at each hit.
        for spline in [SplineKind::Quadratic, SplineKind::Cubic, SplineKind::Bezier] {
            let points: Vec<DVec2> = match spline {
                SplineKind::Bezier => vec![
                    DVec2::new(0.0, -1.0),
                    DVec2::new(1.5, -1.0),
                    DVec2::new(1.5, 1.0),
                    DVec2::new(0.0, 1.0),
                ],
                // Through seven points of a half circle, with one control point before (and
                // for the cubic one after) them.
                _ => {
                    let last = if spline == SplineKind::Cubic { 8 } else { 7 };
                    (0..=last)
                        .map(|i| {
                            let a = std::f64::consts::PI * (i as f64 - 4.0) / 6.0;
                            DVec2::new(if a.cos() < 1e-9 { 0.0 } else { a.cos() }, a.sin())
                        })
                        .collect()
                }
            };
            let lathe = Solid::primitive(Primitive::Lathe {
                spline,
                points,
                sturm: false,
            })
            .unwrap();
            let r = Ray::new(DVec3::new(-5.0, 0.1, 0.2), DVec3::X);
            let h = hits_of(&lathe, &r);
            assert_eq!(h.len(), 2, "{spline:?}: {h:?}");
            for hit in &h {
                assert!(lathe.inside(r.at(hit.t - 1e-4)) != lathe.inside(r.at(hit.t + 1e-4)));
                // The normal points away from the axis.
                assert!(hit.normal.x * hit.point.x > 0.0, "{spline:?}: {hit:?}");
            }
            assert!(lathe.inside(DVec3::new(0.0, 0.1, 0.0)), "{spline:?}");
        }
    }

    #[test]
    fn errors() {
        let bad = Primitive::Lathe {
            spline: SplineKind::Bezier,
            points: vec![DVec2::ZERO; 5],
            sturm: false,
        };
        assert_eq!(
            super::super::Shape::new(bad).unwrap_err().to_string(),
            "Lathe with Bezier splines must have four points per segment."
        );
        let bad = Primitive::Lathe {
            spline: SplineKind::Linear,
            points: vec![DVec2::ZERO, DVec2::new(-1.0, 1.0), DVec2::new(1.0, 2.0)],
            sturm: false,
        };
        assert_eq!(
            super::super::Shape::new(bad).unwrap_err().to_string(),
            "Incorrect point in lathe."
        );
    }
}
