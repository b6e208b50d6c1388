//! Normal perturbation (POV-Ray 3.7's `Perturb_Normal`): the dedicated formulas of `bumps`,
//! `dents`, `ripples`, `waves`, `wrinkles` and `quilted`, and for every other pattern the slope
//! of its values sampled at the four corners of a small tetrahedron.

use super::noise::{dnoise, noise_with};
use super::patterns::quilted_offset;
use super::warp::Warps;
use super::wave::{cycloidal, single, WaveModifiers};
use super::wave_sources::WaveSources;
use super::{evaluate_unwarped, warp_point, Pattern};
use glam::DVec3;

/// POV-Ray's default `accuracy` of slope-based normals (stored in single precision).
pub const DEFAULT_ACCURACY: f64 = 0.02;

/// Directions of the tetrahedron the slope-based normals sample, data from POV-Ray 3.7,
/// normal.cpp.
const TETRAHEDRON: [DVec3; 4] = [
    DVec3::new(0.942809041, -0.333333333, 0.0),
    DVec3::new(-0.471404521, -0.333333333, 0.816496581),
    DVec3::new(-0.471404521, -0.333333333, -0.816496581),
    DVec3::new(0.0, 1.0, 0.0),
];

/// POV-Ray normalises by multiplying with the reciprocal length.
#[inline]
fn unit(v: DVec3) -> DVec3 {
    let k = 1.0 / (v.x * v.x + v.y * v.y + v.z * v.z).sqrt();
    DVec3::new(v.x * k, v.y * k, v.z * k)
}

/// `normal { pattern amount }` applied to `normal` at pattern-space point `p`, with POV-Ray's
/// default accuracy and 10 wave sources. `normal` is the surface normal in pattern space; the
/// result is the perturbed unit normal in pattern space (transform it back as a normal and
/// renormalise). `amount` is the bump size (POV-Ray keeps it in single precision).
pub fn perturb_normal(
    pattern: &Pattern,
    amount: f64,
    p: DVec3,
    normal: DVec3,
    warps: &Warps,
    waves: &WaveModifiers,
) -> DVec3 {
    perturb_normal_with(
        pattern,
        amount,
        DEFAULT_ACCURACY,
        p,
        normal,
        warps,
        waves,
        WaveSources::standard(),
    )
}

