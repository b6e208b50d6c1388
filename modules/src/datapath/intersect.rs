//! [`Datapath`]: the intersect test in one format with one algorithm: converts host shapes and
//! rays once and runs the test monomorphised for the format's [`Scalar`].

use glam::DVec3;

use crate::algorithm::Algorithm;
use crate::arith::counters::Counters;
use crate::arith::format::Format;
use crate::arith::scalar::{with_scalar, Scalar};
use crate::arith::signals::{SignalFormats, TunedFormat};
use crate::geom::{Hit, Ray, Shape, ShapeTag};

use super::bounds::{round_to_format, Bounds};
use super::decision::Outcome;
use super::mixed::{MixedDatapath, MixedRay, MixedShape, SignalCounters};
use super::plane::plane_t;
use super::point::point_at;
use super::registers::{triangle_regs, triangle_words, vec_of, words, DpRay, DpShape, DpShapeKind};
use super::sphere::sphere_t;
use super::triangle::triangle_t;

/// The intersect-test datapath in one format with one ray-sphere algorithm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Datapath {
    format: Format,
    algorithm: Algorithm,
    bounds: Bounds,
    /// `t_min` rounded down (the sphere's exclusive bound) and up (the plane's inclusive one).
    t_min_sphere: u64,
    t_min_plane: u64,
    t_max: u64,
    tolerance: u64,
    /// A format per signal group instead (then `format` is only nominal: see
    /// [`Datapath::per_signal`]).
    signals: Option<MixedDatapath>,
}

impl Datapath {
    /// A datapath with [`Bounds::for_format`].
    pub fn new(format: Format, algorithm: Algorithm) -> Datapath {
        Datapath::with_bounds(format, algorithm, Bounds::for_format(format))
    }

    /// The datapath with a format per signal group ([`MixedDatapath`]), with
    /// [`Datapath::format`] the narrowest supported uniform fixed format holding every group
    /// (`q16.16` up to 32 bits, else `q32.32`), nominal only: the test, the camera unit
    /// ([`Datapath::load_camera`]) and the slab test built for it
    /// ([`crate::datapath::SlabUnit::for_datapath`]) work per group. `t_max` is `+inf`.
    pub fn per_signal(formats: SignalFormats, algorithm: Algorithm) -> Datapath {
        let nominal = Format::Fixed(formats.nominal());
        Datapath {
            signals: Some(MixedDatapath::new(formats, algorithm)),
            ..Datapath::new(nominal, algorithm)
        }
    }

    /// The datapath for `format`: [`Datapath::new`] for one format, [`Datapath::per_signal`]
    /// for per-group formats.
    pub fn of(format: TunedFormat, algorithm: Algorithm) -> Datapath {
        match format {
            TunedFormat::Uniform(f) => Datapath::new(f, algorithm),
            TunedFormat::Signals(s) => Datapath::per_signal(s, algorithm),
        }
    }

    /// The per-signal formats, if this is a per-signal datapath.
    pub fn signal_formats(&self) -> Option<SignalFormats> {
        self.signals.map(|m| m.formats())
    }

    /// The per-signal datapath, if this is one.
    pub fn mixed(&self) -> Option<&MixedDatapath> {
        self.signals.as_ref()
    }

    /// A datapath with explicit bounds. Depth bounds are rounded to the format so that its
    /// comparisons accept exactly what the host's would (see [`crate::datapath::bounds`]),
    /// the parallel tolerance to nearest; beyond the format they saturate (so `t_max = +inf`
    /// is the format's maximum). They are configuration, so this saturation is not counted.
    pub fn with_bounds(format: Format, algorithm: Algorithm, bounds: Bounds) -> Datapath {
        let mut scratch = Counters::default();
        let down = |x: f64| round_to_format(format, x, false);
        let up = |x: f64| round_to_format(format, x, true);
        let (t_min_sphere, t_min_plane, t_max, tolerance) = with_scalar!(format, S => (
            S::from_host(down(bounds.t_min), &mut scratch).to_word(),
            S::from_host(up(bounds.t_min), &mut scratch).to_word(),
            S::from_host(down(bounds.t_max), &mut scratch).to_word(),
            S::from_host(bounds.parallel_tolerance, &mut scratch).to_word(),
        ));
        Datapath {
            format,
            algorithm,
            bounds,
            t_min_sphere,
            t_min_plane,
            t_max,
            tolerance,
            signals: None,
        }
    }

    /// The same datapath accepting sphere roots in `(t_min, t_max]` and plane depths in
    /// `[t_min, t_max]`. A per-signal datapath has no `t_max` register: it takes `t_min` and
    /// keeps `t_max = +inf` (all the accelerator asks of it: the traversal unit compares a
    /// shadow ray's hits with its bound on the host's side).
    pub fn with_t_range(self, t_min: f64, t_max: f64) -> Datapath {
        if let Some(m) = self.signals {
            return Datapath {
                signals: Some(m.with_t_min(t_min)),
                bounds: Bounds {
                    t_min,
                    ..self.bounds
                },
                ..self
            };
        }
        Datapath::with_bounds(
            self.format,
            self.algorithm,
            Bounds {
                t_min,
                t_max,
                ..self.bounds
            },
        )
    }

