//! One test as `rtaccel intersect` prints it ([`intersect_report`]).

use serde::Serialize;

use crate::algorithm::Algorithm;
use crate::arith::counters::Counters;
use crate::arith::format::{FormatChoice, FormatError};
use crate::geom::{Ray, Shape};

use super::intersect::Datapath;

/// One test as the CLI's `rtaccel intersect` prints it (field order is the JSON's).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IntersectReport {
    /// Whether the ray hit.
    pub hit: bool,
    /// Depth of the hit.
    pub t: Option<f64>,
    /// Hit point.
    pub point: Option<[f64; 3]>,
    /// `"sphere"` or `"plane"`: the shape path that ran.
    pub shape: &'static str,
    /// Overflows counted during the test (loading included).
    pub overflows: u64,
    /// Divisions by zero counted.
    pub div_by_zero: u64,
    /// Invalid operations counted.
    pub invalid: u64,
    /// The format used (`auto` resolved).
    pub format: String,
    /// The ray-sphere algorithm.
    pub algorithm: &'static str,
}

impl IntersectReport {
    /// One line of JSON: `{"hit":true,"t":8.0,"point":[0.0,0.0,8.0],"shape":"sphere",...}`.
    pub fn to_json(&self) -> String {
        // Serialising plain numbers, strings and options cannot fail.
        serde_json::to_string(self).unwrap_or_default()
    }
}

/// Run one test through the datapath (the CLI's `rtaccel intersect`). `auto` resolves from this
/// shape and this ray's origin; a hit counts beyond `t_min` (scene units, rounded to the
/// format as [`super::bounds`] states; [`super::DEPTH_TOLERANCE`] is POV-Ray 3.7's).
///
/// ```
/// use glam::DVec3;
/// use modules::datapath::{intersect_report, DEPTH_TOLERANCE};
/// use modules::geom::{Ray, Shape};
/// use modules::Algorithm;
///
/// let ray = Ray::new(DVec3::ZERO, DVec3::Z);
/// let plane = Shape::Plane { normal: DVec3::Z, distance: 4.0 };
/// let q16 = "q16.16".parse().unwrap();
/// let rep = intersect_report(q16, Algorithm::Robust, &ray, &plane, DEPTH_TOLERANCE).unwrap();
/// assert_eq!(
///     rep.to_json(),
///     r#"{"hit":true,"t":4.0,"point":[0.0,0.0,4.0],"shape":"plane","overflows":0,"div_by_zero":0,"invalid":0,"format":"q16.16","algorithm":"robust"}"#
/// );
/// ```
pub fn intersect_report(
    format: FormatChoice,
    algorithm: Algorithm,
    ray: &Ray,
    shape: &Shape,
    t_min: f64,
) -> Result<IntersectReport, FormatError> {
    let format = format.resolve(
        std::slice::from_ref(shape),
        ray.origin.abs().max_element(),
        algorithm,
    )?;
    let dp = Datapath::of(format, algorithm).with_t_range(t_min, f64::INFINITY);
    let mut c = Counters::default();
    let hit = dp.test(ray, shape, &mut c);
    Ok(IntersectReport {
        hit: hit.is_some(),
        t: hit.map(|h| h.t),
        point: hit.map(|h| h.point.to_array()),
        shape: shape.tag().name(),
        overflows: c.overflows,
        div_by_zero: c.div_by_zero,
        invalid: c.invalid,
        format: format.to_string(),
        algorithm: algorithm.name(),
    })
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;
    use crate::datapath::DEPTH_TOLERANCE;

    fn sphere(z: f64, r: f64) -> Shape {
        Shape::Sphere {
            center: DVec3::new(0.0, 0.0, z),
            radius: r,
        }
    }

    #[test]
    fn report_counts_textbook_overflow_and_auto_avoids_it() {
        // A unit sphere 200 away: textbook's c = m·m − r² ~ 4e4 exceeds q16.16 (max 32768).
        let ray = Ray::new(DVec3::ZERO, DVec3::Z);
        let s = sphere(200.0, 1.0);
        let q16 = "q16.16".parse().unwrap();
        let rep = intersect_report(q16, Algorithm::Textbook, &ray, &s, DEPTH_TOLERANCE).unwrap();
        assert!(rep.overflows > 0, "{rep:?}");
        assert!(rep.to_json().contains(r#""shape":"sphere""#));
        let rep = intersect_report(q16, Algorithm::Robust, &ray, &s, DEPTH_TOLERANCE).unwrap();
        assert_eq!((rep.hit, rep.t, rep.overflows), (true, Some(199.0), 0));
        let rep = intersect_report(
            FormatChoice::Auto,
            Algorithm::Textbook,
            &ray,
            &s,
            DEPTH_TOLERANCE,
        )
        .unwrap();
        assert_eq!(
            (rep.t, rep.overflows, rep.format.as_str()),
            (Some(199.0), 0, "q24.8")
        );
        let miss = intersect_report(
            q16,
            Algorithm::Robust,
            &ray,
            &sphere(-5.0, 1.0),
            DEPTH_TOLERANCE,
        )
        .unwrap();
        assert_eq!(
            miss.to_json(),
            r#"{"hit":false,"t":null,"point":null,"shape":"sphere","overflows":0,"div_by_zero":0,"invalid":0,"format":"q16.16","algorithm":"robust"}"#
        );
    }
}
