//! `prism` (POV-Ray 3.7, prism.cpp, and the checks of parse.cpp `Parse_Prism`): a 2D spline
//! outline in the x-z plane swept along y from `height1` to `height2`, straight
//! (`linear_sweep`) or towards the origin (`conic_sweep`, where the outline is scaled by the
//! height). Hits on the sides come from the spline's equation in the ray parameter, hits on
//! the end caps from POV-Ray's crossing-count test of the outline.

use super::super::solver::solve_polynomial;
use super::super::{Aabb, Ray, BOUND_HUGE, EPSILON, MAX_DISTANCE};
use super::spline::{segment, Cubic};
use super::{GeometryError, SplineKind, Sweep};
use glam::{DVec2, DVec3};

/// Minimal intersection depth (POV-Ray 3.7, prism.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-4;
/// POV-Ray's warning for an open linear outline.
pub const CLOSING_WARNING: &str = "Linear prism not closed. Closing it.";
/// POV-Ray's warning for another open outline (the prism is then never hit).
pub const IGNORING_WARNING: &str = "Prism not closed. Ignoring it.";

#[derive(Clone, Copy, Debug)]
struct Segment {
    cubic: Cubic,
    /// The ray-test rectangle (scaled by the heights for a conic sweep).
    lo: DVec2,
    hi: DVec2,
    /// The outline's own rectangle (`u1` is not needed).
    v1: f64,
    u2: f64,
    v2: f64,
}

#[derive(Clone, Debug)]
pub struct Prism {
    sweep: Sweep,
    spline: SplineKind,
    h1: f64,
    h2: f64,
    segments: Vec<Segment>,
    /// The ray-test rectangle of the whole prism.
    lo: DVec2,
    hi: DVec2,
    /// The outline's rectangle.
    uv_lo: DVec2,
    uv_hi: DVec2,
    closed: bool,
    degenerate: bool,
    sturm: bool,
}

/// Whether two outline points coincide (POV-Ray compares each coordinate to `EPSILON`).
fn same(a: DVec2, b: DVec2) -> bool {
    (a.x - b.x).abs() < EPSILON && (a.y - b.y).abs() < EPSILON
}

