//! POV-Ray 3.7's texture patterns in `f64`: noise and turbulence, the pattern functions, wave
//! types, colour maps and normal perturbation, reproducing POV-Ray's arithmetic so that pigments
//! and bumps land where POV-Ray puts them.
//!
//! The pipeline for a pigment at a point already in pattern space (the object's and pigment's
//! inverse transforms applied, as POV-Ray applies them before any turbulence):
//!
//! 1. [`warp_point`]: the classic `turbulence` warp (skipped by marble and wood, which use the
//!    turbulence inside their own formula);
//! 2. the pattern's raw value;
//! 3. [`WaveModifiers::apply`]: `frequency`, `phase` and wave type (not for block patterns);
//! 4. [`ColorMap::lookup`] on the result.
//!
//! Steps 1 to 3 are [`evaluate`]; block patterns (`checker`, `hexagon`, `brick`) give 0, 1 or 2,
//! which is also [`block_index`], the entry of a list pigment (`checker color A color B`).
//!
//! ```
//! use glam::DVec3;
//! use testbenches::pattern::{evaluate, ColorMap, Pattern, WaveModifiers, Warps};
//! let marble = Pattern::Marble;
//! let waves = marble.default_waves(); // marble defaults to a triangle wave
//! let warps = Warps::with_turbulence(DVec3::splat(0.5));
//! let v = evaluate(&marble, DVec3::new(0.3, 0.2, 0.1), &warps, &waves);
//! assert!((0.0..=1.0).contains(&v));
//! let rgbft = ColorMap::default_for(&marble).lookup(v);
//! assert_eq!(rgbft[3], 0.0);
//! ```

mod bump;
mod color_map;
mod noise;
mod patterns;
mod random;
mod warp;
mod wave;
mod wave_sources;

pub use bump::{perturb_normal, perturb_normal_with, DEFAULT_ACCURACY};
pub use color_map::{Color5, ColorMap};
pub use noise::{dnoise, noise, noise_with, NoiseGenerator};
pub use warp::{dturbulence, turbulence, turbulence_warp, Warps};
pub use wave::{cycloidal, triangle_wave, WaveModifiers, WaveType};
pub use wave_sources::{WaveSources, DEFAULT_NUMBER_OF_WAVES};

use glam::DVec3;

/// A POV-Ray pattern with its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pattern {
    /// `agate`, with `agate_turb` (default 1).
    Agate {
        /// `agate_turb` scale of the built-in turbulence.
        turb: f64,
    },
    /// `bozo`: plain noise.
    Bozo,
    /// `boxed`: 1 at the origin falling to 0 on the unit cube's surface.
    Boxed,
    /// `brick`: 0 in the mortar, 1 in a brick.
    Brick {
        /// `brick_size` (default <8, 3, 4.5>).
        size: DVec3,
        /// `mortar` width (default 0.5).
        mortar: f64,
    },
    /// `bumps` as a pigment: plain noise.
    Bumps,
    /// `cells`: a random value per unit cube.
    Cells,
    /// `checker`: 0 or 1 alternating over unit cubes.
    Checker,
    /// `crackle` (Voronoi cells).
    Crackle {
        /// `form` weights of the nearest three distances (default <-1, 1, 0>).
        form: DVec3,
        /// `metric` exponent (default 2).
        metric: f64,
        /// `offset` added to the distances (default 0).
        offset: f64,
        /// `solid`: one noise value per cell.
        solid: bool,
    },
    /// `cylindrical`: 1 on the y axis falling to 0 at radius 1.
    Cylindrical,
    /// `dents` as a pigment: noise cubed.
    Dents,
    /// `gradient <v>`: position along `v` (normalised, as POV-Ray's parser does).
    Gradient(DVec3),
    /// `granite`: summed absolute noise.
    Granite,
    /// `hexagon`: 0, 1 or 2 over a tiling of hexagons in the x-z plane.
    Hexagon,
    /// `leopard`: squared mean of `sin` of the coordinates.
    Leopard,
    /// `mandel iterations` (exponent 2) in the x-y plane, with `exterior` and `interior`
    /// colouring types and factors (defaults: exterior 1, 1; interior 0, 1).
    Mandel {
        /// Maximum iterations.
        iterations: u32,
        /// `exterior` type (0..=8).
        exterior_type: u8,
        /// `exterior` factor.
        exterior_factor: f64,
        /// `interior` type (0..=6).
        interior_type: u8,
        /// `interior` factor.
        interior_factor: f64,
    },
    /// `marble`: x plus turbulence (triangle wave by default).
    Marble,
    /// `onion`: distance from the origin, repeating.
    Onion,
    /// `planar`: 1 on the x-z plane falling to 0 at |y| = 1.
    Planar,
    /// `quilted` with `control0` and `control1` (defaults 1, 1).
    Quilted {
        /// `control0`.
        control0: f64,
        /// `control1`.
        control1: f64,
    },
    /// `radial`: angle about the y axis.
    Radial,
    /// `ripples`: concentric waves from the wave sources.
    Ripples,
    /// `spherical`: 1 at the origin falling to 0 at distance 1.
    Spherical,
    /// `spiral1 arms`.
    Spiral1(i32),
    /// `spiral2 arms`.
    Spiral2(i32),
    /// `spotted`: plain noise.
    Spotted,
    /// `waves`: waves of varied frequency from the wave sources.
    Waves,
    /// `wood`: distance from the z axis plus turbulence (triangle wave by default).
    Wood,
    /// `wrinkles`: ten octaves of noise.
    Wrinkles,
}

