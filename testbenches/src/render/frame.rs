//! A rendered frame (colour, depth and object per pixel, the exceptions that touched it, the
//! counts), why a render fails, and the frame as the 8-bit sRGB image POV-Ray writes.

use glam::DVec3;
use image::RgbImage;
use modules::datapath::Counters;

/// Work done, counted as the seed counts it: every ray is tested against every object.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RenderCounts {
    /// One per pixel.
    pub primary_rays: u64,
    /// One per lit primary hit per light (`N·L >= EPSILON`).
    pub shadow_rays: u64,
    /// Reflected rays cast (`finish { reflection }`).
    pub reflected_rays: u64,
    /// Refracted and transmitted rays cast (filter, transmit).
    pub refracted_rays: u64,
    /// Every ray sent: primary, shadow (and their continuations through transparent
    /// objects), reflected and refracted.
    pub rays: u64,
    /// `rays x objects`: the accelerator's tests, counted as the seed counts them.
    pub intersection_tests: u64,
    /// Ray-object tests on the host (every ray against each host object's solid; 0 when the
    /// accelerator has every object of the scene).
    pub host_tests: u64,
    /// The host's primitive tests by shape (inside CSG and bounds each primitive counts).
    #[serde(skip)]
    pub host_tests_by_shape: crate::geometry::ShapeTests,
    /// Primary rays that hit an object.
    pub primary_hits: u64,
    /// Shadow rays blocked before reaching their light.
    pub shadow_rays_blocked: u64,
    /// Answers dropped because their depth or point was not finite (counted as misses).
    pub non_finite_hits: u64,
    /// Pixels a ray of which (primary or shadow) counted a fixed-point overflow.
    pub pixels_touched_by_overflow: u64,
    /// Pixels a ray of which counted an invalid operation (NaN, 0/0, √ of a negative).
    pub pixels_touched_by_invalid: u64,
    /// Pixels a ray of which counted a division by zero.
    pub pixels_touched_by_div_by_zero: u64,
}

/// Exceptions that touched one pixel (any of its rays), as bits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PixelExceptions(u8);

impl PixelExceptions {
    const OVERFLOW: u8 = 1;
    const DIV_BY_ZERO: u8 = 2;
    const INVALID: u8 = 4;

    /// Adds the exceptions `c` counted.
    pub fn add(&mut self, c: &Counters) {
        if c.overflows > 0 {
            self.0 |= Self::OVERFLOW;
        }
        if c.div_by_zero > 0 {
            self.0 |= Self::DIV_BY_ZERO;
        }
        if c.invalid > 0 {
            self.0 |= Self::INVALID;
        }
    }
    /// A ray of the pixel overflowed.
    pub fn overflow(self) -> bool {
        self.0 & Self::OVERFLOW != 0
    }
    /// A ray of the pixel divided by zero.
    pub fn div_by_zero(self) -> bool {
        self.0 & Self::DIV_BY_ZERO != 0
    }
    /// A ray of the pixel raised an invalid operation.
    pub fn invalid(self) -> bool {
        self.0 & Self::INVALID != 0
    }
    /// Any exception.
    pub fn any(self) -> bool {
        self.0 != 0
    }
}

/// A rendered frame: working-space colour, primary depth and object per pixel, and counts.
#[derive(Clone, Debug, PartialEq)]
pub struct Render {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Colour per pixel, row-major from the top-left, before clipping and gamma.
    pub color: Vec<DVec3>,
    /// Depth `t` of the primary hit per pixel.
    pub depth: Vec<Option<f64>>,
    /// Object index of the primary hit per pixel.
    pub object: Vec<Option<u32>>,
    /// Exceptions the pixel's rays counted (empty masks if the intersector reports none).
    pub exceptions: Vec<PixelExceptions>,
    /// Working gamma of the scene (`assumed_gamma`).
    pub assumed_gamma: f64,
    /// Largest |coordinate| of any ray origin sent (camera, shadow-ray starts): the `rays_bound`
    /// a number format must hold, known only after tracing (plane hits reach the horizon).
    pub max_abs_ray_origin: f64,
    /// Rays and tests.
    pub counts: RenderCounts,
    /// Per row, the index of its first primary ray among all rays sent (primary and shadow,
    /// in sending order): where a row starts in the accelerator's ray numbering.
    pub row_first_ray: Vec<u64>,
}

/// Why a render failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RenderError {
    /// The intersector refused the shapes.
    #[error("the intersector could not load the scene's {objects} objects: {reason}")]
    Load {
        /// Objects in the scene.
        objects: usize,
        /// The intersector's reason.
        reason: String,
    },
    /// The intersector answered a batch with the wrong number of results.
    #[error("the intersector answered {got} results for {sent} rays")]
    AnswerCount {
        /// Rays sent.
        sent: usize,
        /// Answers received.
        got: usize,
    },
    /// The intersector named an object that was not loaded.
    #[error("the intersector reported object {object}, but only {objects} were loaded")]
    BadObject {
        /// Reported index.
        object: u32,
        /// Loaded objects.
        objects: usize,
    },
    /// Zero-sized image.
    #[error("image size {width}x{height} is empty")]
    EmptyImage {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
    },
    /// Two renders of different sizes were compared.
    #[error("cannot compare a {0}x{1} render with a {2}x{3} one")]
    SizeMismatch(u32, u32, u32, u32),
}

/// sRGB transfer function (linear -> encoded), IEC 61966-2-1.
pub fn srgb_encode(linear: f64) -> f64 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// The 8-bit sRGB colour POV-Ray 3.7 writes for the working-space colour `c` of a scene with
/// working gamma `assumed_gamma`: each channel clipped to [0, 1], raised to `assumed_gamma`
/// (working space to linear), sRGB-encoded, rounded to nearest. `assumed_gamma` 0 is POV-Ray's
/// gamma mode of a pre-3.7 scene without `assumed_gamma`: no gamma handling at all, the
/// working value is written as it is.
pub fn encode_rgb8(c: DVec3, assumed_gamma: f64) -> [u8; 3] {
    let g = assumed_gamma;
    let enc = |v: f64| -> u8 {
        let c = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
        if g == 0.0 {
            return (c * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8;
        }
        let lin = if g == 1.0 { c } else { c.powf(g) };
        (srgb_encode(lin) * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8
    };
    [enc(c.x), enc(c.y), enc(c.z)]
}

/// [`encode_rgb8`] of each colour of `colors` into `out` (3 bytes a pixel).
pub fn encode_row(colors: &[DVec3], assumed_gamma: f64, out: &mut [u8]) {
    for (px, c) in out.chunks_exact_mut(3).zip(colors) {
        px.copy_from_slice(&encode_rgb8(*c, assumed_gamma));
    }
}

impl Render {
    /// The 8-bit sRGB image POV-Ray 3.7 would write ([`encode_rgb8`] of each pixel).
    pub fn to_rgb8(&self) -> RgbImage {
        let mut img = RgbImage::new(self.width, self.height);
        encode_row(&self.color, self.assumed_gamma, &mut img);
        img
    }
}
