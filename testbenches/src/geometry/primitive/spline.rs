//! The 2D spline segments shared by `prism` and `lathe` (POV-Ray 3.7, prism.cpp
//! `Compute_Prism` and lathe.cpp `Compute_Lathe`): each segment is a cubic
//! `((a w + b) w + c) w + d` in `w ∈ [0, 1]`, with a bounding rectangle.

use super::super::solver::solve_polynomial;
use super::SplineKind;
use glam::DVec2;

/// One segment of a spline.
#[derive(Clone, Copy, Debug)]
pub struct Cubic {
    pub a: DVec2,
    pub b: DVec2,
    pub c: DVec2,
    pub d: DVec2,
}

impl Cubic {
    /// The x coordinate at `w`.
    #[inline]
    pub fn x(&self, w: f64) -> f64 {
        w * (w * (w * self.a.x + self.b.x) + self.c.x) + self.d.x
    }

    /// The y coordinate at `w`.
    #[inline]
    pub fn y(&self, w: f64) -> f64 {
        w * (w * (w * self.a.y + self.b.y) + self.c.y) + self.d.y
    }

    /// The derivative at `w`.
    #[inline]
    pub fn tangent(&self, w: f64) -> DVec2 {
        (self.a * (3.0 * w) + self.b * 2.0) * w + self.c
    }
}

/// The segment of `kind` that starts at point `i` of `p`, with its bounding rectangle
/// `(min, max)`. `reversed_bezier` gives the Bézier segment of prism.cpp (from its fourth
/// point at `w = 0` to its first at `w = 1`); lathe.cpp's runs from the first to the fourth.
/// The caller makes sure the points it needs exist.
pub fn segment(
    kind: SplineKind,
    p: &[DVec2],
    i: usize,
    reversed_bezier: bool,
) -> (Cubic, DVec2, DVec2) {
    let (seg, corners) = match kind {
        SplineKind::Linear => (
            Cubic {
                a: DVec2::ZERO,
                b: DVec2::ZERO,
                c: p[i + 1] - p[i],
                d: p[i],
            },
            [p[i], p[i + 1], p[i], p[i + 1]],
        ),
        SplineKind::Quadratic => (
            Cubic {
                a: DVec2::ZERO,
                b: p[i] * 0.5 - p[i + 1] + p[i + 2] * 0.5,
                c: p[i] * -0.5 + p[i + 2] * 0.5,
                d: p[i + 1],
            },
            [p[i + 1], p[i + 2], p[i + 1], p[i + 2]],
        ),
        SplineKind::Cubic => (
            Cubic {
                a: p[i] * -0.5 + p[i + 1] * 1.5 - p[i + 2] * 1.5 + p[i + 3] * 0.5,
                b: p[i] - p[i + 1] * 2.5 + p[i + 2] * 2.0 - p[i + 3] * 0.5,
                c: p[i] * -0.5 + p[i + 2] * 0.5,
                d: p[i + 1],
            },
            [p[i + 1], p[i + 2], p[i + 1], p[i + 2]],
        ),
        SplineKind::Bezier => {
            let (q0, q1, q2, q3) = if reversed_bezier {
                (p[i + 3], p[i + 2], p[i + 1], p[i])
            } else {
                (p[i], p[i + 1], p[i + 2], p[i + 3])
            };
            (
                Cubic {
                    a: q3 - q2 * 3.0 + q1 * 3.0 - q0,
                    b: q2 * 3.0 - q1 * 6.0 + q0 * 3.0,
                    c: q1 * 3.0 - q0 * 3.0,
                    d: q0,
                },
                [p[i], p[i + 1], p[i + 2], p[i + 3]],
            )
        }
    };
    let mut xs = corners.map(|c| c.x);
    let mut ys = corners.map(|c| c.y);
    if matches!(kind, SplineKind::Quadratic | SplineKind::Cubic) {
        // The extremes inside the segment replace the first entries, as POV-Ray does (the
        // end points stay in the last two).
        let mut r = [0.0; 2];
        let n = solve_polynomial(&[3.0 * seg.a.x, 2.0 * seg.b.x, seg.c.x], &mut r, false, 0.0);
        for k in (0..n).rev() {
            if (0.0..=1.0).contains(&r[k]) {
                xs[k] = seg.x(r[k]);
            }
        }
        let n = solve_polynomial(&[3.0 * seg.a.y, 2.0 * seg.b.y, seg.c.y], &mut r, false, 0.0);
        for k in (0..n).rev() {
            if (0.0..=1.0).contains(&r[k]) {
                ys[k] = seg.y(r[k]);
            }
        }
    }
    let min = DVec2::new(
        xs[0].min(xs[1]).min(xs[2].min(xs[3])),
        ys[0].min(ys[1]).min(ys[2].min(ys[3])),
    );
    let max = DVec2::new(
        xs[0].max(xs[1]).max(xs[2].max(xs[3])),
        ys[0].max(ys[1]).max(ys[2].max(ys[3])),
    );
    (seg, min, max)
}

