//! The validated scene: camera, lights, objects with their finish, and what the accelerator
//! needs for it.

use glam::DVec3;
use modules::geom::{Shape, ShapeTag};
use serde::Serialize;

/// An RGB colour in POV-Ray's working space (linear when `assumed_gamma` is 1.0).
pub type Rgb = DVec3;

/// The POV-Ray 3.7 perspective camera after POV-Ray's setup (right, direction, angle, up, sky,
/// location, look_at applied in POV-Ray's fixed order). Primary ray through image point
/// `(x0, y0)` in `[-0.5, 0.5]²`: `direction + x0·right + y0·up`, from `location`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye point.
    pub location: DVec3,
    /// Centre of the image plane relative to `location`.
    pub direction: DVec3,
    /// Full width of the image plane (its length sets the aspect ratio, default 1.33).
    pub right: DVec3,
    /// Full height of the image plane.
    pub up: DVec3,
}

impl Default for Camera {
    /// POV-Ray's default camera: at the origin, looking along +z, `right 1.33*x`, `up y`.
    fn default() -> Self {
        Camera {
            location: DVec3::ZERO,
            direction: DVec3::Z,
            right: DVec3::new(1.33, 0.0, 0.0),
            up: DVec3::Y,
        }
    }
}

/// A point light (`light_source { <position> color ... }`), no attenuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Position.
    pub position: DVec3,
    /// Colour (intensity per channel).
    pub color: Rgb,
}

/// `finish { ambient diffuse phong phong_size }` with POV-Ray 3.7's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finish {
    /// Ambient coefficient per channel (default 0.1).
    pub ambient: Rgb,
    /// Diffuse coefficient (default 0.6).
    pub diffuse: f64,
    /// Phong highlight amount (default 0).
    pub phong: f64,
    /// Phong exponent (default 40).
    pub phong_size: f64,
}

impl Default for Finish {
    fn default() -> Self {
        Finish {
            ambient: DVec3::splat(0.1),
            diffuse: 0.6,
            phong: 0.0,
            phong_size: 40.0,
        }
    }
}

/// One object: its geometry (what the accelerator sees) and its surface (host-side shading).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Object {
    /// Geometry, in the accelerator's host-side form.
    pub shape: Shape,
    /// `pigment { color rgb ... }` (POV-Ray's default pigment is black).
    pub pigment: Rgb,
    /// Surface finish.
    pub finish: Finish,
}

/// A validated scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// File name the scene was parsed from.
    pub file: String,
    /// The camera (POV-Ray's default if the scene has none).
    pub camera: Camera,
    /// Point lights.
    pub lights: Vec<Light>,
    /// Objects in source order (object index = position here).
    pub objects: Vec<Object>,
    /// Colour of rays that hit nothing (default black).
    pub background: Rgb,
    /// `global_settings { assumed_gamma }` (1.0 if absent, as POV-Ray 3.7 assumes).
    pub assumed_gamma: f64,
}

impl Scene {
    /// The shapes in object order, as they are loaded into the accelerator.
    pub fn shapes(&self) -> Vec<Shape> {
        self.objects.iter().map(|o| o.shape).collect()
    }

    /// What the scene needs from an accelerator: shape paths, object count, coordinate range.
    pub fn needs(&self) -> SceneNeeds {
        let spheres = self
            .objects
            .iter()
            .filter(|o| o.shape.tag() == ShapeTag::Sphere)
            .count();
        let planes = self.objects.len() - spheres;
        let mut shape_max_abs = 0.0f64;
        for o in &self.objects {
            let m = match o.shape {
                Shape::Sphere { center, radius } => center.abs().max_element() + radius,
                Shape::Plane { distance, .. } => distance.abs().max(1.0),
                Shape::Triangle { p1, p2, p3 } => {
                    p1.abs().max(p2.abs()).max(p3.abs()).max_element()
                }
            };
            shape_max_abs = shape_max_abs.max(m);
        }
        let mut ray_origin_max_abs = self.camera.location.abs().max_element();
        for l in &self.lights {
            ray_origin_max_abs = ray_origin_max_abs.max(l.position.abs().max_element());
        }
        SceneNeeds {
            objects: self.objects.len(),
            spheres,
            planes,
            lights: self.lights.len(),
            shape_max_abs_coordinate: shape_max_abs,
            ray_origin_max_abs_coordinate: ray_origin_max_abs,
        }
    }
}

/// Summary of what a scene needs (`rtaccel check`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SceneNeeds {
    /// Objects (cache slots needed).
    pub objects: usize,
    /// Spheres (the ray-sphere path is needed if > 0).
    pub spheres: usize,
    /// Planes (the ray-plane path is needed if > 0).
    pub planes: usize,
    /// Point lights (each lit hit casts one shadow ray per light).
    pub lights: usize,
    /// Largest |coordinate| among sphere centres (+ radius) and plane distances (at least 1
    /// for a plane: its unit normal).
    pub shape_max_abs_coordinate: f64,
    /// Largest |coordinate| of the camera location and the light positions. Shadow rays start
    /// on surfaces, and plane hits can lie far towards the horizon, so the bound on all ray
    /// origins is only known after tracing (`render::Render::max_abs_ray_origin`).
    pub ray_origin_max_abs_coordinate: f64,
}
