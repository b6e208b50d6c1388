//! Axis-aligned boxes, possibly unbounded, used to skip the subtrees a ray misses.

use super::{Ray, Transform};
use glam::DVec3;

/// An axis-aligned box `[min, max]`; components may be infinite. Empty when some
/// `min > max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The low corner.
    pub min: DVec3,
    /// The high corner.
    pub max: DVec3,
}

impl Aabb {
    /// The box with corners `min` and `max`.
    pub fn new(min: DVec3, max: DVec3) -> Self {
        Self { min, max }
    }

    /// The whole space.
    pub const INFINITE: Aabb = Aabb {
        min: DVec3::NEG_INFINITY,
        max: DVec3::INFINITY,
    };

    /// The empty box.
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::INFINITY,
        max: DVec3::NEG_INFINITY,
    };

    /// The smallest box holding all `points`.
    pub fn from_points(points: impl IntoIterator<Item = DVec3>) -> Self {
        points
            .into_iter()
            .fold(Self::EMPTY, |b, p| Aabb::new(b.min.min(p), b.max.max(p)))
    }

    /// Whether the box holds no point.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    /// Whether every side is finite.
    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }

    /// The smallest box holding both.
    pub fn union(&self, other: &Aabb) -> Aabb {
        if self.is_empty() {
            return *other;
        }
        if other.is_empty() {
            return *self;
        }
        Aabb::new(self.min.min(other.min), self.max.max(other.max))
    }

    /// The common part.
    pub fn intersection(&self, other: &Aabb) -> Aabb {
        Aabb::new(self.min.max(other.min), self.max.min(other.max))
    }

    /// Whether `p` is in the box (sides included).
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// The box grown by a margin relative to its size, so that rounding in the tests it
    /// guards can't put a hit outside it.
    pub fn padded(&self) -> Aabb {
        if self.is_empty() {
            return *self;
        }
        let pad = |lo: f64, hi: f64| {
            let m = lo.abs().max(hi.abs());
            if m.is_finite() {
                1e-9 * (1.0 + m)
            } else {
                0.0
            }
        };
        let p = DVec3::new(
            pad(self.min.x, self.max.x),
            pad(self.min.y, self.max.y),
            pad(self.min.z, self.max.z),
        );
        Aabb::new(self.min - p, self.max + p)
    }

    /// The box holding the image of this one under `t` (by the matrix' entries, so that an
    /// unbounded side stays unbounded only along the axes it maps to).
    pub fn transformed(&self, t: &Transform) -> Aabb {
        if self.is_empty() {
            return *self;
        }
        let m = t.rows();
        let mut min = DVec3::new(m[3][0], m[3][1], m[3][2]);
        let mut max = min;
        for i in 0..3 {
            for (j, row) in m.iter().take(3).enumerate() {
                let a = row[i];
                if a == 0.0 {
                    continue;
                }
                let e = a * self.min[j];
                let f = a * self.max[j];
                min[i] += e.min(f);
                max[i] += e.max(f);
            }
        }
        // inf - inf can't arise (each term adds its own min/max), but guard NaN anyway.
        if min.is_nan() || max.is_nan() {
            return Aabb::INFINITE;
        }
        Aabb::new(min, max)
    }

    /// Whether `ray` meets the box at some `t` in `[t_min, t_max]`.
    pub fn hit_by(&self, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        let mut lo = t_min;
        let mut hi = t_max;
        for i in 0..3 {
            let o = ray.origin[i];
            let d = ray.dir[i];
            let (bmin, bmax) = (self.min[i], self.max[i]);
            if d == 0.0 {
                if o < bmin || o > bmax {
                    return false;
                }
                continue;
            }
            let inv = 1.0 / d;
            let mut a = (bmin - o) * inv;
            let mut b = (bmax - o) * inv;
            if a > b {
                std::mem::swap(&mut a, &mut b);
            }
            // NaN (an infinite side seen from an infinite origin) never narrows the range.
            if a > lo {
                lo = a;
            }
            if b < hi {
                hi = b;
            }
            if lo > hi {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_box_hits_and_misses() {
        let b = Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
        let r = Ray::new(DVec3::new(0.0, 0.0, -5.0), DVec3::Z);
        assert!(b.hit_by(&r, 0.0, f64::INFINITY));
        assert!(!b.hit_by(&r, 0.0, 3.0));
        let away = Ray::new(DVec3::new(0.0, 0.0, -5.0), -DVec3::Z);
        assert!(!b.hit_by(&away, 0.0, f64::INFINITY));
        let beside = Ray::new(DVec3::new(2.0, 0.0, -5.0), DVec3::Z);
        assert!(!b.hit_by(&beside, 0.0, f64::INFINITY));
    }

    #[test]
    fn unbounded_boxes() {
        let slab = Aabb::new(
            DVec3::new(f64::NEG_INFINITY, -1.0, f64::NEG_INFINITY),
            DVec3::new(f64::INFINITY, 0.0, f64::INFINITY),
        );
        let down = Ray::new(DVec3::new(3.0, 5.0, 1.0), -DVec3::Y);
        assert!(slab.hit_by(&down, 0.0, f64::INFINITY));
        let flat = Ray::new(DVec3::new(3.0, 5.0, 1.0), DVec3::X);
        assert!(!slab.hit_by(&flat, 0.0, f64::INFINITY));
        assert!(Aabb::INFINITE.hit_by(&flat, 0.0, f64::INFINITY));
        let moved = slab.transformed(&Transform::translate(DVec3::new(0.0, 2.0, 0.0)));
        assert_eq!(moved.min.y, 1.0);
        assert_eq!(moved.max.y, 2.0);
        let turned = slab.transformed(&Transform::rotate(DVec3::new(0.0, 0.0, 90.0)));
        assert!(turned.min.x.is_infinite() && turned.min.y.is_infinite());
    }

    #[test]
    fn transformed_box_holds_the_corners() {
        let b = Aabb::new(DVec3::ZERO, DVec3::ONE);
        let t =
            Transform::rotate(DVec3::new(10.0, 20.0, 30.0)).then(&Transform::translate(DVec3::X));
        let tb = b.transformed(&t);
        for i in 0..8 {
            let c = DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64);
            assert!(tb.padded().contains(t.transform_point(c)));
        }
        assert!(Aabb::EMPTY.union(&b) == b);
        assert!(b
            .intersection(&Aabb::new(DVec3::splat(2.0), DVec3::splat(3.0)))
            .is_empty());
    }
}