impl Prism {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        sweep: Sweep,
        spline: SplineKind,
        height1: f64,
        height2: f64,
        points: &[DVec2],
        open: bool,
        sturm: bool,
        warnings: &mut Vec<&'static str>,
    ) -> Result<Self, GeometryError> {
        let (h1, h2) = if height1 > height2 {
            (height2, height1)
        } else {
            (height1, height2)
        };
        let n = points.len();
        let enough = match spline {
            SplineKind::Linear => n >= 3,
            SplineKind::Quadratic => n >= 5,
            SplineKind::Cubic => n >= 6,
            SplineKind::Bezier => n >= 4 && n & 3 == 0,
        };
        if !enough {
            return Err(GeometryError::PrismPoints(spline));
        }
        let mut pts = points.to_vec();
        let closed_outline = if spline == SplineKind::Bezier {
            // Each sub-outline's last point must be its first.
            let mut closed = true;
            let mut start = 0;
            let mut i = 4;
            while i < n {
                if !same(pts[i], pts[i - 1]) {
                    if !same(pts[i - 1], pts[start]) {
                        closed = false;
                        break;
                    }
                    start = i;
                }
                i += 4;
            }
            closed && same(pts[n - 1], pts[start])
        } else {
            // A sub-outline ends where its start point comes again (the second point for
            // quadratic and cubic splines, whose first is a control point).
            let (mut i, step) = match spline {
                SplineKind::Linear => (1, 1),
                SplineKind::Quadratic => (2, 2),
                _ => (2, 3),
            };
            let mut start = pts[i - 1];
            let mut closed = false;
            while i < n {
                closed = false;
                if same(start, pts[i]) {
                    i += step;
                    if i < n {
                        start = pts[i];
                    }
                    closed = true;
                }
                i += 1;
            }
            if !closed && spline == SplineKind::Linear {
                pts.push(start);
                warnings.push(CLOSING_WARNING);
            }
            closed || spline == SplineKind::Linear
        };
        let degenerate = !closed_outline;
        if degenerate {
            warnings.push(IGNORING_WARNING);
        }
        let mut prism = Prism {
            sweep,
            spline,
            h1,
            h2,
            segments: Vec::new(),
            lo: DVec2::ZERO,
            hi: DVec2::ZERO,
            uv_lo: DVec2::ZERO,
            uv_hi: DVec2::ZERO,
            closed: !open,
            degenerate,
            sturm,
        };
        prism.compute(&pts)?;
        Ok(prism)
    }

    /// prism.cpp `Compute_Prism`: the segments and their rectangles.
    fn compute(&mut self, p: &[DVec2]) -> Result<(), GeometryError> {
        let n = p.len();
        let needed = match self.spline {
            SplineKind::Linear => 1,
            SplineKind::Quadratic => 2,
            _ => 3,
        };
        let mut first = match self.spline {
            SplineKind::Linear => p[0],
            _ => p[1],
        };
        let mut lo = DVec2::splat(BOUND_HUGE);
        let mut hi = DVec2::splat(-BOUND_HUGE);
        let mut i = 0;
        while i + 1 < n {
            if i + needed >= n {
                return Err(GeometryError::PrismTooFewPoints);
            }
            let (cubic, smin, smax) = segment(self.spline, p, i, true);
            self.segments.push(Segment {
                cubic,
                lo: smin,
                hi: smax,
                v1: smin.y,
                u2: smax.x,
                v2: smax.y,
            });
            lo = lo.min(smin);
            hi = hi.max(smax);
            match self.spline {
                SplineKind::Linear => {
                    if same(p[i + 1], first) {
                        i += 1;
                        if i + 1 < n {
                            first = p[i + 1];
                        }
                    }
                }
                SplineKind::Quadratic => {
                    if same(p[i + 2], first) {
                        i += 2;
                        if i + 2 < n {
                            first = p[i + 2];
                        }
                    }
                }
                SplineKind::Cubic => {
                    if same(p[i + 2], first) {
                        i += 3;
                        if i + 2 < n {
                            first = p[i + 2];
                        }
                    }
                }
                SplineKind::Bezier => i += 3,
            }
            i += 1;
        }
        self.uv_lo = lo;
        self.uv_hi = hi;
        let scale = |lo: DVec2, hi: DVec2, h1: f64, h2: f64| {
            let xs = [lo.x * h1, lo.x * h2, hi.x * h1, hi.x * h2];
            let ys = [lo.y * h1, lo.y * h2, hi.y * h1, hi.y * h2];
            let mn = |v: [f64; 4]| v[0].min(v[1]).min(v[2].min(v[3]));
            let mx = |v: [f64; 4]| v[0].max(v[1]).max(v[2].max(v[3]));
            (DVec2::new(mn(xs), mn(ys)), DVec2::new(mx(xs), mx(ys)))
        };
        if self.sweep == Sweep::Conic {
            for s in &mut self.segments {
                (s.lo, s.hi) = scale(s.lo, s.hi, self.h1, self.h2);
            }
            (lo, hi) = scale(lo, hi, self.h1, self.h2);
        }
        self.lo = lo;
        self.hi = hi;
        Ok(())
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(
            DVec3::new(self.lo.x, self.h1, self.lo.y),
            DVec3::new(self.hi.x, self.h2, self.hi.y),
        )
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        if self.degenerate {
            return;
        }
        let len = ray.dir.length();
        let d = ray.dir / len;
        let p = ray.origin;
        if (d.x >= 0.0 && p.x > self.hi.x)
            || (d.x <= 0.0 && p.x < self.lo.x)
            || (d.z >= 0.0 && p.z > self.hi.y)
            || (d.z <= 0.0 && p.z < self.lo.y)
        {
            return;
        }
        let conic = self.sweep == Sweep::Conic;
        let mut hit = |k: f64, normal: DVec3| {
            let distance = k / len;
            if distance > DEPTH_TOLERANCE && distance < MAX_DISTANCE {
                emit(distance, normal);
            }
        };
        if d.y.abs() < EPSILON {
            if p.y < self.h1 || p.y > self.h2 {
                return;
            }
        } else if self.closed {
            // The cap, then the base; both get POV-Ray's +y normal.
            for h in [self.h2, self.h1] {
                if conic && h.abs() <= EPSILON {
                    continue;
                }
                let k = (h - p.y) / d.y;
                if k > DEPTH_TOLERANCE && k < MAX_DISTANCE {
                    let mut u = p.x + k * d.x;
                    let mut v = p.z + k * d.z;
                    if conic {
                        u /= h;
                        v /= h;
                    }
                    if self.in_curve(u, v) {
                        hit(k, DVec3::Y);
                    }
                }
            }
        }
        if d.x.abs() <= EPSILON && d.z.abs() <= EPSILON {
            return;
        }
        // Ray-only constants of the conic sweep.
        let k1 = p.z * d.y - p.y * d.z;
        let k2 = p.y * d.x - p.x * d.y;
        let k3 = p.x * d.z - p.z * d.x;
        for s in &self.segments {
            if (d.x >= 0.0 && p.x > s.hi.x)
                || (d.x <= 0.0 && p.x < s.lo.x)
                || (d.z >= 0.0 && p.z > s.hi.y)
                || (d.z <= 0.0 && p.z < s.lo.y)
            {
                continue;
            }
            let e = &s.cubic;
            let mut y = [0.0; 3];
            let n = if conic {
                let c = |v: DVec2| v.x * k1 + v.y * k2;
                match self.spline {
                    SplineKind::Linear => linear_root(c(e.c), c(e.d) + k3, &mut y),
                    SplineKind::Quadratic => {
                        solve_polynomial(&[c(e.b), c(e.c), c(e.d) + k3], &mut y, false, 0.0)
                    }
                    _ => solve_polynomial(
                        &[c(e.a), c(e.b), c(e.c), c(e.d) + k3],
                        &mut y,
                        self.sturm,
                        0.0,
                    ),
                }
            } else {
                let c = |v: DVec2| v.x * d.z - v.y * d.x;
                let c0 = d.z * (e.d.x - p.x) - d.x * (e.d.y - p.z);
                match self.spline {
                    SplineKind::Linear => linear_root(c(e.c), c0, &mut y),
                    SplineKind::Quadratic => {
                        solve_polynomial(&[c(e.b), c(e.c), c0], &mut y, false, 0.0)
                    }
                    _ => {
                        if test_rectangle(p, d, s.lo, s.hi) {
                            solve_polynomial(&[c(e.a), c(e.b), c(e.c), c0], &mut y, self.sturm, 0.0)
                        } else {
                            0
                        }
                    }
                }
            };
            for &w in y[..n].iter().rev() {
                if !(0.0..=1.0).contains(&w) {
                    continue;
                }
                let k = if conic {
                    let sx = e.x(w);
                    let h = d.x - sx * d.y;
                    if h.abs() > EPSILON {
                        (sx * p.y - p.x) / h
                    } else {
                        let sz = e.y(w);
                        let h = d.z - sz * d.y;
                        if h.abs() > EPSILON {
                            (sz * p.y - p.z) / h
                        } else {
                            continue;
                        }
                    }
                } else if d.x.abs() > EPSILON {
                    (e.x(w) - p.x) / d.x
                } else {
                    (e.y(w) - p.z) / d.z
                };
                let h = p.y + k * d.y;
                if h >= self.h1 && h <= self.h2 {
                    let t = e.tangent(w);
                    let mut normal = DVec3::new(t.y, 0.0, -t.x);
                    if conic {
                        let q = p + d * k;
                        normal = if q.y.abs() > EPSILON {
                            DVec3::new(normal.x, -(q.x * normal.x + q.z * normal.z) / q.y, normal.z)
                        } else {
                            DVec3::Y
                        };
                    }
                    hit(k, normal);
                }
            }
        }
    }

    /// Whether `(u, v)` is inside the outline: the crossings of the ray towards +u
    /// (prism.cpp `in_curve`).
    fn in_curve(&self, u: f64, v: f64) -> bool {
        if u < self.uv_lo.x || u > self.uv_hi.x || v < self.uv_lo.y || v > self.uv_hi.y {
            return false;
        }
        let mut crossings = 0;
        for s in &self.segments {
            if v >= s.v1 && v <= s.v2 && u <= s.u2 {
                let e = &s.cubic;
                let mut y = [0.0; 3];
                let n =
                    solve_polynomial(&[e.a.y, e.b.y, e.c.y, e.d.y - v], &mut y, self.sturm, 0.0);
                for &w in y[..n].iter().rev() {
                    if (0.0..=1.0).contains(&w) && e.x(w) - u >= 0.0 {
                        crossings += 1;
                    }
                }
            }
        }
        crossings & 1 == 1
    }

    pub fn inside(&self, p: DVec3) -> bool {
        if p.y >= self.h1 && p.y < self.h2 {
            let (mut u, mut v) = (p.x, p.z);
            if self.sweep == Sweep::Conic {
                if p.y.abs() > EPSILON {
                    u /= p.y;
                    v /= p.y;
                } else {
                    u = f64::INFINITY;
                    v = f64::INFINITY;
                }
            }
            return self.in_curve(u, v);
        }
        false
    }
}