/// POV-Ray's bounding cylinders of the segments of a lathe or surface of revolution (POV-Ray
/// 3.7, bcyl.cpp): per segment a shell between two radii about the y axis and two heights,
/// the radii and heights shared between segments. A segment is solved for only when the ray
/// crosses its shell's boundary ahead, as in POV-Ray (which tests nothing else).
#[derive(Clone, Debug)]
pub struct BoundingCylinders {
    /// The distinct squared radii.
    radius2: Vec<f64>,
    /// The distinct heights.
    height: Vec<f64>,
    /// Per segment: inner and outer radius, lower and upper height, as indices.
    entries: Vec<[usize; 4]>,
}

impl BoundingCylinders {
    /// The shells of segments with radii `r1..r2` (possibly negative, then squared as POV-Ray
    /// does) and heights `h1..h2`.
    pub fn new(shells: &[(f64, f64, f64, f64)]) -> Self {
        let mut radii: Vec<f64> = Vec::new();
        let mut height: Vec<f64> = Vec::new();
        let index = |list: &mut Vec<f64>, v: f64| match list.iter().position(|&x| x == v) {
            Some(i) => i,
            None => {
                list.push(v);
                list.len() - 1
            }
        };
        let entries = shells
            .iter()
            .map(|&(r1, r2, h1, h2)| {
                let a = index(&mut radii, r1);
                let b = index(&mut radii, r2);
                let c = index(&mut height, h1);
                let d = index(&mut height, h2);
                [a, b, c, d]
            })
            .collect();
        BoundingCylinders {
            radius2: radii.iter().map(|r| r * r).collect(),
            height,
            entries,
        }
    }

    /// Which segments a unit-direction ray in the shape's space must be solved for
    /// (bcyl.cpp `Intersect_BCyl`), as flags per segment.
    pub fn segments_hit(&self, p: glam::DVec3, d: glam::DVec3, out: &mut Vec<bool>) {
        use super::super::EPSILON;
        let a = d.x * d.x + d.z * d.z;
        let b = p.x * d.x + p.z * d.z;
        let c = p.x * p.x + p.z * p.z;
        // Where the ray crosses each height's plane (depth, squared radius there).
        let planes: Vec<Option<(f64, f64)>> = self
            .height
            .iter()
            .map(|&h| {
                if d.y < -EPSILON || d.y > EPSILON {
                    let k = (h - p.y) / d.y;
                    Some((k, k * (a * k + 2.0 * b) + c))
                } else {
                    None
                }
            })
            .collect();
        // Where it crosses each cylinder (depths, heights there).
        let walls: Vec<Option<[(f64, f64); 2]>> = self
            .radius2
            .iter()
            .map(|&r2| {
                if r2 <= EPSILON {
                    return None;
                }
                let disc = b * b - a * (c - r2);
                if disc <= 0.0 {
                    return None;
                }
                let s = disc.sqrt();
                let k0 = (-b + s) / a;
                let k1 = (-b - s) / a;
                Some([(k0, p.y + k0 * d.y), (k1, p.y + k1 * d.y)])
            })
            .collect();
        out.clear();
        out.extend(self.entries.iter().map(|&[r1, r2, h1, h2]| {
            let (rlo, rhi) = (self.radius2[r1], self.radius2[r2]);
            let (hlo, hhi) = (self.height[h1], self.height[h2]);
            let mut n = 0;
            let mut ahead = false;
            let mut take = |k: f64| {
                n += 1;
                ahead |= k > EPSILON;
            };
            for h in [h2, h1] {
                if let Some((k, w)) = planes[h] {
                    if w >= rlo && w <= rhi {
                        take(k);
                    }
                }
            }
            for r in [r1, r2] {
                if let Some(hits) = walls[r] {
                    for (k, h) in hits {
                        if h >= hlo && h <= hhi {
                            take(k);
                        }
                    }
                }
            }
            // An even count bounds the ray's stay in the shell: some of it must be ahead;
            // with an odd one POV-Ray can't tell and tests the segment.
            match n {
                0 => false,
                2 | 4 => ahead,
                _ => true,
            }
        }));
    }
}