    /// The same datapath with another parallel tolerance for planes and triangles (a
    /// per-signal datapath keeps its formats: the tolerance goes into its `den` group).
    pub fn with_parallel_tolerance(self, parallel_tolerance: f64) -> Datapath {
        if let Some(m) = self.signals {
            return Datapath {
                signals: Some(m.with_parallel_tolerance(parallel_tolerance)),
                bounds: Bounds {
                    parallel_tolerance,
                    ..self.bounds
                },
                ..self
            };
        }
        Datapath::with_bounds(
            self.format,
            self.algorithm,
            Bounds {
                parallel_tolerance,
                ..self.bounds
            },
        )
    }

    /// The format.
    pub fn format(&self) -> Format {
        self.format
    }

    /// The ray-sphere and ray-triangle algorithm.
    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    /// The bounds as given (host units).
    pub fn bounds(&self) -> Bounds {
        self.bounds
    }

    /// Convert a host shape (ShapeLoader): each value rounded to nearest, out-of-range values
    /// counted and saturated, NaN counted as invalid.
    pub fn load_shape(&self, shape: &Shape, c: &mut Counters) -> DpShape {
        if let Some(m) = &self.signals {
            let mut sc = SignalCounters::default();
            let (kind, fracs) = m.load_shape(shape, &mut sc).to_words();
            *c += sc.total();
            return DpShape {
                format: self.format,
                kind,
                signal_fracs: Some(fracs),
            };
        }
        let kind = with_scalar!(self.format, S => match *shape {
            Shape::Sphere { center, radius } => DpShapeKind::Sphere {
                center: words::<S>(center, c),
                radius: S::from_host(radius, c).to_word(),
            },
            Shape::Plane { normal, distance } => DpShapeKind::Plane {
                normal: words::<S>(normal, c),
                distance: S::from_host(distance, c).to_word(),
            },
            Shape::Triangle { p1, p2, p3 } => triangle_words::<S>(p1, p2, p3, c),
        });
        DpShape {
            format: self.format,
            kind,
            signal_fracs: None,
        }
    }

    /// Convert a host ray, rounding as [`Datapath::load_shape`] does.
    pub fn load_ray(&self, ray: &Ray, c: &mut Counters) -> DpRay {
        if let Some(m) = &self.signals {
            return self.load_ray_per_signal(m, ray, c);
        }
        with_scalar!(self.format, S => DpRay {
            format: self.format,
            origin: words::<S>(ray.origin, c),
            dir: words::<S>(ray.dir, c),
            signal_fracs: None,
        })
    }

    /// [`Datapath::load_ray`] per signal group (out of line: the uniform load stays small).
    #[inline(never)]
    fn load_ray_per_signal(&self, m: &MixedDatapath, ray: &Ray, c: &mut Counters) -> DpRay {
        let mut sc = SignalCounters::default();
        let (origin, dir, fracs) = m.load_ray(ray, &mut sc).to_words();
        *c += sc.total();
        DpRay {
            format: self.format,
            origin,
            dir,
            signal_fracs: Some(fracs),
        }
    }

    /// The intersect test, bit-true in the datapath's format; the result is converted back to
    /// `f64` exactly. A ray or shape loaded in another format counts `invalid` and misses.
    /// [`Datapath::intersect_outcome`] also says where the test was decided.
    #[inline]
    pub fn intersect(&self, ray: &DpRay, shape: &DpShape, c: &mut Counters) -> Option<Hit> {
        self.intersect_outcome(ray, shape, c).hit
    }

    /// The intersect test with the stage that decided it ([`Outcome`]): the branch the
    /// format's own values took, which is what times the test.
    pub fn intersect_outcome(&self, ray: &DpRay, shape: &DpShape, c: &mut Counters) -> Outcome {
        if self.signals.is_some()
            || ray.signal_fracs.is_some()
            || shape.signal_fracs.is_some()
            || ray.format != self.format
            || shape.format != self.format
        {
            return self.intersect_other(ray, shape, c);
        }
        with_scalar!(self.format, S => self.intersect_as::<S>(ray, shape, c))
    }

    /// Off the uniform path: the per-signal test, or a ray or shape loaded by another
    /// datapath (counted invalid, a miss). Kept out of line so the uniform test stays small.
    #[inline(never)]
    fn intersect_other(&self, ray: &DpRay, shape: &DpShape, c: &mut Counters) -> Outcome {
        if let (Some(m), Some(rf), Some(sf)) = (&self.signals, ray.signal_fracs, shape.signal_fracs)
        {
            let r = MixedRay::from_words(ray.origin, ray.dir, rf);
            let s = MixedShape::from_words(shape.kind, sf);
            let mut sc = SignalCounters::default();
            let o = m.intersect_outcome(&r, &s, &mut sc);
            *c += sc.total();
            return o;
        }
        c.invalid += 1;
        Outcome {
            hit: None,
            miss: Some(super::decision::Miss::DepthOutOfRange),
            overflows_discarded: 0,
        }
    }

