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
    let mut cmp = RowComparison::new(test.width, test.height);
    let w = test.width as usize;
    for j in 0..test.height as usize {
        let (px, bytes) = (j * w..(j + 1) * w, j * w * 3..(j + 1) * w * 3);
        cmp.add_row(
            &a.as_raw()[bytes.clone()],
            &test.object[px.clone()],
            &test.depth[px.clone()],
            &b.as_raw()[bytes],
            &reference.object[px.clone()],
            &reference.depth[px],
        );
    }
    Ok(cmp.finish())
}

/// [`compare`] a row at a time, from the top: each row's 8-bit colours, objects and depths of
/// the test render and of the reference. Keeps only the error map.
pub struct RowComparison {
    map: RgbImage,
    row: usize,
    sum_sq: u64,
    cmp: Comparison,
    depth_error_sum: f64,
}

impl RowComparison {
    /// A comparison of two `width` x `height` renders.
    pub fn new(width: u32, height: u32) -> Self {
        RowComparison {
            map: RgbImage::new(width, height),
            row: 0,
            sum_sq: 0,
            cmp: Comparison {
                psnr_db: None,
                pixels_differing: 0,
                hit_mismatches: 0,
                max_abs_depth_error: 0.0,
                mean_abs_depth_error: None,
                pixels_hit_by_both: 0,
            },
            depth_error_sum: 0.0,
        }
    }

    /// Adds the next row: `a`, `b` the 8-bit RGB bytes of the test and reference rows.
    pub fn add_row(
        &mut self,
        a: &[u8],
        test_object: &[Option<u32>],
        test_depth: &[Option<f64>],
        b: &[u8],
        reference_object: &[Option<u32>],
        reference_depth: &[Option<f64>],
    ) {
        let w = self.map.width() as usize;
        let start = self.row * w * 3;
        self.row += 1;
        let out_row = &mut self.map.as_mut()[start..start + w * 3];
        let cmp = &mut self.cmp;
        for (p, q) in a.iter().zip(b) {
            let d = i64::from(*p) - i64::from(*q);
            self.sum_sq += (d * d) as u64;
        }
        for (k, ((pa, pb), out)) in a
            .chunks_exact(3)
            .zip(b.chunks_exact(3))
            .zip(out_row.chunks_exact_mut(3))
            .enumerate()
        {
            let diff = (0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0);
            if test_object[k] != reference_object[k] {
                cmp.hit_mismatches += 1;
                out.copy_from_slice(&[255, 255, 255]);
            } else {
                if let (Some(t), Some(r)) = (test_depth[k], reference_depth[k]) {
                    cmp.max_abs_depth_error = cmp.max_abs_depth_error.max((t - r).abs());
                    self.depth_error_sum += (t - r).abs();
                    cmp.pixels_hit_by_both += 1;
                }
                if diff > 0 {
                    out.copy_from_slice(&[(96 + 16 * u32::from(diff)).min(255) as u8, 0, 0]);
                }
            }
            if diff > 0 {
                cmp.pixels_differing += 1;
            }
        }
    }

    /// The comparison and the error map.
    pub fn finish(self) -> (Comparison, RgbImage) {
        let mut cmp = self.cmp;
        let len = self.map.as_raw().len();
        cmp.psnr_db = (self.sum_sq > 0).then(|| {
            let mse = self.sum_sq as f64 / len as f64;
            10.0 * (255.0f64 * 255.0 / mse).log10()
        });
        cmp.mean_abs_depth_error = (cmp.pixels_hit_by_both > 0)
            .then(|| self.depth_error_sum / cmp.pixels_hit_by_both as f64);
        (cmp, self.map)
    }
}