/// The root of `a w + b` (prism.cpp: none when `|a|` is below `EPSILON`).
fn linear_root(a: f64, b: f64, y: &mut [f64; 3]) -> usize {
    if a.abs() > EPSILON {
        y[0] = -b / a;
        1
    } else {
        0
    }
}

/// Whether the ray can meet the rectangle `lo`-`hi` of the x-z plane ahead (prism.cpp
/// `test_rectangle`).
fn test_rectangle(p: DVec3, d: DVec3, lo: DVec2, hi: DVec2) -> bool {
    let (dmin, dmax);
    if d.x.abs() > EPSILON {
        let (a, b) = if d.x > 0.0 {
            ((lo.x - p.x) / d.x, (hi.x - p.x) / d.x)
        } else {
            ((hi.x - p.x) / d.x, (lo.x - p.x) / d.x)
        };
        if b < EPSILON || a > b {
            return false;
        }
        dmin = a;
        dmax = b;
    } else {
        if p.x < lo.x || p.x > hi.x {
            return false;
        }
        dmin = -BOUND_HUGE;
        dmax = BOUND_HUGE;
    }
    if d.z.abs() > EPSILON {
        let (tmin, tmax) = if d.z > 0.0 {
            ((lo.y - p.z) / d.z, (hi.y - p.z) / d.z)
        } else {
            ((hi.y - p.z) / d.z, (lo.y - p.z) / d.z)
        };
        if tmax < dmax {
            if tmax < EPSILON {
                return false;
            }
            if tmin > dmin {
                if tmin > tmax {
                    return false;
                }
            } else if dmin > tmax {
                return false;
            }
        } else if tmin > dmin && tmin > dmax {
            return false;
        }
    } else if p.z < lo.y || p.z > hi.y {
        return false;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::super::super::{Ray, Solid, Transform};
    use super::super::test_util::*;
    use super::super::{Primitive, SplineKind, Sweep};
    use glam::{DVec2, DVec3};
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    fn square_prism(spline: SplineKind, sweep: Sweep, open: bool) -> Primitive {
        let c = |x: f64, y: f64| DVec2::new(x, y);
        let points = match spline {
            SplineKind::Linear => vec![
                c(-1.0, -1.0),
                c(1.0, -1.0),
                c(1.0, 1.0),
                c(-1.0, 1.0),
                c(-1.0, -1.0),
            ],
            SplineKind::Bezier => {
                let corners = [c(-1.0, -1.0), c(1.0, -1.0), c(1.0, 1.0), c(-1.0, 1.0)];
                let mut v = Vec::new();
                for i in 0..4 {
                    let (a, b) = (corners[i], corners[(i + 1) % 4]);
                    v.extend([a, a + (b - a) / 3.0, a + (b - a) * 2.0 / 3.0, b]);
                }
                v
            }
            // A cubic spline through the corners whose control points continue the sides.
            _ => vec![
                c(-1.0, 1.0),
                c(-1.0, -1.0),
                c(1.0, -1.0),
                c(1.0, 1.0),
                c(-1.0, 1.0),
                c(-1.0, -1.0),
                c(1.0, -1.0),
            ],
        };
        Primitive::Prism {
            sweep,
            spline,
            height1: 2.0,
            height2: -1.0,
            points,
            open,
            sturm: false,
        }
    }

    #[test]
    fn square_prism_is_a_box() {
        let seed = 0x5eed_0201_u64;
        let mut rng = Pcg64::seed_from_u64(seed);
        let cube = Solid::primitive(Primitive::Box {
            corner1: DVec3::new(-1.0, -1.0, -1.0),
            corner2: DVec3::new(1.0, 2.0, 1.0),
        })
        .unwrap();
        for spline in [SplineKind::Linear, SplineKind::Bezier] {
            let prism = Solid::primitive(square_prism(spline, Sweep::Linear, false)).unwrap();
            let b = prism.bounds();
            assert!(
                (b.min - DVec3::new(-1.0, -1.0, -1.0)).length() < 1e-6,
                "{b:?}"
            );
            assert!((b.max - DVec3::new(1.0, 2.0, 1.0)).length() < 1e-6, "{b:?}");
            for case in 0..400 {
                let (r, target) = ray_toward_unit_shape(&mut rng, -4.0..4.0);
                let a = hits_of(&prism, &r);
                let want = hits_of(&cube, &r);
                // Rays through an edge may count the edge on either face.
                let edge = want.iter().any(|h| {
                    let q = h.point;
                    let n = [
                        q.x.abs() > 1.0 - 1e-6,
                        q.y > 2.0 - 1e-6 || q.y < -1.0 + 1e-6,
                        q.z.abs() > 1.0 - 1e-6,
                    ];
                    n.iter().filter(|&&b| b).count() > 1
                });
                if edge {
                    continue;
                }
                assert_eq!(
                    a.len(),
                    want.len(),
                    "seed {seed:#x} case {case} {spline:?}: {a:?} vs {want:?}"
                );
                for (x, y) in a.iter().zip(&want) {
                    assert!(
                        (x.t - y.t).abs() < 1e-7,
                        "seed {seed:#x} case {case}: {} vs {}",
                        x.t,
                        y.t
                    );
                    // The sides' normals are the box's; both caps get +y as in POV-Ray.
                    // (the sides' normals follow the outline's direction, as in POV-Ray).
                    let n = if y.normal.y.abs() > 0.5 {
                        DVec3::Y
                    } else {
                        y.normal
                    };
                    let m = x.normal;
                    assert!(
                        (m - n).length() < 1e-9 || (m + n).length() < 1e-9,
                        "seed {seed:#x} case {case}: {m:?} vs {n:?}"
                    );
                }
                let q = target + DVec3::splat(0.01);
                let margin = (q.x.abs() - 1.0)
                    .abs()
                    .min((q.z.abs() - 1.0).abs())
                    .min((q.y - 2.0).abs())
                    .min((q.y + 1.0).abs());
                if margin > 1e-6 {
                    assert_eq!(prism.inside(q), cube.inside(q), "seed {seed:#x} {q:?}");
                }
            }
        }
    }

    #[test]
    fn cubic_spline_square_and_open() {
        let prism =
            Solid::primitive(square_prism(SplineKind::Cubic, Sweep::Linear, false)).unwrap();
        // The cubic spline through the corners bulges a little between them; along the middle
        // line it still passes through the corners' sides' midpoints symmetric about zero.
        let h = hits_of(&prism, &Ray::new(DVec3::new(-5.0, 0.5, 0.0), DVec3::X));
        assert_eq!(h.len(), 2);
        assert!((h[0].t + h[1].t - 10.0).abs() < 1e-9);
        assert!(prism.inside(DVec3::new(0.0, 0.5, 0.0)));
        let open = Solid::primitive(square_prism(SplineKind::Linear, Sweep::Linear, true)).unwrap();
        assert!(hits_of(&open, &Ray::new(DVec3::new(0.0, 5.0, 0.0), -DVec3::Y)).is_empty());
        assert!(open.inside(DVec3::new(0.0, 0.5, 0.0)));
        let shut =
            Solid::primitive(square_prism(SplineKind::Linear, Sweep::Linear, false)).unwrap();
        let h = hits_of(&shut, &Ray::new(DVec3::new(0.2, 5.0, 0.3), -DVec3::Y));
        assert_eq!(h.len(), 2);
        near(h[0].t, 3.0);
        near(h[1].t, 6.0);
    }

    #[test]
    fn conic_square_is_a_pyramid() {
        // Conic sweep from 0 to 1: the square pyramid |x|, |z| <= y, 0 <= y <= 1.
        let prism = Solid::primitive(Primitive::Prism {
            sweep: Sweep::Conic,
            spline: SplineKind::Linear,
            height1: 0.0,
            height2: 1.0,
            points: vec![
                DVec2::new(-1.0, -1.0),
                DVec2::new(1.0, -1.0),
                DVec2::new(1.0, 1.0),
                DVec2::new(-1.0, 1.0),
            ],
            open: false,
            sturm: false,
        })
        .unwrap();
        // Horizontal ray at height 0.5 along x through z = 0: the sides at x = ±0.5.
        let h = hits_of(&prism, &Ray::new(DVec3::new(-3.0, 0.5, 0.0), DVec3::X));
        assert_eq!(h.len(), 2, "{h:?}");
        near(h[0].t, 2.5);
        near(h[1].t, 3.5);
        close(h[0].normal, DVec3::new(-1.0, -1.0, 0.0).normalize());
        // Straight down: the cap at y = 1 (the base at height 0 is a point); POV-Ray tests
        // the sides only for rays with a horizontal part.
        let h = hits_of(&prism, &Ray::new(DVec3::new(0.1, 3.0, 0.2), -DVec3::Y));
        assert_eq!(h.len(), 1, "{h:?}");
        near(h[0].t, 2.0);
        // A slanted ray in through the cap and out through the side z = y.
        let d = DVec3::new(0.0, -1.0, 1.0).normalize();
        let h = hits_of(&prism, &Ray::new(DVec3::new(0.1, 1.5, -0.5), d));
        assert_eq!(h.len(), 2, "{h:?}");
        near(h[0].t, 0.5 * 2f64.sqrt());
        near(h[1].t, 2f64.sqrt());
        close(h[1].normal, DVec3::new(0.0, -1.0, 1.0).normalize());
        assert!(prism.inside(DVec3::new(0.1, 0.5, 0.3)));
        assert!(!prism.inside(DVec3::new(0.6, 0.5, 0.0)));
        // Transforms pass through the solid as for any shape.
        let moved = prism.transformed(&Transform::translate(DVec3::Y));
        assert!(moved.inside(DVec3::new(0.1, 1.5, 0.3)));
    }

    #[test]
    fn closing_and_errors() {
        let open_outline = Primitive::Prism {
            sweep: Sweep::Linear,
            spline: SplineKind::Linear,
            height1: 0.0,
            height2: 1.0,
            points: vec![
                DVec2::new(0.0, 0.0),
                DVec2::new(1.0, 0.0),
                DVec2::new(0.0, 1.0),
            ],
            open: false,
            sturm: false,
        };
        let s = super::super::Shape::new(open_outline).unwrap();
        assert_eq!(s.warnings(), &[super::CLOSING_WARNING]);
        let few = Primitive::Prism {
            sweep: Sweep::Linear,
            spline: SplineKind::Quadratic,
            height1: 0.0,
            height2: 1.0,
            points: vec![DVec2::ZERO; 4],
            open: false,
            sturm: false,
        };
        assert_eq!(
            super::super::Shape::new(few).unwrap_err().to_string(),
            "Prism with quadratic splines must have at least five points."
        );
        // A quadratic outline that does not close runs out of points (POV-Ray stops).
        let unclosed = Primitive::Prism {
            sweep: Sweep::Linear,
            spline: SplineKind::Quadratic,
            height1: 0.0,
            height2: 1.0,
            points: vec![
                DVec2::new(0.0, 0.0),
                DVec2::new(1.0, 0.0),
                DVec2::new(1.0, 1.0),
                DVec2::new(0.0, 1.0),
                DVec2::new(0.5, 0.5),
            ],
            open: false,
            sturm: false,
        };
        assert_eq!(
            super::super::Shape::new(unclosed).unwrap_err().to_string(),
            "Too few points in prism."
        );
        // A Bézier outline that does not close: POV-Ray ignores the prism.
        let unclosed = Primitive::Prism {
            sweep: Sweep::Linear,
            spline: SplineKind::Bezier,
            height1: 0.0,
            height2: 1.0,
            points: vec![
                DVec2::new(0.0, 0.0),
                DVec2::new(1.0, 0.0),
                DVec2::new(1.0, 1.0),
                DVec2::new(0.0, 1.0),
            ],
            open: false,
            sturm: false,
        };
        let s = super::super::Shape::new(unclosed.clone()).unwrap();
        assert_eq!(s.warnings(), &[super::IGNORING_WARNING]);
        assert!(hits(unclosed, DVec3::new(0.5, 5.0, 0.5), -DVec3::Y).is_empty());
    }
}