impl Pattern {
    /// `agate` with POV-Ray's default `agate_turb 1`.
    pub fn agate() -> Self {
        Pattern::Agate { turb: 1.0 }
    }

    /// `brick` with POV-Ray's default size <8, 3, 4.5> and mortar 0.5.
    pub fn brick() -> Self {
        Pattern::Brick {
            size: DVec3::new(8.0, 3.0, 4.5),
            mortar: 0.5 - noise::EPSILON * 2.0,
        }
    }

    /// `crackle` with POV-Ray's defaults.
    pub fn crackle() -> Self {
        Pattern::Crackle {
            form: DVec3::new(-1.0, 1.0, 0.0),
            metric: 2.0,
            offset: 0.0,
            solid: false,
        }
    }

    /// `mandel iterations` with POV-Ray's default exterior and interior colouring.
    pub fn mandel(iterations: u32) -> Self {
        Pattern::Mandel {
            iterations,
            exterior_type: 1,
            exterior_factor: 1.0,
            interior_type: 0,
            interior_factor: 1.0,
        }
    }

    /// `quilted` with POV-Ray's default controls.
    pub fn quilted() -> Self {
        Pattern::Quilted {
            control0: 1.0,
            control1: 1.0,
        }
    }

    /// Whether this is a block pattern (`checker`, `hexagon`, `brick`), whose value selects a
    /// list entry rather than a colour-map position.
    pub fn is_block(&self) -> bool {
        matches!(
            self,
            Pattern::Checker | Pattern::Hexagon | Pattern::Brick { .. }
        )
    }

    /// Number of entries of a block pattern's list (2, 3, 2), 0 for other patterns.
    pub fn block_count(&self) -> usize {
        match self {
            Pattern::Checker | Pattern::Brick { .. } => 2,
            Pattern::Hexagon => 3,
            _ => 0,
        }
    }

    /// The modifiers POV-Ray gives this pattern when the scene sets none: triangle wave for
    /// marble, wood and the spirals; frequency 0 (no wrapping) for quilted and the block
    /// patterns; otherwise ramp wave, frequency 1, phase 0.
    pub fn default_waves(&self) -> WaveModifiers {
        match self {
            Pattern::Marble | Pattern::Wood | Pattern::Spiral1(_) | Pattern::Spiral2(_) => {
                WaveModifiers::with_wave(WaveType::Triangle)
            }
            Pattern::Quilted { .. }
            | Pattern::Checker
            | Pattern::Hexagon
            | Pattern::Brick { .. } => WaveModifiers {
                frequency: 0.0,
                ..Default::default()
            },
            _ => WaveModifiers::default(),
        }
    }

    /// Whether POV-Ray computes this pattern's normal with its own formula (`bumps`, `dents`,
    /// `ripples`, `waves`, `wrinkles`, `quilted`) rather than from the slope of its values.
    pub fn has_own_normal(&self) -> bool {
        matches!(
            self,
            Pattern::Bumps
                | Pattern::Dents
                | Pattern::Ripples
                | Pattern::Waves
                | Pattern::Wrinkles
                | Pattern::Quilted { .. }
        )
    }
}

