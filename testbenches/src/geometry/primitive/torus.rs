//! `torus` (POV-Ray 3.7, torus.cpp): a quartic in the ray parameter, after POV-Ray's
//! thick-cylinder rejection test and its moving the ray origin near the torus for accuracy,
//! solved by POV-Ray's solver.

use super::super::solver::solve_polynomial;
use super::super::{Aabb, Ray, EPSILON, MAX_DISTANCE};
use glam::DVec3;

/// Minimal intersection depth (POV-Ray 3.7, torus.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-4;
/// Order reduction tolerance handed to the solver (torus.cpp `ROOT_TOLERANCE`).
const ROOT_TOLERANCE: f64 = 1.0e-4;

#[derive(Clone, Debug)]
pub struct Torus {
    major: f64,
    minor: f64,
    sturm: bool,
}

impl Torus {
    pub fn new(major: f64, minor: f64, sturm: bool) -> Self {
        Self {
            major,
            minor,
            sturm,
        }
    }

    pub fn bounds(&self) -> Aabb {
        let r1 = self.minor;
        let r2 = self.major + self.minor;
        Aabb::new(DVec3::new(-r2, -r1, -r2), DVec3::new(r2, r1, r2))
    }

    pub fn intersect(&self, ray: &Ray, emit: &mut impl FnMut(f64, DVec3)) {
        let len = ray.dir.length();
        let d = ray.dir / len;
        let mut p = ray.origin;
        let (big, small) = (self.major, self.minor);
        let r_in2 = if big < small {
            0.0
        } else {
            (big - small) * (big - small)
        };
        let r_out2 = (big + small) * (big + small);
        if !thick_cylinder(p, d, -small, small, r_in2, r_out2) {
            return;
        }
        let bound = big + small + small;
        let mut closer = 0.0;
        let dist2 = p.length_squared();
        if dist2 > bound * bound {
            closer = dist2.sqrt() - bound;
            p += d * closer;
        }
        let r2big = big * big;
        let r2small = small * small;
        let py2 = p.y * p.y;
        let dy2 = d.y * d.y;
        let pdy2 = p.y * d.y;
        let k1 = p.x * p.x + p.z * p.z + py2 - r2big - r2small;
        let k2 = p.x * d.x + p.z * d.z + pdy2;
        let c = [
            1.0,
            4.0 * k2,
            2.0 * (k1 + 2.0 * (k2 * k2 + r2big * dy2)),
            4.0 * (k2 * k1 + 2.0 * r2big * pdy2),
            k1 * k1 + 4.0 * r2big * (py2 - r2small),
        ];
        let mut roots = [0.0; 4];
        let n = solve_polynomial(&c, &mut roots, self.sturm, ROOT_TOLERANCE);
        // POV-Ray lists the roots last first.
        for &r in roots[..n].iter().rev() {
            let depth = (r + closer) / len;
            if depth > DEPTH_TOLERANCE && depth < MAX_DISTANCE {
                emit(depth, self.normal_at(ray.at(depth)));
            }
        }
    }

    /// torus.cpp `Torus::Normal`: from the point to the nearest point of the core circle.
    fn normal_at(&self, p: DVec3) -> DVec3 {
        let dist = (p.x * p.x + p.z * p.z).sqrt();
        let m = if dist > EPSILON {
            DVec3::new(self.major * p.x / dist, 0.0, self.major * p.z / dist)
        } else {
            DVec3::ZERO
        };
        p - m
    }

    pub fn inside(&self, p: DVec3) -> bool {
        let r = (p.x * p.x + p.z * p.z).sqrt();
        let r2 = p.y * p.y + (r - self.major) * (r - self.major);
        r2 <= self.minor * self.minor
    }
}

/// Whether the ray meets the thick cylinder `r1 <= x² + z² <= r2, h1 <= y <= h2` ahead
/// (torus.cpp `Test_Thick_Cylinder`).
fn thick_cylinder(p: DVec3, d: DVec3, h1: f64, h2: f64, r1: f64, r2: f64) -> bool {
    let ahead = |k: f64| k > EPSILON && k < MAX_DISTANCE;
    if d.y.abs() < EPSILON {
        if p.y < h1 || p.y > h2 {
            return false;
        }
    } else {
        for h in [h2, h1] {
            let k = (h - p.y) / d.y;
            let (u, v) = (p.x + k * d.x, p.z + k * d.z);
            if ahead(k) {
                let r = u * u + v * v;
                if r >= r1 && r <= r2 {
                    return true;
                }
            }
        }
    }
    let a = d.x * d.x + d.z * d.z;
    if a > EPSILON {
        let b = p.x * d.x + p.z * d.z;
        for rr in [r2, r1] {
            let c = p.x * p.x + p.z * p.z - rr;
            let disc = b * b - a * c;
            if disc >= 0.0 {
                let s = disc.sqrt();
                for k in [(-b + s) / a, (-b - s) / a] {
                    if ahead(k) {
                        let h = p.y + k * d.y;
                        if h >= h1 && h <= h2 {
                            return true;
                        }
                    }
                }
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::super::super::Solid;
    use super::super::test_util::*;
    use super::super::Primitive;
    use glam::DVec3;

    #[test]
    fn four_hits_along_a_diameter() {
        for sturm in [false, true] {
            let t = Primitive::Torus {
                major: 2.0,
                minor: 0.5,
                sturm,
            };
            let h = hits(t.clone(), DVec3::new(-10.0, 0.0, 0.0), DVec3::X);
            assert_eq!(h.len(), 4, "sturm {sturm}");
            for (hit, want) in h.iter().zip([7.5, 8.5, 11.5, 12.5]) {
                assert!((hit.t - want).abs() < 1e-6, "{} vs {want}", hit.t);
            }
            close(h[0].normal, -DVec3::X);
            close(h[1].normal, DVec3::X);
            let h = hits(t.clone(), DVec3::new(2.0, 5.0, 0.0), -DVec3::Y);
            assert_eq!(h.len(), 2);
            assert!((h[0].t - 4.5).abs() < 1e-6);
            close(h[0].normal, DVec3::Y);
            assert!(hits(t, DVec3::new(0.0, 5.0, 0.0), -DVec3::Y).is_empty());
        }
        let s = Solid::primitive(Primitive::Torus {
            major: 2.0,
            minor: 0.5,
            sturm: false,
        })
        .unwrap();
        assert!(s.inside(DVec3::new(0.0, 0.2, 2.1)));
        assert!(!s.inside(DVec3::ZERO));
    }
}
