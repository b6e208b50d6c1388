//! The parsed scene: camera, lights, objects with their textures and interiors, and the global
//! settings; and what the accelerator needs of it.

use glam::DVec3;
use modules::geom::{Shape, ShapeTag};
use serde::Serialize;

use crate::geometry::{Solid, Transform};

pub use super::objects::{Interior, Object, ObjectFlags, Objects};
use crate::pattern::{ColorMap, Pattern, Warps, WaveModifiers};

/// An RGB colour in POV-Ray's working space (linear when `assumed_gamma` is 1.0).
pub type Rgb = DVec3;

/// A colour with filter and transmit: `<red, green, blue, filter, transmit>`.
pub type Color5 = [f64; 5];

/// How the camera maps image points to rays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Projection {
    /// Rays from `location` through the image plane (POV-Ray's default).
    Perspective,
    /// Parallel rays along `direction`, from the image plane's points.
    Orthographic,
}

/// The POV-Ray 3.7 camera after POV-Ray's setup (right, direction, angle, up, sky, location,
/// look_at applied in POV-Ray's fixed order, then the camera's transforms). Primary ray through
/// image point `(x0, y0)` in `[-0.5, 0.5]²`: `direction + x0·right + y0·up`, from `location`
/// (perspective), or along `direction` from `location + x0·right + y0·up` (orthographic).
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
    /// Perspective or orthographic.
    pub projection: Projection,
}

impl Default for Camera {
    /// POV-Ray's default camera: at the origin, looking along +z, `right 1.33*x`, `up y`.
    fn default() -> Self {
        Camera {
            location: DVec3::ZERO,
            direction: DVec3::Z,
            right: DVec3::new(1.33, 0.0, 0.0),
            up: DVec3::Y,
            projection: Projection::Perspective,
        }
    }
}

/// What kind of light a `light_source` is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Light in every direction from `position`.
    Point,
    /// A cone of light towards `point_at` (angles in degrees, as POV-Ray takes them).
    Spot {
        /// Where the cone points.
        point_at: DVec3,
        /// Full-intensity half angle.
        radius: f64,
        /// Half angle where the light reaches zero.
        falloff: f64,
        /// Exponent of the falloff.
        tightness: f64,
    },
    /// A cylinder of light along `position -> point_at` (radii in scene units).
    Cylinder {
        /// The cylinder's axis direction point.
        point_at: DVec3,
        /// Full-intensity radius.
        radius: f64,
        /// Radius where the light reaches zero.
        falloff: f64,
        /// Exponent of the falloff.
        tightness: f64,
    },
}

/// An area light: a grid of `size1 x size2` point lights spanning `axis1` and `axis2` around the
/// light's position (POV-Ray's deterministic sampling, no jitter).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaLight {
    /// First axis (full length).
    pub axis1: DVec3,
    /// Second axis.
    pub axis2: DVec3,
    /// Lights along `axis1`.
    pub size1: u32,
    /// Lights along `axis2`.
    pub size2: u32,
    /// `circular`: the grid is mapped onto a disc.
    pub circular: bool,
    /// `orient`: the grid faces the point it lights.
    pub orient: bool,
}

/// A light source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Position.
    pub position: DVec3,
    /// Colour (intensity per channel).
    pub color: Rgb,
    /// Point, spot or cylinder.
    pub kind: LightKind,
    /// `parallel`: rays from the light all along `position -> point_at`.
    pub parallel: Option<DVec3>,
    /// `area_light`.
    pub area: Option<AreaLight>,
    /// `shadowless`: lights without casting shadows.
    pub shadowless: bool,
    /// `fade_distance` (0: no fading).
    pub fade_distance: f64,
    /// `fade_power` (0: no fading).
    pub fade_power: f64,
}

impl Light {
    /// A point light of colour `color` at `position`, POV-Ray's defaults otherwise.
    pub fn point(position: DVec3, color: Rgb) -> Light {
        Light {
            position,
            color,
            kind: LightKind::Point,
            parallel: None,
            area: None,
            shadowless: false,
            fade_distance: 0.0,
            fade_power: 0.0,
        }
    }
}