/// The point at which `pattern` is evaluated: `p` after the classic turbulence warp (which
/// marble and wood skip, using their turbulence internally), clamped to POV-Ray's coordinate
/// limit.
pub fn warp_point(pattern: &Pattern, p: DVec3, warps: &Warps) -> DVec3 {
    let q = match pattern {
        Pattern::Marble | Pattern::Wood => p,
        _ => turbulence_warp(p, warps),
    };
    warp::clamp_coordinates(q)
}

/// The value POV-Ray 3.7 looks up in a colour map for `pattern` at pattern-space point `p`:
/// warp, raw value, then frequency/phase/wave. In [0, 1] for continuous patterns; block
/// patterns give their list index (0, 1 or 2) and ignore `waves`. Ripples and waves use POV-Ray's
/// default 10 wave sources.
pub fn evaluate(pattern: &Pattern, p: DVec3, warps: &Warps, waves: &WaveModifiers) -> f64 {
    evaluate_with_sources(pattern, p, warps, waves, WaveSources::standard())
}

/// [`evaluate`] with explicit ripple/wave sources (`global_settings { number_of_waves n }`).
pub fn evaluate_with_sources(
    pattern: &Pattern,
    p: DVec3,
    warps: &Warps,
    waves: &WaveModifiers,
    sources: &WaveSources,
) -> f64 {
    let q = warp_point(pattern, p, warps);
    evaluate_unwarped(pattern, q, warps, waves, sources)
}

/// The value at an already-warped point (POV-Ray's `Evaluate_TPat`).
pub(crate) fn evaluate_unwarped(
    pattern: &Pattern,
    q: DVec3,
    warps: &Warps,
    waves: &WaveModifiers,
    sources: &WaveSources,
) -> f64 {
    let raw = patterns::raw_value(pattern, q, warps, waves, sources);
    if pattern.is_block() {
        raw
    } else {
        waves.apply(raw)
    }
}