/// [`perturb_normal`] with an explicit `accuracy` (the sampling distance of slope-based normals)
/// and wave sources.
#[allow(clippy::too_many_arguments)]
pub fn perturb_normal_with(
    pattern: &Pattern,
    amount: f64,
    accuracy: f64,
    p: DVec3,
    normal: DVec3,
    warps: &Warps,
    waves: &WaveModifiers,
    sources: &WaveSources,
) -> DVec3 {
    let amount = single(amount);
    // Into pattern space: POV-Ray normalises before and after its (here empty) warp chain.
    let mut n = unit(unit(normal));
    let q = warp_point(pattern, p, warps);
    let add = |n: &mut DVec3, k: f64, v: DVec3| {
        n.x += k * v.x;
        n.y += k * v.y;
        n.z += k * v.z;
    };
    match *pattern {
        Pattern::Bumps => add(&mut n, amount, dnoise(q)),
        Pattern::Dents => {
            let s = noise_with(q, warps.noise_generator);
            add(&mut n, s * s * s * amount, dnoise(q));
        }
        Pattern::Ripples | Pattern::Waves => {
            let ripples = matches!(pattern, Pattern::Ripples);
            let (f, ph) = (single(waves.frequency), single(waves.phase));
            let count = sources.len() as f64;
            for (c, wf) in sources.centres.iter().zip(&sources.frequencies) {
                let d = q - *c;
                let mut len = d.length();
                if len == 0.0 {
                    len = 1.0;
                }
                let s = if ripples {
                    cycloidal(len * f + ph) * amount
                } else {
                    cycloidal(len * f * wf + ph) * amount / wf
                };
                add(&mut n, s / (len * count), d);
            }
        }
        Pattern::Wrinkles => {
            let mut sum = DVec3::ZERO;
            let mut scale = 1.0;
            for _ in 0..10 {
                let v = dnoise(q * scale);
                sum.x += (v.x / scale).abs();
                sum.y += (v.y / scale).abs();
                sum.z += (v.z / scale).abs();
                scale *= 2.0;
            }
            add(&mut n, amount, sum);
        }
        Pattern::Quilted { control0, control1 } => {
            add(&mut n, amount, quilted_offset(q, control0, control1))
        }
        _ => {
            // Slope of the pattern's values: sampled around the warped centre (the samples
            // themselves are not warped again), weighted by POV-Ray's fudge factor.
            let delta = single(accuracy);
            let k = amount * -5.0 * (0.02 / delta);
            for dir in TETRAHEDRON {
                let s = DVec3::new(
                    q.x + delta * dir.x,
                    q.y + delta * dir.y,
                    q.z + delta * dir.z,
                );
                let v = evaluate_unwarped(pattern, s, warps, waves, sources);
                add(&mut n, v * k, dir);
            }
        }
    }
    unit(unit(n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_amount_leaves_normal() {
        let n = DVec3::new(0.0, 0.0, -1.0);
        let p = DVec3::new(0.3, 0.4, 0.5);
        for pat in [
            Pattern::Bumps,
            Pattern::Dents,
            Pattern::Ripples,
            Pattern::Waves,
            Pattern::Wrinkles,
        ] {
            let r = perturb_normal(
                &pat,
                0.0,
                p,
                n,
                &Warps::default(),
                &WaveModifiers::default(),
            );
            assert!((r - n).length() < 1e-12, "{pat:?}");
        }
    }

    #[test]
    fn bumps_adds_scaled_dnoise() {
        let n = DVec3::new(0.0, 1.0, 0.0);
        let p = DVec3::new(1.3, -0.4, 2.5);
        let r = perturb_normal(
            &Pattern::Bumps,
            0.5,
            p,
            n,
            &Warps::default(),
            &WaveModifiers::default(),
        );
        let expected = (n + 0.5 * dnoise(p)).normalize();
        assert!((r - expected).length() < 1e-12);
        assert!((r.length() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn flat_pattern_regions_do_not_perturb() {
        // Inside a checker square the four samples agree; the tetrahedron directions sum to
        // (nearly) zero, so the normal is unchanged.
        let n = DVec3::new(0.0, 0.0, -1.0);
        let r = perturb_normal(
            &Pattern::Checker,
            1.0,
            DVec3::new(0.5, 0.5, 0.5),
            n,
            &Warps::default(),
            &Pattern::Checker.default_waves(),
        );
        assert!((r - n).length() < 1e-6);
        // A gradient tilts the normal against the direction of increase.
        let g = Pattern::Gradient(DVec3::X);
        let r = perturb_normal(
            &g,
            1.0,
            DVec3::new(0.5, 0.5, 0.0),
            n,
            &Warps::default(),
            &WaveModifiers::default(),
        );
        assert!(r.x < -0.01);
    }

    /// Diffuse intensities POV-Ray 3.7 renders (16-bit) for a white plane facing -z under three
    /// parallel lights, i.e. `N . L` of the perturbed normal.
    #[test]
    fn matches_povray_renders() {
        let lights = [
            DVec3::new(0.0, 0.0, -1.0),
            DVec3::new(1.0, 0.0, -1.0).normalize(),
            DVec3::new(0.0, 1.0, -1.0).normalize(),
        ];
        let points = [
            DVec3::new(-1.35625, 0.83125, 0.37),
            DVec3::new(0.83125, -0.60625, 0.37),
        ];
        let t = Warps::with_turbulence(DVec3::splat(0.4));
        let d = Warps::default();
        // Per light, the values at the two points.
        let cases: [(Pattern, f64, Warps, [[f64; 2]; 3]); 4] = [
            (
                Pattern::Bumps,
                0.5,
                d,
                [
                    [0.933639, 0.993271],
                    [0.408255, 0.636805],
                    [0.633860, 0.653285],
                ],
            ),
            (
                Pattern::Ripples,
                0.6,
                d,
                [
                    [0.999573, 0.995911],
                    [0.707805, 0.641855],
                    [0.686275, 0.718059],
                ],
            ),
            (
                Pattern::Marble,
                0.5,
                t,
                [
                    [0.970886, 0.992294],
                    [0.849958, 0.618845],
                    [0.730999, 0.673091],
                ],
            ),
            (
                Pattern::Wrinkles,
                0.7,
                d,
                [
                    [0.762890, 0.883482],
                    [0.990982, 0.904082],
                    [0.610910, 0.802716],
                ],
            ),
        ];
        for (pattern, amount, warps, values) in cases {
            for (l, row) in lights.iter().zip(values) {
                for (p, v) in points.iter().zip(row) {
                    let n = perturb_normal(
                        &pattern,
                        amount,
                        *p,
                        DVec3::new(0.0, 0.0, -1.0),
                        &warps,
                        &pattern.default_waves(),
                    );
                    let got = n.dot(*l).clamp(0.0, 1.0);
                    assert!((got - v).abs() < 1e-5, "{pattern:?} at {p}: {got} vs {v}");
                }
            }
        }
    }
}