/// `finish { ... }` with POV-Ray 3.7's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finish {
    /// Ambient coefficient per channel (default 0.1).
    pub ambient: Rgb,
    /// Emission per channel (default 0).
    pub emission: Rgb,
    /// Diffuse coefficient (default 0.6).
    pub diffuse: f64,
    /// Brilliance: the exponent of the diffuse cosine (default 1).
    pub brilliance: f64,
    /// Phong highlight amount (default 0).
    pub phong: f64,
    /// Phong exponent (default 40).
    pub phong_size: f64,
    /// Specular highlight amount (default 0).
    pub specular: f64,
    /// Specular roughness (default 0.05).
    pub roughness: f64,
    /// Metallic highlights (0: white, 1: the surface's colour).
    pub metallic: f64,
    /// Reflection at normal incidence (`reflection` or its minimum).
    pub reflection_min: Rgb,
    /// Reflection at grazing incidence (the maximum of `reflection { min, max }`).
    pub reflection_max: Rgb,
    /// `reflection { fresnel }`.
    pub reflection_fresnel: bool,
    /// `reflection { falloff }` (default 1).
    pub reflection_falloff: f64,
    /// `reflection_exponent` (default 1).
    pub reflection_exponent: f64,
    /// `reflection { metallic }`.
    pub reflection_metallic: f64,
    /// `conserve_energy`.
    pub conserve_energy: bool,
    /// `crand`: graininess, the diffuse light less a pseudo-random share of up to this much
    /// (POV-Ray draws it from a random stream; here a hash of the point, so renders are
    /// repeatable).
    pub crand: f64,
}

impl Default for Finish {
    fn default() -> Self {
        Finish {
            ambient: DVec3::splat(0.1),
            emission: DVec3::ZERO,
            diffuse: 0.6,
            brilliance: 1.0,
            phong: 0.0,
            phong_size: 40.0,
            specular: 0.0,
            roughness: 1.0 / 20.0,
            metallic: 0.0,
            reflection_min: DVec3::ZERO,
            reflection_max: DVec3::ZERO,
            reflection_fresnel: false,
            reflection_falloff: 1.0,
            reflection_exponent: 1.0,
            reflection_metallic: 0.0,
            conserve_energy: false,
            crand: 0.0,
        }
    }
}

/// A colour map as parsed (the pattern module's [`ColorMap`]).
pub type ColorMapDef = ColorMap;

/// How a pattern is turned into a value, then into colour, normal or texture.
#[derive(Clone, Debug, PartialEq)]
pub struct PatternDef {
    /// The pattern.
    pub pattern: Pattern,
    /// The pattern's accumulated transforms, from pattern space to the scene (a point is
    /// looked up at its inverse image).
    pub transform: Transform,
    /// Turbulence and its parameters.
    pub warps: Warps,
    /// frequency, phase and wave type.
    pub wave: WaveModifiers,
}

/// `pigment { ... }`.
#[derive(Clone, Debug, PartialEq)]
pub enum PigmentDef {
    /// One colour everywhere.
    Solid(Color5),
    /// A pattern looked up in a colour map.
    Map(PatternDef, ColorMapDef),
    /// A list pattern (`checker`, `hexagon`, `brick`) with a pigment per block.
    List(PatternDef, Vec<PigmentDef>),
    /// A pattern blending pigments (`pigment_map`).
    PigmentMap(PatternDef, Vec<(f64, PigmentDef)>),
}

impl Default for PigmentDef {
    /// POV-Ray's default pigment: black.
    fn default() -> Self {
        PigmentDef::Solid([0.0; 5])
    }
}

/// `normal { ... }`: a pattern perturbing the surface normal.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalDef {
    /// The pattern and its placement.
    pub pattern: PatternDef,
    /// Bump amount.
    pub amount: f64,
}

/// `texture { ... }`.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // built once per object and texture; size does not matter
pub enum TextureDef {
    /// A pigment, an optional normal and a finish.
    Plain {
        /// The colour.
        pigment: PigmentDef,
        /// The normal perturbation, if any.
        normal: Option<NormalDef>,
        /// The finish.
        finish: Finish,
    },
    /// Textures blended by a pattern (`texture_map`).
    Map(PatternDef, Vec<(f64, TextureDef)>),
    /// A list pattern with a texture per block (`checker texture {..} texture {..}`).
    List(PatternDef, Vec<TextureDef>),
    /// Layered textures in source order: the last is the top layer, the ones below show
    /// through its filter and transmit.
    Layered(Vec<TextureDef>),
}

impl Default for TextureDef {
    fn default() -> Self {
        TextureDef::Plain {
            pigment: PigmentDef::default(),
            normal: None,
            finish: Finish::default(),
        }
    }
}

