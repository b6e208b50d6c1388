//! `quadric` (POV-Ray 3.7, quadrics.cpp). Inverting it negates the coefficients
//! (quadrics.cpp `Quadric::Invert`), which turns its normal around.

use super::super::{Ray, MAX_DISTANCE};
use glam::DVec3;

/// Minimal intersection depth (POV-Ray 3.7, quadrics.cpp `DEPTH_TOLERANCE`).
const DEPTH_TOLERANCE: f64 = 1.0e-6;

#[derive(Clone, Debug)]
pub struct Quadric {
    /// x², y², z².
    sq: DVec3,
    /// xy, xz, yz.
    mx: DVec3,
    /// x, y, z.
    lin: DVec3,
    c: f64,
}

impl Quadric {
    pub fn new(square: DVec3, mixed: DVec3, linear: DVec3, constant: f64) -> Self {
        Self {
            sq: square,
            mx: mixed,
            lin: linear,
            c: constant,
        }
    }

    fn signed(&self, inverted: bool) -> Quadric {
        if inverted {
            Quadric::new(-self.sq, -self.mx, -self.lin, -self.c)
        } else {
            self.clone()
        }
    }

    pub fn intersect(&self, ray: &Ray, inverted: bool, emit: &mut impl FnMut(f64, DVec3)) {
        let q = self.signed(inverted);
        let (qa, qe, qh) = (q.sq.x, q.sq.y, q.sq.z);
        let (qb, qc, qf) = (q.mx.x, q.mx.y, q.mx.z);
        let (qd, qg, qi) = (q.lin.x, q.lin.y, q.lin.z);
        let (o, d) = (ray.origin, ray.dir);
        let a =
            d.x * (qa * d.x + qb * d.y + qc * d.z) + d.y * (qe * d.y + qf * d.z) + d.z * qh * d.z;
        let b = d.x * (qa * o.x + 0.5 * (qb * o.y + qc * o.z + qd))
            + d.y * (qe * o.y + 0.5 * (qb * o.x + qf * o.z + qg))
            + d.z * (qh * o.z + 0.5 * (qc * o.x + qf * o.y + qi));
        let c = o.x * (qa * o.x + qb * o.y + qc * o.z + qd)
            + o.y * (qe * o.y + qf * o.z + qg)
            + o.z * (qh * o.z + qi)
            + q.c;
        let (t1, t2) = if a != 0.0 {
            let disc = b * b - a * c;
            if disc <= 0.0 {
                return;
            }
            let s = disc.sqrt();
            ((-b + s) / a, (-b - s) / a)
        } else {
            if b == 0.0 {
                return;
            }
            (-0.5 * c / b, MAX_DISTANCE)
        };
        for t in [t1, t2] {
            if t > DEPTH_TOLERANCE && t < MAX_DISTANCE {
                emit(t, q.gradient(ray.at(t)));
            }
        }
    }

    /// quadrics.cpp `Quadric::Normal` (unit; +x where the gradient vanishes).
    fn gradient(&self, p: DVec3) -> DVec3 {
        let (qa, qe, qh) = (self.sq.x, self.sq.y, self.sq.z);
        let (qb, qc, qf) = (self.mx.x, self.mx.y, self.mx.z);
        let (qd, qg, qi) = (self.lin.x, self.lin.y, self.lin.z);
        let n = DVec3::new(
            2.0 * qa * p.x + qb * p.y + qc * p.z + qd,
            qb * p.x + 2.0 * qe * p.y + qf * p.z + qg,
            qc * p.x + qf * p.y + 2.0 * qh * p.z + qi,
        );
        let len = n.length();
        if len == 0.0 {
            DVec3::X
        } else {
            n / len
        }
    }

    pub fn inside(&self, p: DVec3, inverted: bool) -> bool {
        let q = self.signed(inverted);
        let (qa, qe, qh) = (q.sq.x, q.sq.y, q.sq.z);
        let (qb, qc, qf) = (q.mx.x, q.mx.y, q.mx.z);
        let (qd, qg, qi) = (q.lin.x, q.lin.y, q.lin.z);
        p.x * (qa * p.x + qb * p.y + qd)
            + p.y * (qe * p.y + qf * p.z + qg)
            + p.z * (qh * p.z + qc * p.x + qi)
            + q.c
            <= 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::{Ray, Solid};
    use super::super::test_util::*;
    use super::super::Primitive;
    use glam::DVec3;

    fn unit_sphere() -> Primitive {
        Primitive::Quadric {
            square: DVec3::ONE,
            mixed: DVec3::ZERO,
            linear: DVec3::ZERO,
            constant: -1.0,
        }
    }

    #[test]
    fn sphere_as_quadric() {
        let h = hits(unit_sphere(), DVec3::new(0.0, 0.0, -3.0), DVec3::Z);
        assert_eq!(h.len(), 2);
        near(h[0].t, 2.0);
        near(h[1].t, 4.0);
        close(h[0].normal, -DVec3::Z);
        let s = Solid::primitive(unit_sphere()).unwrap();
        assert!(s.inside(DVec3::splat(0.5)));
        assert!(!s.inside(DVec3::splat(0.6)));
        let inv = s.inverted();
        assert!(inv.inside(DVec3::splat(0.6)));
        let h = hits_of(&inv, &Ray::new(DVec3::new(0.0, 0.0, -3.0), DVec3::Z));
        close(h[0].normal, DVec3::Z);
    }

    #[test]
    fn linear_quadric_is_a_plane() {
        // y - 1 = 0
        let q = Primitive::Quadric {
            square: DVec3::ZERO,
            mixed: DVec3::ZERO,
            linear: DVec3::Y,
            constant: -1.0,
        };
        let h = hits(q, DVec3::new(0.0, 5.0, 0.0), -DVec3::Y);
        assert_eq!(h.len(), 1);
        near(h[0].t, 4.0);
        close(h[0].normal, DVec3::Y);
    }
}
