//! One test with a `tuned.toml` description, as `rtaccel intersect --format FILE` prints it
//! (the keys of [`IntersectReport`]; `format` is the description, every group named).

use crate::algorithm::Algorithm;
use crate::arith::format::{FormatChoice, FormatError};
use crate::datapath::{intersect_report, IntersectReport};
use crate::geom::{Ray, Shape};

use crate::arith::signals::TunedFormat;
use crate::datapath::mixed::{MixedDatapath, SignalCounters};

/// Runs one test with `format` (a uniform description through the uniform datapath, as
/// [`intersect_report`]); a hit counts beyond `t_min`.
///
/// ```
/// use glam::DVec3;
/// use modules::datapath::DEPTH_TOLERANCE;
/// use modules::geom::{Ray, Shape};
/// use modules::tuning::{parse_tuned, tuned_intersect_report};
/// use modules::Algorithm;
///
/// let f = parse_tuned("t.toml", "[signals]\ndefault = \"q12.12\"\ndir = \"q2.16\"").unwrap();
/// let ray = Ray::new(DVec3::ZERO, DVec3::Z);
/// let ball = Shape::Sphere { center: DVec3::new(0.0, 0.0, 10.0), radius: 2.0 };
/// let rep = tuned_intersect_report(&f, Algorithm::Robust, &ray, &ball, DEPTH_TOLERANCE).unwrap();
/// assert_eq!((rep.hit, rep.t, rep.overflows), (true, Some(8.0), 0));
/// assert!(rep.format.starts_with("origin=q12.12,dir=q2.16,"));
/// ```
pub fn tuned_intersect_report(
    format: &TunedFormat,
    algorithm: Algorithm,
    ray: &Ray,
    shape: &Shape,
    t_min: f64,
) -> Result<IntersectReport, FormatError> {
    let groups = match format.normalised() {
        TunedFormat::Signals(g) if g.as_uniform().is_none() => g,
        _ => {
            let f = format
                .as_uniform()
                .expect("a description that is not per-group is uniform");
            return intersect_report(FormatChoice::Exact(f), algorithm, ray, shape, t_min);
        }
    };
    let dp = MixedDatapath::new(groups, algorithm).with_t_min(t_min);
    let mut c = SignalCounters::default();
    let r = dp.load_ray(ray, &mut c);
    let s = dp.load_shape(shape, &mut c);
    let hit = dp.intersect(&r, &s, &mut c);
    let total = c.total();
    Ok(IntersectReport {
        hit: hit.is_some(),
        t: hit.map(|h| h.t),
        point: hit.map(|h| h.point.to_array()),
        shape: shape.tag().name(),
        overflows: total.overflows,
        div_by_zero: total.div_by_zero,
        invalid: total.invalid,
        format: format.to_string(),
        algorithm: algorithm.name(),
    })
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;
    use crate::arith::format::FixedFormat;
    use crate::arith::signals::SignalFormats;
    use crate::datapath::DEPTH_TOLERANCE;

    #[test]
    fn t_min_is_applied_and_uniform_is_the_uniform_report() {
        let ray = Ray::new(DVec3::ZERO, DVec3::Z);
        let ball = Shape::Sphere {
            center: DVec3::new(0.0, 0.0, 10.0),
            radius: 2.0,
        };
        let mut g = SignalFormats::uniform(FixedFormat::Q16_16);
        g.set(
            crate::tuning::Signal::Dir,
            crate::tuning::SignalFormat::new(2, 20).unwrap(),
        );
        let f = TunedFormat::Signals(g);
        let near = tuned_intersect_report(&f, Algorithm::Robust, &ray, &ball, DEPTH_TOLERANCE);
        assert_eq!(near.unwrap().t, Some(8.0));
        // Beyond the near root: the far one.
        let far = tuned_intersect_report(&f, Algorithm::Robust, &ray, &ball, 9.0).unwrap();
        assert_eq!(far.t, Some(12.0));
        let u = TunedFormat::Signals(SignalFormats::uniform(FixedFormat::Q16_16));
        let a = tuned_intersect_report(&u, Algorithm::Textbook, &ray, &ball, 9.0).unwrap();
        let b = intersect_report(
            FormatChoice::Exact("q16.16".parse().unwrap()),
            Algorithm::Textbook,
            &ray,
            &ball,
            9.0,
        )
        .unwrap();
        assert_eq!(a, b);
    }
}
