//! How a render differs from a reference render: PSNR, pixels, hits and depths, and the error
//! map.

use image::RgbImage;

use super::frame::{Render, RenderError};

/// How a render differs from a reference render of the same scene.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// PSNR of the 8-bit images in dB (all channels); `None` when identical (infinite).
    pub psnr_db: Option<f64>,
    /// Pixels whose 8-bit colour differs.
    pub pixels_differing: u64,
    /// Pixels where one render hit an object and the other did not, or hit another object.
    pub hit_mismatches: u64,
    /// Largest |depth - reference depth| over pixels where both hit the same object.
    pub max_abs_depth_error: f64,
    /// Mean |depth - reference depth| over those pixels; `None` if there are none.
    pub mean_abs_depth_error: Option<f64>,
    /// Pixels where both hit the same object (the depth errors are over these).
    pub pixels_hit_by_both: u64,
}

/// PSNR in dB of two 8-bit RGB images of equal size; `None` if they are identical.
pub fn psnr(a: &RgbImage, b: &RgbImage) -> Result<Option<f64>, RenderError> {
    if a.dimensions() != b.dimensions() {
        return Err(RenderError::SizeMismatch(
            a.width(),
            a.height(),
            b.width(),
            b.height(),
        ));
    }
    let mut sum = 0u64;
    for (p, q) in a.as_raw().iter().zip(b.as_raw()) {
        let d = i64::from(*p) - i64::from(*q);
        sum += (d * d) as u64;
    }
    if sum == 0 {
        return Ok(None);
    }
    let mse = sum as f64 / a.as_raw().len() as f64;
    Ok(Some(10.0 * (255.0f64 * 255.0 / mse).log10()))
}

/// Compares `test` with `reference` per pixel and draws the error map: black where the 8-bit
/// colours agree, red with brightness 96 + 16·(largest channel difference) (saturating) where they
/// differ, white where the primary rays hit different objects (or one missed).
pub fn compare(test: &Render, reference: &Render) -> Result<(Comparison, RgbImage), RenderError> {
    if (test.width, test.height) != (reference.width, reference.height) {
        return Err(RenderError::SizeMismatch(
            test.width,
            test.height,
            reference.width,
            reference.height,
        ));
    }
    let (a, b) = (test.to_rgb8(), reference.to_rgb8());
    let mut map = RgbImage::new(test.width, test.height);
    let mut cmp = Comparison {
        psnr_db: psnr(&a, &b)?,
        pixels_differing: 0,
        hit_mismatches: 0,
        max_abs_depth_error: 0.0,
        mean_abs_depth_error: None,
        pixels_hit_by_both: 0,
    };
    let mut depth_error_sum = 0.0;
    for (k, ((pa, pb), out)) in a.pixels().zip(b.pixels()).zip(map.pixels_mut()).enumerate() {
        let diff = (0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0);
        if test.object[k] != reference.object[k] {
            cmp.hit_mismatches += 1;
            *out = image::Rgb([255, 255, 255]);
        } else {
            if let (Some(t), Some(r)) = (test.depth[k], reference.depth[k]) {
                cmp.max_abs_depth_error = cmp.max_abs_depth_error.max((t - r).abs());
                depth_error_sum += (t - r).abs();
                cmp.pixels_hit_by_both += 1;
            }
            if diff > 0 {
                *out = image::Rgb([(96 + 16 * u32::from(diff)).min(255) as u8, 0, 0]);
            }
        }
        if diff > 0 {
            cmp.pixels_differing += 1;
        }
    }
    cmp.mean_abs_depth_error =
        (cmp.pixels_hit_by_both > 0).then(|| depth_error_sum / cmp.pixels_hit_by_both as f64);
    Ok((cmp, map))
}