    /// Load `ray` and `shape` and test them (convenience for single tests).
    pub fn test(&self, ray: &Ray, shape: &Shape, c: &mut Counters) -> Option<Hit> {
        self.test_outcome(ray, shape, c).hit
    }

    /// [`Datapath::test`] with the stage that decided it.
    pub fn test_outcome(&self, ray: &Ray, shape: &Shape, c: &mut Counters) -> Outcome {
        let r = self.load_ray(ray, c);
        let s = self.load_shape(shape, c);
        self.intersect_outcome(&r, &s, c)
    }

    #[inline]
    fn intersect_as<S: Scalar>(&self, ray: &DpRay, shape: &DpShape, c: &mut Counters) -> Outcome {
        let o = vec_of::<S>(ray.origin);
        let d = vec_of::<S>(ray.dir);
        let t_max = S::from_word(self.t_max);
        let mut discarded = 0;
        let decided = match shape.kind {
            DpShapeKind::Sphere { center, radius } => sphere_t(
                self.algorithm,
                o,
                d,
                vec_of::<S>(center),
                S::from_word(radius),
                S::from_word(self.t_min_sphere),
                t_max,
                c,
                &mut discarded,
            )
            .map(|t| (t, ShapeTag::Sphere)),
            DpShapeKind::Plane { normal, distance } => plane_t(
                o,
                d,
                vec_of::<S>(normal),
                S::from_word(distance),
                S::from_word(self.tolerance),
                S::from_word(self.t_min_plane),
                t_max,
                c,
                &mut discarded,
            )
            .map(|t| (t, ShapeTag::Plane)),
            DpShapeKind::Triangle {
                p,
                normal,
                distance,
                axis,
            } => triangle_t(
                self.algorithm,
                o,
                d,
                &triangle_regs::<S>(p, normal, distance, axis),
                S::from_word(self.tolerance),
                S::from_word(self.t_min_plane),
                t_max,
                c,
                &mut discarded,
            )
            .map(|t| (t, ShapeTag::Triangle)),
        };
        let hit = decided.map(|(t, tag)| {
            let p = point_at(o, d, t, c);
            Hit {
                t: t.to_host(),
                point: DVec3::new(p[0].to_host(), p[1].to_host(), p[2].to_host()),
                shape: tag,
            }
        });
        Outcome::of(hit, discarded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(z: f64, r: f64) -> Shape {
        Shape::Sphere {
            center: DVec3::new(0.0, 0.0, z),
            radius: r,
        }
    }

    #[test]
    fn every_format_hits_the_simple_cases() {
        let ray = Ray::new(DVec3::ZERO, DVec3::Z);
        for f in Format::all() {
            for a in Algorithm::ALL {
                let dp = Datapath::new(f, a);
                let mut c = Counters::default();
                let h = dp.test(&ray, &sphere(10.0, 2.0), &mut c).unwrap();
                assert_eq!(
                    (h.t, h.point, h.shape),
                    (8.0, DVec3::new(0.0, 0.0, 8.0), ShapeTag::Sphere),
                    "{f} {a}"
                );
                // Inside: the far side.
                let h = dp.test(&ray, &sphere(1.0, 3.0), &mut c).unwrap();
                assert_eq!(h.t, 4.0, "{f} {a}");
                // Behind: miss.
                assert_eq!(dp.test(&ray, &sphere(-10.0, 2.0), &mut c), None, "{f} {a}");
                let plane = Shape::Plane {
                    normal: DVec3::Z,
                    distance: 4.0,
                };
                assert_eq!(dp.test(&ray, &plane, &mut c).unwrap().t, 4.0);
                let parallel = Shape::Plane {
                    normal: DVec3::X,
                    distance: 4.0,
                };
                assert_eq!(dp.test(&ray, &parallel, &mut c), None);
                assert!(!c.any(), "{f} {a}: {c:?}");
            }
        }
    }

    #[test]
    fn t_range_is_applied() {
        let ray = Ray::new(DVec3::ZERO, DVec3::Z);
        let dp = Datapath::new(Format::F32, Algorithm::Robust).with_t_range(9.0, 11.0);
        let mut c = Counters::default();
        // Near root 8 is below t_min: the far root 12 is above t_max -> miss.
        assert_eq!(dp.test(&ray, &sphere(10.0, 2.0), &mut c), None);
        let dp = dp.with_t_range(9.0, 13.0);
        assert_eq!(dp.test(&ray, &sphere(10.0, 2.0), &mut c).unwrap().t, 12.0);
    }

    #[test]
    fn mismatched_formats_are_invalid() {
        let a = Datapath::new(Format::F32, Algorithm::Robust);
        let b = Datapath::new(Format::F64, Algorithm::Robust);
        let mut c = Counters::default();
        let r = a.load_ray(&Ray::new(DVec3::ZERO, DVec3::Z), &mut c);
        let s = b.load_shape(&sphere(5.0, 1.0), &mut c);
        assert_eq!(b.intersect(&r, &s, &mut c), None);
        assert_eq!(c.invalid, 1);
    }
}