/// One object the host tests (every shape the accelerator does not have, CSG, transformed
/// shapes); its textures are referenced from the solid's nodes.
#[derive(Clone, Debug)]
pub struct HostObject {
    /// Geometry in f64 on the host.
    pub solid: Solid,
    /// Index into [`Scene::textures`] of the texture a part without its own has (the
    /// defaults).
    pub texture: u32,
    /// Refraction and fading inside the object.
    pub interior: Interior,
    /// Shadow and visibility flags.
    pub flags: ObjectFlags,
}

/// `fog { ... }` (constant fog).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fog {
    /// Distance at which 63% of the colour is the fog's.
    pub distance: f64,
    /// Fog colour with filter and transmit.
    pub color: Color5,
}

/// A parsed scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// File name the scene was parsed from.
    pub file: String,
    /// The camera (POV-Ray's default if the scene has none).
    pub camera: Camera,
    /// Lights.
    pub lights: Vec<Light>,
    /// Objects the accelerator tests, in source order (object index = position here); a
    /// mesh's triangles are stored once.
    pub objects: Objects,
    /// Objects the host tests.
    pub host_objects: Vec<HostObject>,
    /// Every texture objects refer to.
    pub textures: Vec<TextureDef>,
    /// Colour of rays that hit nothing (default black).
    pub background: Rgb,
    /// `sky_sphere { pigment }`: the colour of rays that hit nothing, by direction.
    pub sky_sphere: Vec<PigmentDef>,
    /// `fog`.
    pub fog: Option<Fog>,
    /// `global_settings { assumed_gamma }`: 1.0 if absent, as POV-Ray 3.7 assumes; 0 for a
    /// scene of `#version` below 3.7 without it, which POV-Ray renders with no gamma handling
    /// (see [`crate::render::encode_rgb8`]).
    pub assumed_gamma: f64,
    /// `global_settings { ambient_light }` (default 1).
    pub ambient_light: Rgb,
    /// `global_settings { max_trace_level }` (default 5).
    pub max_trace_level: u32,
    /// `global_settings { adc_bailout }` (default 1/255).
    pub adc_bailout: f64,
    /// `#version` at the end of the parse.
    pub version: f64,
    /// Appearance features rendered with a stand-in (`--stand-in`), one line each.
    pub stand_ins: Vec<String>,
}

impl Scene {
    /// The shapes in object order, as they are loaded into the accelerator.
    pub fn shapes(&self) -> Vec<Shape> {
        self.objects.shapes().collect()
    }

    /// What the scene needs from an accelerator: shape paths, object count, coordinate range.
    pub fn needs(&self) -> SceneNeeds {
        // One pass over the shapes (a mesh's are made from its vertices): counts by shape
        // path and the coordinate range.
        let mut count = [0usize; ShapeTag::ALL.len()];
        let mut shape_max_abs = 0.0f64;
        for shape in self.objects.shapes() {
            count[shape.tag() as usize] += 1;
            let m = match shape {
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
            spheres: count[ShapeTag::Sphere as usize],
            planes: count[ShapeTag::Plane as usize],
            triangles: count[ShapeTag::Triangle as usize],
            host_objects: self.host_objects.len(),
            lights: self.lights.len(),
            shape_max_abs_coordinate: shape_max_abs,
            ray_origin_max_abs_coordinate: ray_origin_max_abs,
        }
    }
}

/// Summary of what a scene needs (`rtaccel check`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SceneNeeds {
    /// Objects the accelerator tests (cache slots needed).
    pub objects: usize,
    /// Spheres (the ray-sphere path is needed if > 0).
    pub spheres: usize,
    /// Planes (the ray-plane path is needed if > 0).
    pub planes: usize,
    /// Triangles (the ray-triangle path is needed if > 0).
    pub triangles: usize,
    /// Objects tested on the host (shapes the accelerator does not have, CSG).
    pub host_objects: usize,
    /// Lights (each lit hit casts one shadow ray per light and area-light sample).
    pub lights: usize,
    /// Largest |coordinate| among sphere centres (+ radius) and plane distances (at least 1
    /// for a plane: its unit normal).
    pub shape_max_abs_coordinate: f64,
    /// Largest |coordinate| of the camera location and the light positions. Shadow rays start
    /// on surfaces, and plane hits can lie far towards the horizon, so the bound on all ray
    /// origins is only known after tracing (`render::Render::max_abs_ray_origin`).
    pub ray_origin_max_abs_coordinate: f64,
}
