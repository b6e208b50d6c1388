//! Validation: raw records -> a [`Scene`] whose invariants hold.

use glam::DVec3;
use modules::geom::Shape;

use super::cursor::PResult;
use super::description::{Camera, Finish, Object, Scene};
use super::error::{ErrorKind, Source, Span};
use super::raw::{RawCamera, RawScene, RawShape};

/// POV-Ray's `EPSILON` (frame.h), used for its degenerate-camera tests.
const POV_EPSILON: f64 = 1.0e-10;

/// Checks the raw records and builds the validated [`Scene`].
pub(crate) fn validate(src: &Source<'_>, raw: RawScene) -> PResult<Scene> {
    let invalid = |msg: String, span: Span, label: &str| {
        Err(src.error(ErrorKind::InvalidValue, msg, span, label, None))
    };
    let assumed_gamma = match raw.gamma {
        Some(g) if g.v <= 0.0 => {
            return invalid(
                format!("assumed_gamma must be > 0, found {}", g.v),
                g.span,
                "not > 0",
            )
        }
        Some(g) => g.v,
        None => 1.0,
    };
    let camera = camera(src, &raw.camera)?;
    let mut objects = Vec::with_capacity(raw.objects.len());
    for o in raw.objects {
        let shape = match o.shape {
            RawShape::Sphere { center, radius } => {
                if radius.v <= 0.0 {
                    return invalid(
                        format!("sphere radius must be > 0, found {}", radius.v),
                        radius.span,
                        "radius <= 0",
                    );
                }
                Shape::Sphere {
                    center: center.v,
                    radius: radius.v,
                }
            }
            RawShape::Plane { normal, distance } => {
                let len = normal.v.length();
                // POV-Ray: `if (len < EPSILON) Error("Degenerate plane normal.")`, then the
                // normal is normalised and the distance kept as written.
                if len.is_nan() || len < POV_EPSILON || !len.is_finite() {
                    return invalid(
                        "plane normal must not be zero".to_string(),
                        normal.span,
                        "zero normal",
                    );
                }
                Shape::Plane {
                    normal: normal.v / len,
                    distance: distance.v,
                }
            }
        };
        let d = Finish::default();
        let finish = Finish {
            ambient: o.finish.ambient.map_or(d.ambient, |a| a.v),
            diffuse: o.finish.diffuse.map_or(d.diffuse, |a| a.v),
            phong: o.finish.phong.map_or(d.phong, |a| a.v),
            phong_size: o.finish.phong_size.map_or(d.phong_size, |a| a.v),
        };
        objects.push(Object {
            shape,
            pigment: o.pigment.map_or(DVec3::ZERO, |p| p.v),
            finish,
        });
    }
    Ok(Scene {
        file: src.name.to_string(),
        camera,
        lights: raw.lights,
        objects,
        background: raw.background.map_or(DVec3::ZERO, |b| b.v),
        assumed_gamma,
    })
}

/// POV-Ray 3.7's camera setup (parser.cpp, Parse_Camera, language version >= 3.5): right,
/// direction, angle, up, sky, location, look_at, in that order whatever the source order.
fn camera(src: &Source<'_>, raw: &RawCamera) -> PResult<Camera> {
    let invalid = |msg: &str, span: Span, label: &str| {
        Err(src.error(ErrorKind::InvalidValue, msg.to_string(), span, label, None))
    };
    let d = Camera::default();
    let location = raw.location.map_or(d.location, |v| v.v);
    let mut direction = raw.direction.map_or(d.direction, |v| v.v);
    let mut right = raw.right.map_or(d.right, |v| v.v);
    let mut up = raw.up.map_or(d.up, |v| v.v);
    let sky = raw.sky.map_or(DVec3::Y, |v| v.v);
    for (v, name) in [
        (raw.direction, "direction"),
        (raw.right, "right"),
        (raw.up, "up"),
        (raw.sky, "sky"),
    ] {
        if let Some(v) = v {
            if v.v.length() < POV_EPSILON {
                return Err(src.error(
                    ErrorKind::InvalidValue,
                    format!("camera `{name}` must not be a zero vector"),
                    v.span,
                    "zero vector",
                    None,
                ));
            }
        }
    }
    if let Some(a) = raw.angle {
        if !(a.v > 0.0 && a.v < 180.0) {
            return invalid(
                "camera angle must be > 0 and < 180 degrees",
                a.span,
                "out of range",
            );
        }
        direction = direction.normalize() * (right.length() / (a.v.to_radians() / 2.0).tan() / 2.0);
    }
    if let Some(look_at) = raw.look_at {
        let direction_length = direction.length();
        let up_length = up.length();
        let right_length = right.length();
        let handedness = up.cross(direction).dot(right);
        let dir = look_at.v - location;
        if dir.length_squared() < POV_EPSILON {
            return invalid(
                "camera location and look_at must be different",
                look_at.span,
                "same point as location",
            );
        }
        let dir = dir.normalize();
        let new_right = sky.cross(dir);
        if new_right.abs().max_element() < POV_EPSILON {
            let span = raw.sky.map_or(look_at.span, |s| s.span);
            return invalid(
                "camera sky must not be parallel to the viewing direction (location to look_at)",
                span,
                "parallel to the viewing direction",
            );
        }
        let r = new_right.normalize();
        up = dir.cross(r) * up_length;
        direction = dir * direction_length;
        right = if handedness > 0.0 {
            r * right_length
        } else {
            -r * right_length
        };
    }
    let basis_ok = right.cross(up).length() > POV_EPSILON && direction.length() > POV_EPSILON;
    if !basis_ok {
        let span = raw.keyword.unwrap_or(Span::new(0, 0));
        return invalid(
            "camera right and up must not be parallel",
            span,
            "degenerate camera",
        );
    }
    Ok(Camera {
        location,
        direction,
        right,
        up,
    })
}
