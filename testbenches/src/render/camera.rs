//! Primary rays from POV-Ray's perspective and orthographic cameras.

use modules::geom::Ray;

use crate::scene::{Camera, Projection};

/// The primary ray through the centre of pixel `(i, j)` (column, row from the top), as POV-Ray
/// 3.7's `TracePixel::CreateCameraRay` builds it: from `location` through
/// `direction + x0·right + y0·up` (perspective), or along `direction` from
/// `location + x0·right + y0·up` (orthographic).
pub fn primary_ray(camera: &Camera, i: u32, j: u32, width: u32, height: u32) -> Ray {
    let (w, h) = (f64::from(width), f64::from(height));
    let x0 = (f64::from(i) + 0.5) / w - 0.5;
    let y0 = ((h - 1.0) - (f64::from(j) - 0.5)) / h - 0.5;
    match camera.projection {
        Projection::Perspective => Ray::new(
            camera.location,
            camera.direction + x0 * camera.right + y0 * camera.up,
        ),
        Projection::Orthographic => Ray::new(
            camera.location + x0 * camera.right + y0 * camera.up,
            camera.direction,
        ),
    }
}