/// The list entry a block pattern selects at `p` (after turbulence): checker 0/1, hexagon
/// 0/1/2, brick 0 (mortar) / 1 (brick). `None` for patterns that are not block patterns.
pub fn block_index(pattern: &Pattern, p: DVec3, warps: &Warps) -> Option<usize> {
    if !pattern.is_block() {
        return None;
    }
    let q = warp_point(pattern, p, warps);
    let raw = patterns::raw_value(
        pattern,
        q,
        warps,
        &WaveModifiers::default(),
        WaveSources::standard(),
    );
    Some(raw as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(pattern: &Pattern, p: DVec3) -> f64 {
        evaluate(pattern, p, &Warps::default(), &pattern.default_waves())
    }

    #[test]
    fn checker_alternates_over_unit_cubes() {
        let c = Pattern::Checker;
        let w = Warps::default();
        assert_eq!(block_index(&c, DVec3::new(0.5, 0.5, 0.5), &w), Some(0));
        assert_eq!(block_index(&c, DVec3::new(1.5, 0.5, 0.5), &w), Some(1));
        assert_eq!(block_index(&c, DVec3::new(-0.5, 0.5, 0.5), &w), Some(1));
        assert_eq!(block_index(&c, DVec3::new(-0.5, -0.5, 0.5), &w), Some(0));
        // Boundaries belong to the upper cube; POV-Ray nudges by EPSILON so that a point a hair
        // below an integer also counts as on it.
        assert_eq!(block_index(&c, DVec3::new(1.0, 0.0, 0.0), &w), Some(1));
        assert_eq!(
            block_index(&c, DVec3::new(1.0 - 1e-11, 0.0, 0.0), &w),
            Some(1)
        );
        assert_eq!(
            block_index(&c, DVec3::new(1.0 - 1e-9, 0.0, 0.0), &w),
            Some(0)
        );
        assert_eq!(block_index(&Pattern::Marble, DVec3::ZERO, &w), None);
        assert_eq!(eval(&c, DVec3::new(1.5, 0.5, 0.5)), 1.0);
    }

    #[test]
    fn gradient_repeats_on_unit_interval() {
        let g = Pattern::Gradient(DVec3::X);
        for &(x, v) in &[
            (0.0, 0.0),
            (0.25, 0.25),
            (1.25, 0.25),
            (-0.25, 0.75),
            (3.5, 0.5),
        ] {
            let got = eval(&g, DVec3::new(x, 7.0, -3.0));
            assert!((got - v).abs() < 1e-9, "gradient at {x}: {got}");
        }
        // Non-unit vectors are normalised.
        let g2 = Pattern::Gradient(DVec3::new(0.0, 2.0, 0.0));
        assert!((eval(&g2, DVec3::new(0.0, 0.3, 0.0)) - 0.3).abs() < 1e-12);
    }

    #[test]
    fn hexagon_tiles() {
        let h = Pattern::Hexagon;
        let w = Warps::default();
        // The hexagon centred at the origin is 0; its neighbours along x (at 1.5) and along z
        // (at sqrt(3)) are the other two.
        assert_eq!(block_index(&h, DVec3::ZERO, &w), Some(0));
        let a = block_index(&h, DVec3::new(1.5, 0.0, 0.866), &w).unwrap();
        let b = block_index(&h, DVec3::new(0.0, 0.0, 1.732), &w).unwrap();
        assert!(a != 0 && b != 0 && a != b);
        // Periodic with period 3 in x and 3 sqrt(3) in z.
        for &(x, z) in &[(0.3, 0.2), (1.2, 0.7), (2.4, 2.0)] {
            let p = DVec3::new(x, 0.0, z);
            let q = DVec3::new(x + 3.0, 0.0, z + 5.196152424);
            assert_eq!(block_index(&h, p, &w), block_index(&h, q, &w));
        }
    }

    #[test]
    fn brick_mortar_and_courses() {
        let b = Pattern::brick();
        let w = Warps::default();
        // Inside a brick.
        assert_eq!(block_index(&b, DVec3::new(2.0, 1.5, 1.0), &w), Some(1));
        // The side joints of that course are at z = 4.5 k - 2.25 (here near z = 2.25).
        assert_eq!(block_index(&b, DVec3::new(2.0, 1.5, 2.0), &w), Some(0));
        // In the horizontal mortar just under y = 3.
        assert_eq!(block_index(&b, DVec3::new(2.0, 2.8, 2.0), &w), Some(0));
        // Vertical joint at x = 8 in the first course, shifted by 4 in the second.
        assert_eq!(block_index(&b, DVec3::new(7.8, 1.5, 1.0), &w), Some(0));
        assert_eq!(block_index(&b, DVec3::new(7.8, 4.5, 1.0), &w), Some(1));
        assert_eq!(block_index(&b, DVec3::new(3.8, 4.5, 1.0), &w), Some(0));
    }

    #[test]
    fn simple_shapes() {
        assert!((eval(&Pattern::Onion, DVec3::new(0.0, 1.3, 0.0)) - 0.3).abs() < 1e-9);
        assert!((eval(&Pattern::Spherical, DVec3::new(0.0, 0.3, 0.4)) - 0.5).abs() < 1e-12);
        assert_eq!(eval(&Pattern::Spherical, DVec3::new(0.0, 3.0, 0.0)), 0.0);
        assert!((eval(&Pattern::Planar, DVec3::new(5.0, -0.25, 2.0)) - 0.75).abs() < 1e-12);
        assert!((eval(&Pattern::Cylindrical, DVec3::new(0.6, 9.0, 0.0)) - 0.4).abs() < 1e-12);
        assert!((eval(&Pattern::Boxed, DVec3::new(0.1, -0.7, 0.3)) - 0.3).abs() < 1e-12);
        // Radial: 0.25 + (atan2(x, z) + pi) / 2 pi, then wrapped.
        // (0.25 + 1 wraps with POV-Ray's 1.00001.)
        assert!(
            (eval(&Pattern::Radial, DVec3::new(0.0, 0.0, -1.0)) - 1.25 % 1.00001).abs() < 1e-12
        );
        assert!((eval(&Pattern::Radial, DVec3::new(-1.0, 0.0, 0.0)) - 0.5).abs() < 1e-12);
        // Mandel: inside the set the default interior value 1; outside, escape iteration / max.
        assert_eq!(eval(&Pattern::mandel(30), DVec3::new(-0.5, 0.1, 0.0)), 1.0);
        // c = 1: z goes 1, 2, 5; the escape past radius 2 is seen at iteration index 1.
        assert!((eval(&Pattern::mandel(30), DVec3::new(1.0, 0.0, 0.0)) - 1.0 / 30.0).abs() < 1e-12);
        let l = eval(&Pattern::Leopard, DVec3::new(1.0, 2.0, 3.0));
        let s = (1f64.sin() + 2f64.sin() + 3f64.sin()) / 3.0;
        assert!((l - s * s).abs() < 1e-12);
    }

    #[test]
    fn marble_without_turbulence_is_triangle_of_x() {
        let m = Pattern::Marble;
        assert!((eval(&m, DVec3::new(0.25, 4.0, 1.0)) - 0.5).abs() < 1e-9);
        assert!((eval(&m, DVec3::new(0.5, 4.0, 1.0)) - 1.0).abs() < 1e-9);
        let wood = Pattern::Wood;
        assert!((eval(&wood, DVec3::new(0.3, 0.4, 9.0)) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn noise_patterns_stay_in_range() {
        let patterns = [
            Pattern::agate(),
            Pattern::Bozo,
            Pattern::Granite,
            Pattern::Wrinkles,
            Pattern::Dents,
            Pattern::Ripples,
            Pattern::Waves,
            Pattern::Cells,
            Pattern::crackle(),
            Pattern::quilted(),
            Pattern::Spiral1(3),
            Pattern::Spiral2(2),
        ];
        let w = Warps::with_turbulence(DVec3::splat(0.4));
        let mut s = 7u64;
        for _ in 0..300 {
            let mut r = || {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64) * 10.0 - 5.0
            };
            let p = DVec3::new(r(), r(), r());
            for pat in &patterns {
                let v = evaluate(pat, p, &w, &pat.default_waves());
                assert!((0.0..=1.0001).contains(&v), "{pat:?} at {p}: {v}");
            }
        }
    }

    #[test]
    fn turbulence_displaces_non_marble_patterns_only() {
        let w = Warps::with_turbulence(DVec3::splat(0.5));
        let p = DVec3::new(0.3, 0.7, 0.1);
        let q = warp_point(&Pattern::Bozo, p, &w);
        assert!(q != p);
        assert_eq!(warp_point(&Pattern::Marble, p, &w), p);
        assert_eq!(
            evaluate(&Pattern::Bozo, p, &w, &WaveModifiers::default()),
            noise(q)
        );
    }

    /// Values POV-Ray 3.7 renders (16-bit, gray `color_map`, so accurate to about 8e-6) for
    /// pigments at three points.
    #[test]
    fn matches_povray_renders() {
        let points = [
            DVec3::new(-3.0125, 1.8625, 0.37),
            DVec3::new(1.3625, -1.0125, 0.37),
            DVec3::new(-1.0125, -2.7625, 0.37),
        ];
        let t = |x: f64| Warps::with_turbulence(DVec3::splat(x));
        let d = Warps::default();
        let cases: [(Pattern, Warps, [f64; 3]); 14] = [
            (Pattern::Bozo, t(0.5), [0.823209, 0.484474, 0.556313]),
            (Pattern::Marble, t(0.8), [0.387243, 0.147677, 0.022812]),
            (Pattern::Wood, t(0.1), [0.266972, 0.561486, 0.226703]),
            (Pattern::Granite, d, [0.373541, 0.287129, 0.405005]),
            (Pattern::agate(), d, [0.899123, 0.959991, 0.772610]),
            (Pattern::Wrinkles, d, [0.759533, 0.358083, 0.639353]),
            (Pattern::Ripples, d, [0.476875, 0.549569, 0.460945]),
            (Pattern::Waves, d, [0.402365, 0.720027, 0.324956]),
            (Pattern::crackle(), d, [0.034989, 0.203616, 0.038743]),
            (Pattern::Cells, d, [0.481865, 0.939086, 0.981109]),
            (Pattern::Spiral1(3), d, [0.205356, 0.975280, 0.288808]),
            (Pattern::Dents, d, [0.496040, 0.127291, 0.138598]),
            (Pattern::Leopard, d, [0.157519, 0.026871, 0.081529]),
            (Pattern::mandel(30), d, [0.0, 0.0, 0.0]),
        ];
        for (pattern, warps, values) in cases {
            for (p, v) in points.iter().zip(values) {
                let got = evaluate(&pattern, *p, &warps, &pattern.default_waves());
                assert!((got - v).abs() < 1e-5, "{pattern:?} at {p}: {got} vs {v}");
            }
        }
    }
}
