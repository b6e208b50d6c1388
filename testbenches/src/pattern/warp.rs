//! Turbulence: POV-Ray 3.7's fractal sums of noise (`Turbulence`, `DTurbulence`) and the classic
//! `turbulence` warp that displaces a pattern's point before the pattern is evaluated.

use super::noise::{dnoise, noise_with, NoiseGenerator};
use super::wave::single;
use glam::DVec3;

/// A pattern's turbulence settings and noise generator.
///
/// `turbulence` is the displacement strength per axis (`turbulence <x, y, z>`, or `None` when the
/// pattern has none); `octaves`, `omega` and `lambda` shape the fractal sum whether or not a
/// displacement is given (agate always uses them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Warps {
    /// `turbulence` vector, `None` for no turbulence.
    pub turbulence: Option<DVec3>,
    /// Number of noise octaves (POV-Ray clamps to 1..=10; default 6).
    pub octaves: i32,
    /// Amplitude factor between octaves (default 0.5).
    pub omega: f64,
    /// Frequency factor between octaves (default 2).
    pub lambda: f64,
    /// The pattern's `noise_generator` (default 2).
    pub noise_generator: NoiseGenerator,
}

impl Default for Warps {
    fn default() -> Self {
        Warps {
            turbulence: None,
            octaves: 6,
            omega: 0.5,
            lambda: 2.0,
            noise_generator: NoiseGenerator::RangeCorrected,
        }
    }
}

impl Warps {
    /// Default settings with a turbulence vector.
    pub fn with_turbulence(turbulence: DVec3) -> Self {
        Warps {
            turbulence: Some(turbulence),
            ..Default::default()
        }
    }

    /// The turbulence vector, zero when there is none.
    pub fn strength(&self) -> DVec3 {
        self.turbulence.unwrap_or(DVec3::ZERO)
    }

    fn octaves(&self) -> i32 {
        self.octaves.clamp(1, 10)
    }
}

/// POV-Ray's `Turbulence`: a sum of `octaves` noise values at frequencies `lambda^i` with weights
/// `omega^i`. With generators 2 and 3 each term is `2 noise - 0.5` (the first clamped to [0, 1]).
/// Omega and lambda are rounded to single precision, as POV-Ray stores them.
pub fn turbulence(p: DVec3, warps: &Warps) -> f64 {
    let generator = warps.noise_generator;
    let stretched = generator != NoiseGenerator::Original;
    let term = |q: DVec3| {
        let n = noise_with(q, generator);
        if stretched {
            2.0 * n - 0.5
        } else {
            n
        }
    };
    let mut value = term(p);
    if stretched {
        value = value.clamp(0.0, 1.0);
    }
    let lambda = single(warps.lambda);
    let omega = single(warps.omega);
    let (mut l, mut o) = (lambda, omega);
    let octaves = warps.octaves();
    for i in 2..=octaves {
        value += o * term(p * l);
        if i < octaves {
            l *= lambda;
            o *= omega;
        }
    }
    value
}

/// POV-Ray's `DTurbulence`: the vector-valued fractal sum of [`dnoise`].
pub fn dturbulence(p: DVec3, warps: &Warps) -> DVec3 {
    let lambda = single(warps.lambda);
    let omega = single(warps.omega);
    let mut result = dnoise(p);
    let (mut l, mut o) = (lambda, omega);
    let octaves = warps.octaves();
    for i in 2..=octaves {
        let v = dnoise(p * l);
        result.x += o * v.x;
        result.y += o * v.y;
        result.z += o * v.z;
        if i < octaves {
            l *= lambda;
            o *= omega;
        }
    }
    result
}

/// The classic turbulence warp: the point displaced by `dturbulence * turbulence`. Without a
/// turbulence vector the point is returned unchanged.
pub fn turbulence_warp(p: DVec3, warps: &Warps) -> DVec3 {
    match warps.turbulence {
        Some(t) => {
            let d = dturbulence(p, warps);
            DVec3::new(p.x + d.x * t.x, p.y + d.y * t.y, p.z + d.z * t.z)
        }
        None => p,
    }
}

/// POV-Ray clamps warped coordinates to this magnitude.
const COORDINATE_LIMIT: f64 = 1.0e17;

/// Clamp each coordinate to POV-Ray's `COORDINATE_LIMIT`.
pub(crate) fn clamp_coordinates(p: DVec3) -> DVec3 {
    p.clamp(
        DVec3::splat(-COORDINATE_LIMIT),
        DVec3::splat(COORDINATE_LIMIT),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_octave_is_plain_noise() {
        let w = Warps {
            octaves: 1,
            noise_generator: NoiseGenerator::Original,
            ..Default::default()
        };
        let p = DVec3::new(0.3, 1.7, -2.2);
        assert_eq!(turbulence(p, &w), noise_with(p, NoiseGenerator::Original));
        assert_eq!(dturbulence(p, &w), dnoise(p));
    }

    #[test]
    fn octaves_add_scaled_terms() {
        let p = DVec3::new(0.3, 1.7, -2.2);
        let w = Warps {
            octaves: 2,
            ..Default::default()
        };
        let first = (2.0 * super::super::noise::noise(p) - 0.5).clamp(0.0, 1.0);
        let second = 0.5 * (2.0 * super::super::noise::noise(p * 2.0) - 0.5);
        assert!((turbulence(p, &w) - (first + second)).abs() < 1e-15);
        let d = dnoise(p) + 0.5 * dnoise(p * 2.0);
        assert!((dturbulence(p, &w) - d).length() < 1e-15);
    }

    #[test]
    fn warp_without_turbulence_is_identity() {
        let p = DVec3::new(1.0, 2.0, 3.0);
        assert_eq!(turbulence_warp(p, &Warps::default()), p);
        let w = Warps::with_turbulence(DVec3::new(0.5, 0.0, 0.0));
        let q = turbulence_warp(p, &w);
        assert_eq!((q.y, q.z), (p.y, p.z));
        assert!((q.x - p.x - 0.5 * dturbulence(p, &w).x).abs() < 1e-15);
    }
}
