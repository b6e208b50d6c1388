//! Constrained-random stimulus: seeded generators of scenes and rays, biased to the hard cases
//! of the intersect test (grazing and tangent rays, rays parallel to a plane, origins on a
//! surface, far objects, coordinates at the edge of the format, equal depths), with
//! [`Constraints`] a testbench narrows from code. Same seed, same stimulus, on every machine
//! (`rand_pcg::Pcg64`).
//!
//! ```
//! use testbenches::verify::random::{Constraints, RayKind, Stimulus};
//! let c = Constraints { max_objects: 3, ray_kinds: vec![RayKind::Tangent], ..Constraints::default() };
//! let mut s = Stimulus::new(7, c);
//! let scene = s.scene(0);
//! assert!((1..=3).contains(&scene.objects.len()));
//! let rays = s.rays(&scene.objects, 10);
//! assert_eq!(rays.len(), 10);
//! assert_eq!(Stimulus::new(7, Constraints::default()).scene(0), Stimulus::new(7, Constraints::default()).scene(0));
//! ```

use glam::DVec3;
use modules::format::Format;
use modules::geom::{Ray, Shape};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// What kind of scene to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneKind {
    /// One sphere: its latency is the design's least, every cycle counts.
    Single,
    /// Objects repeated: equal depths, the collector's tie rule.
    Ties,
    /// More objects than the IdFifo holds ([`Constraints::crowd_objects`]): a full IdFifo,
    /// back-pressure.
    Crowd,
    /// Spheres and planes of every size and distance.
    Mixed,
}

/// What kind of ray to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayKind {
    /// Towards a random point of the scene's box.
    Random,
    /// Aimed at an object's centre (or a plane's foot point): a hit.
    Aimed,
    /// Touching a sphere (distance from its centre = radius, within a few ulps).
    Tangent,
    /// Passing a sphere just inside or outside its silhouette.
    Grazing,
    /// Parallel to a plane (or almost).
    Parallel,
    /// Starting on an object's surface.
    OnSurface,
    /// Starting inside a sphere.
    Inside,
    /// Towards a far object, or from a far origin.
    Far,
}

impl RayKind {
    /// Every kind.
    pub const ALL: [RayKind; 8] = [
        RayKind::Random,
        RayKind::Aimed,
        RayKind::Tangent,
        RayKind::Grazing,
        RayKind::Parallel,
        RayKind::OnSurface,
        RayKind::Inside,
        RayKind::Far,
    ];
}

/// Limits on what the generators draw. Narrow them from code (fewer kinds, fewer objects,
/// a smaller box) to aim a regression at one corner.
#[derive(Clone, Debug, PartialEq)]
pub struct Constraints {
    /// Scene kinds, drawn in turn (scene `i` is `scene_kinds[i % len]`).
    pub scene_kinds: Vec<SceneKind>,
    /// Ray kinds, drawn uniformly.
    pub ray_kinds: Vec<RayKind>,
    /// Most objects in a scene (at least 1).
    pub max_objects: usize,
    /// Half side of the box the objects and origins are drawn in.
    pub extent: f64,
    /// Largest radius of a sphere.
    pub max_radius: f64,
    /// Coordinates of far objects and origins (beyond `extent`; `0` draws none).
    pub far: f64,
    /// The format's largest coordinate: some far coordinates are drawn near it (`0`: none).
    pub format_edge: f64,
    /// Share of planes among a mixed scene's objects.
    pub plane_share: f64,
    /// Objects of a crowd scene, when above `max_objects` (`0`: `max_objects`; the
    /// regression sets it past the design's IdFifo depth).
    pub crowd_objects: usize,
}

impl Default for Constraints {
    fn default() -> Self {
        Constraints {
            scene_kinds: vec![
                SceneKind::Single,
                SceneKind::Ties,
                SceneKind::Crowd,
                SceneKind::Mixed,
            ],
            ray_kinds: RayKind::ALL.to_vec(),
            max_objects: 12,
            extent: 20.0,
            max_radius: 6.0,
            far: 150.0,
            format_edge: 0.0,
            plane_share: 0.3,
            crowd_objects: 0,
        }
    }
}

impl Constraints {
    /// The defaults, with far coordinates drawn near the edge of `format`'s range: its
    /// largest value in fixed point and `f32`, `1e160` in `f64` (where squares overflow).
    /// Far objects there overflow the datapath's products: counted overflows, and in floating
    /// point the infinities' differences count `invalid`.
    pub fn for_format(format: Format) -> Constraints {
        Constraints {
            format_edge: match format {
                Format::Fixed(f) => f.max_value(),
                Format::F32 => f64::from(f32::MAX),
                Format::F64 => 1e160,
            },
            ..Constraints::default()
        }
    }
}

/// A drawn scene.
#[derive(Clone, Debug, PartialEq)]
pub struct RandomScene {
    /// Its kind.
    pub kind: SceneKind,
    /// The objects, id = position.
    pub objects: Vec<Shape>,
}

/// The seeded generators.
#[derive(Clone, Debug)]
pub struct Stimulus {
    rng: Pcg64,
    /// The constraints in force.
    pub constraints: Constraints,
}

impl Stimulus {
    /// Generators from `seed`.
    pub fn new(seed: u64, constraints: Constraints) -> Stimulus {
        Stimulus {
            rng: Pcg64::seed_from_u64(seed),
            constraints,
        }
    }

    fn unit(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(
                self.rng.random_range(-1.0..1.0),
                self.rng.random_range(-1.0..1.0),
                self.rng.random_range(-1.0..1.0),
            );
            let l = v.length();
            if l > 0.05 && l <= 1.0 {
                return v / l;
            }
        }
    }

    fn point(&mut self, extent: f64) -> DVec3 {
        DVec3::new(
            self.rng.random_range(-extent..=extent),
            self.rng.random_range(-extent..=extent),
            self.rng.random_range(-extent..=extent),
        )
    }

    /// An axis normal half of the time (exact in every format), else any direction.
    fn normal(&mut self) -> DVec3 {
        if self.rng.random_bool(0.5) {
            let axes = [
                DVec3::X,
                DVec3::Y,
                DVec3::Z,
                -DVec3::X,
                -DVec3::Y,
                -DVec3::Z,
            ];
            axes[self.rng.random_range(0..axes.len())]
        } else {
            self.unit()
        }
    }

    fn sphere(&mut self) -> Shape {
        let c = &self.constraints;
        let (extent, max_r) = (c.extent.max(1.0), c.max_radius.max(0.1));
        let center = self.point(extent);
        // Small integers half of the time: exact in every format, equal depths likely.
        let radius = if self.rng.random_bool(0.5) {
            f64::from(self.rng.random_range(1..=(max_r as u32).max(1)))
        } else {
            self.rng.random_range(0.1..=max_r)
        };
        Shape::Sphere { center, radius }
    }

    fn plane(&mut self) -> Shape {
        let extent = self.constraints.extent.max(1.0);
        Shape::Plane {
            normal: self.normal(),
            distance: self.rng.random_range(-extent..=extent).round(),
        }
    }

    fn far_sphere(&mut self) -> Shape {
        let c = self.constraints.clone();
        let far = if c.format_edge > 0.0 && self.rng.random_bool(0.25) {
            c.format_edge * 0.98
        } else {
            c.far.max(c.extent)
        };
        let dir = self.unit();
        Shape::Sphere {
            center: dir * far,
            radius: self.rng.random_range(1.0..=c.max_radius.max(1.0)),
        }
    }

    /// Scene number `index` (its kind from [`Constraints::scene_kinds`]).
    pub fn scene(&mut self, index: usize) -> RandomScene {
        let kinds = if self.constraints.scene_kinds.is_empty() {
            vec![SceneKind::Mixed]
        } else {
            self.constraints.scene_kinds.clone()
        };
        let kind = kinds[index % kinds.len()];
        let max = self.constraints.max_objects.max(1);
        let objects = match kind {
            SceneKind::Single => vec![self.sphere()],
            SceneKind::Ties => {
                let n = self.rng.random_range(1..=max.div_ceil(2).max(1));
                let mut v = Vec::new();
                for _ in 0..n {
                    let s = if self.rng.random_bool(0.75) {
                        self.sphere()
                    } else {
                        self.plane()
                    };
                    let copies = self.rng.random_range(1..=3);
                    for _ in 0..copies {
                        if v.len() < max {
                            v.push(s);
                        }
                    }
                }
                v
            }
            SceneKind::Crowd => {
                let planes = self.rng.random_range(0.0..=1.0);
                (0..max.max(self.constraints.crowd_objects))
                    .map(|_| {
                        if self.rng.random_bool(planes) {
                            self.plane()
                        } else {
                            self.sphere()
                        }
                    })
                    .collect()
            }
            SceneKind::Mixed => {
                let n = self.rng.random_range(1..=max);
                (0..n)
                    .map(|_| {
                        let r = self.rng.random::<f64>();
                        if r < self.constraints.plane_share {
                            self.plane()
                        } else if r < self.constraints.plane_share + 0.15
                            && self.constraints.far > 0.0
                        {
                            self.far_sphere()
                        } else {
                            self.sphere()
                        }
                    })
                    .collect()
            }
        };
        RandomScene { kind, objects }
    }

    /// A scene of `index`'s kind that uses only the shape kinds `like` uses (so it can be
    /// loaded into an accelerator elaborated for `like`).
    pub fn scene_like(&mut self, index: usize, like: &[Shape]) -> RandomScene {
        let spheres = like.iter().any(|s| matches!(s, Shape::Sphere { .. }));
        let planes = like.iter().any(|s| matches!(s, Shape::Plane { .. }));
        loop {
            let s = self.scene(index);
            let ok = s.objects.iter().all(|o| match o {
                Shape::Sphere { .. } => spheres,
                Shape::Plane { .. } => planes,
                Shape::Triangle { .. } => false,
            });
            if ok {
                return s;
            }
        }
    }

    /// `n` rays for `objects`, kinds from [`Constraints::ray_kinds`].
    pub fn rays(&mut self, objects: &[Shape], n: usize) -> Vec<Ray> {
        (0..n).map(|_| self.ray(objects)).collect()
    }

    /// One ray for `objects`.
    pub fn ray(&mut self, objects: &[Shape]) -> Ray {
        let kinds = if self.constraints.ray_kinds.is_empty() {
            vec![RayKind::Random]
        } else {
            self.constraints.ray_kinds.clone()
        };
        let kind = kinds[self.rng.random_range(0..kinds.len())];
        let extent = self.constraints.extent.max(1.0);
        let target =
            (!objects.is_empty()).then(|| objects[self.rng.random_range(0..objects.len())]);
        let origin = self.point(extent * 1.5);
        let random =
            |s: &mut Stimulus| Ray::new(origin, s.point(extent) - origin + DVec3::splat(1e-3));
        let Some(target) = target else {
            return random(self);
        };
        let ray = match (kind, target) {
            (RayKind::Random, _) => random(self),
            (RayKind::Aimed, Shape::Sphere { center, .. }) => Ray::new(origin, center - origin),
            (RayKind::Aimed, Shape::Plane { normal, distance }) => {
                Ray::new(origin, normal * distance - origin + self.point(1.0))
            }
            (RayKind::Tangent | RayKind::Grazing, Shape::Sphere { center, radius }) => {
                // A point on the silhouette seen from the origin, scaled by a hair.
                let to = center - origin;
                let side = to.cross(self.unit()).normalize_or_zero();
                let scale = if kind == RayKind::Tangent {
                    1.0
                } else {
                    1.0 + self.rng.random_range(-1e-3..1e-3)
                };
                let d = to.length();
                if d <= radius || side == DVec3::ZERO {
                    random(self)
                } else {
                    // Tangent point: the ray from the origin touching the sphere.
                    let r = radius * scale;
                    let along = (d * d - r * r).max(0.0).sqrt();
                    let sin = r / d;
                    let cos = along / d;
                    Ray::new(origin, to.normalize() * cos + side * sin)
                }
            }
            (RayKind::Parallel, Shape::Plane { normal, .. }) => {
                let eps = if self.rng.random_bool(0.5) { 0.0 } else { 1e-6 };
                let dir = normal.cross(self.unit()).normalize_or_zero() + normal * eps;
                if dir.length() < 1e-3 {
                    random(self)
                } else {
                    Ray::new(origin, dir)
                }
            }
            (RayKind::OnSurface, Shape::Sphere { center, radius }) => {
                Ray::new(center + self.unit() * radius, self.unit())
            }
            (RayKind::OnSurface, Shape::Plane { normal, distance }) => {
                let p = normal * distance + normal.cross(self.unit()) * extent * 0.5;
                Ray::new(p, self.unit())
            }
            (RayKind::Inside, Shape::Sphere { center, radius }) => {
                Ray::new(center + self.unit() * radius * 0.5, self.unit())
            }
            (RayKind::Far, _) => {
                let far = self.constraints.far.max(extent);
                let dir = self.unit();
                Ray::new(dir * far, -dir + self.unit() * 0.01)
            }
            // Kinds that need the other shape: fall back to aiming at it.
            (_, Shape::Sphere { center, .. }) => Ray::new(origin, center - origin),
            (_, Shape::Plane { normal, .. }) => {
                Ray::new(origin, normal.cross(self.unit()) + normal * 1e-6)
            }
            (RayKind::Tangent | RayKind::Grazing, Shape::Triangle { p1, p2, p3 }) => {
                // Through a vertex or a point of an edge: where edge functions are zero.
                let v = [p1, p2, p3];
                let i = self.rng.random_range(0..3);
                let w = [0.0, 0.25, 0.5][self.rng.random_range(0..3)];
                Ray::new(origin, v[i] + (v[(i + 1) % 3] - v[i]) * w - origin)
            }
            (RayKind::OnSurface, Shape::Triangle { p1, p2, p3 }) => {
                Ray::new((p1 + p2 + p3) / 3.0, self.unit())
            }
            (RayKind::Parallel, Shape::Triangle { p1, p2, p3 }) => {
                // In the triangle's plane (or almost), from off it.
                let eps = if self.rng.random_bool(0.5) { 0.0 } else { 1e-6 };
                let n = (p2 - p1).cross(p3 - p1).normalize_or_zero();
                Ray::new(p1 - (p2 - p1), (p2 - p1) + n * eps)
            }
            (_, Shape::Triangle { p1, p2, p3 }) => Ray::new(origin, (p1 + p2 + p3) / 3.0 - origin),
        };
        if ray.dir.is_finite() && ray.origin.is_finite() {
            ray
        } else {
            random(self)
        }
    }
}

/// What kind of scene the traversal unit's regression draws ([`Stimulus::bvh_scene`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BvhSceneKind {
    /// Many spheres of mixed sizes in a box, a few exact duplicates (ties).
    Field,
    /// Over a thousand small spheres: a memory image larger than the node cache (evictions).
    Dense,
    /// Spheres, up to four planes (the unbounded registers) and far spheres.
    Mixed,
    /// Tight clusters of small spheres, duplicates, and a big sphere around some of them.
    Clusters,
    /// Planes only: the hierarchy is empty, every ray tests the unbounded registers alone.
    PlanesOnly,
    /// Spheres along an axis, each 8 times the previous one's size and distance: a hierarchy
    /// that peels one sphere a level, deeper than the traversal unit's on-chip stack (a
    /// range only floating point holds: drawn in `f32` and `f64` only).
    Chain,
    /// Triangles: closed octahedra (vertices on the axes, exact in every format) and loose
    /// triangles, rays through their vertices and edges (the watertight test's zero edge
    /// functions), in their planes and from their surfaces.
    Mesh,
    /// [`SLIVERS`] thin triangles across an axis, one after the other with gaps growing 5% each
    /// ([`Stimulus::slivers`]): the binned SAH splits the farthest one off at every level, so
    /// a ray along the axis from the near end pushes a far child at each of more levels than
    /// the traversal unit's stack holds (spills and refills) with coordinates within ±8.
    Slivers,
}

/// Triangles in a [`BvhSceneKind::Slivers`] scene.
pub const SLIVERS: i32 = 44;
/// Half the length of a sliver across the axis.
pub const SLIVER_HALF_LENGTH: f64 = 8.0;
/// The first gap between two slivers along the axis (the others grow 5% each).
pub const SLIVER_FIRST_GAP: f64 = 0.0005;

/// A drawn scene for the traversal unit.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhScene {
    /// Its kind.
    pub kind: BvhSceneKind,
    /// The objects, id = position.
    pub objects: Vec<Shape>,
}

/// A shadow ray: the ray and its depth bound (the light's distance).
pub type ShadowRay = (Ray, f64);

/// Spheres in the [`BvhSceneKind::Chain`].
pub const CHAIN_SPHERES: i32 = 40;

impl Stimulus {
    /// Scene number `index` for the traversal unit (a session's: both its scenes are of one
    /// kind): its kind in turn ([`BvhSceneKind::Chain`] only when `deep` allows it, that is
    /// in floating point; [`BvhSceneKind::Slivers`] when `slivers` does, in a format that
    /// holds their coordinates).
    pub fn bvh_scene(&mut self, index: usize, deep: bool, slivers: bool) -> BvhScene {
        let mut kinds = vec![
            BvhSceneKind::Field,
            BvhSceneKind::Dense,
            BvhSceneKind::Mixed,
            BvhSceneKind::Clusters,
            BvhSceneKind::PlanesOnly,
        ];
        if deep {
            kinds.push(BvhSceneKind::Chain);
        }
        kinds.push(BvhSceneKind::Mesh);
        if slivers {
            kinds.push(BvhSceneKind::Slivers);
        }
        self.bvh_scene_of(kinds[index % kinds.len()])
    }

    /// A scene of `kind` for the traversal unit.
    pub fn bvh_scene_of(&mut self, kind: BvhSceneKind) -> BvhScene {
        let extent = self.constraints.extent.max(1.0) * 2.0;
        let mut v = Vec::new();
        match kind {
            BvhSceneKind::Field => {
                let n = self.rng.random_range(20..=150);
                for _ in 0..n {
                    let s = self.bvh_sphere(extent, 3.0);
                    v.push(s);
                    if self.rng.random_bool(0.05) {
                        v.push(s);
                    }
                }
            }
            BvhSceneKind::Dense => {
                for _ in 0..self.rng.random_range(1200..=1600) {
                    let s = self.bvh_sphere(extent, 0.6);
                    v.push(s);
                }
            }
            BvhSceneKind::Mixed => {
                let n = self.rng.random_range(10..=80);
                for _ in 0..n {
                    let s = if self.rng.random_bool(0.1) && self.constraints.far > 0.0 {
                        self.far_sphere()
                    } else {
                        self.bvh_sphere(extent, 4.0)
                    };
                    v.push(s);
                }
                for _ in 0..self.rng.random_range(1..=4) {
                    v.push(self.plane());
                }
            }
            BvhSceneKind::Clusters => {
                for _ in 0..self.rng.random_range(2..=5) {
                    let c = self.point(extent);
                    let big = self.rng.random_range(2.0..6.0);
                    if self.rng.random_bool(0.5) {
                        v.push(Shape::Sphere {
                            center: c,
                            radius: big,
                        });
                    }
                    for _ in 0..self.rng.random_range(4..=30) {
                        let s = Shape::Sphere {
                            center: c + self.point(big),
                            radius: self.rng.random_range(0.05..0.8),
                        };
                        v.push(s);
                        if self.rng.random_bool(0.1) {
                            v.push(s);
                        }
                    }
                }
            }
            BvhSceneKind::PlanesOnly => {
                for _ in 0..self.rng.random_range(1..=4) {
                    v.push(self.plane());
                }
            }
            BvhSceneKind::Chain => {
                let axis = self.axis();
                for k in 0..CHAIN_SPHERES {
                    let x = 8f64.powi(k);
                    v.push(Shape::Sphere {
                        center: axis * x,
                        radius: x * 0.5,
                    });
                }
            }
            BvhSceneKind::Mesh => {
                for _ in 0..self.rng.random_range(2..=6) {
                    let c = self.point(extent).round();
                    let r = f64::from(self.rng.random_range(1..=4));
                    v.extend(octahedron(c, r));
                }
                while v.len() < 60 {
                    let a = self.point(extent);
                    let size = self.rng.random_range(0.5..4.0);
                    let t = Shape::Triangle {
                        p1: a,
                        p2: a + self.unit() * size,
                        p3: a + self.unit() * size,
                    };
                    if !t.is_degenerate() {
                        v.push(t);
                    }
                }
            }
            BvhSceneKind::Slivers => v = self.slivers(),
        }
        BvhScene { kind, objects: v }
    }

    /// A [`BvhSceneKind::Slivers`] scene along a random axis: sliver `k` lies across the axis
    /// at `1 + g·(1.05^k − 1)/0.05` ([`SLIVER_FIRST_GAP`] `g`), `2·`[`SLIVER_HALF_LENGTH`] long
    /// and 1 wide, alternately along the other two axes, each holding the axis.
    pub fn slivers(&mut self) -> Vec<Shape> {
        let axis = self.rng.random_range(0..3);
        let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
        let at = |x: f64, u: f64, w: f64| {
            let mut p = [0.0; 3];
            (p[axis], p[i], p[j]) = (x, u, w);
            DVec3::from_array(p)
        };
        let (l, w) = (SLIVER_HALF_LENGTH, 0.5);
        (0..SLIVERS)
            .map(|k| {
                let x = 1.0 + SLIVER_FIRST_GAP * (1.05f64.powi(k) - 1.0) / 0.05;
                if k % 2 == 0 {
                    Shape::Triangle {
                        p1: at(x, -l, -w),
                        p2: at(x, l, -w),
                        p3: at(x, 0.0, w),
                    }
                } else {
                    Shape::Triangle {
                        p1: at(x, -w, -l),
                        p2: at(x, -w, l),
                        p3: at(x, w, 0.0),
                    }
                }
            })
            .collect()
    }

    /// A scene of `like`'s kind using only the shape kinds its objects use (so it can be
    /// loaded into an accelerator elaborated for it).
    pub fn bvh_scene_like(&mut self, like: &BvhScene) -> BvhScene {
        let tags: Vec<_> = like.objects.iter().map(Shape::tag).collect();
        loop {
            let s = self.bvh_scene_of(like.kind);
            let ok = s.objects.iter().all(|o| tags.contains(&o.tag()));
            if ok {
                return s;
            }
        }
    }

    fn axis(&mut self) -> DVec3 {
        let axes = [DVec3::X, DVec3::Y, DVec3::Z];
        axes[self.rng.random_range(0..3)]
    }

    fn bvh_sphere(&mut self, extent: f64, max_r: f64) -> Shape {
        let center = self.point(extent);
        let radius = if self.rng.random_bool(0.3) {
            f64::from(self.rng.random_range(1..=(max_r as u32).max(1)))
        } else {
            self.rng.random_range(0.1..=max_r)
        };
        Shape::Sphere { center, radius }
    }

    /// `n` primary rays for a traversal scene of `kind`: the kinds of [`Stimulus::ray`], and
    /// for a [`BvhSceneKind::Chain`] rays along its axis from the small end, through every box.
    pub fn bvh_rays(&mut self, kind: BvhSceneKind, objects: &[Shape], n: usize) -> Vec<Ray> {
        (0..n)
            .map(|_| match (kind, objects.first()) {
                (BvhSceneKind::Chain, Some(Shape::Sphere { center, .. }))
                    if self.rng.random_bool(0.7) =>
                {
                    let axis = center.normalize_or_zero();
                    let jitter = self.unit() * 0.01;
                    Ray::new(axis * 0.3 + jitter, axis + jitter * 0.1)
                }
                (BvhSceneKind::Slivers, Some(Shape::Triangle { p1, p3, .. }))
                    if self.rng.random_bool(0.7) =>
                {
                    // Along the axis from before the first sliver, through every one.
                    let axis = (p3 - p1).abs();
                    let axis =
                        DVec3::from_array(
                            [0, 1, 2].map(|a| if axis[a] == 0.0 { 1.0 } else { 0.0 }),
                        );
                    let off = (self.unit() - axis * self.unit().dot(axis)) * 0.2;
                    Ray::new(off, axis)
                }
                (BvhSceneKind::Mesh, Some(_)) if self.rng.random_bool(0.3) => {
                    // Along an axis through a vertex or an edge's midpoint of a triangle (an
                    // octahedron's are exact in every format): edge functions exactly 0, the
                    // watertight test's refined ones.
                    let t = objects[self.rng.random_range(0..objects.len())];
                    let Shape::Triangle { p1, p2, p3 } = t else {
                        return self.ray(objects);
                    };
                    let v = [p1, p2, p3];
                    let i = self.rng.random_range(0..3);
                    let w = [0.0, 0.5][self.rng.random_range(0..2)];
                    let p = v[i] + (v[(i + 1) % 3] - v[i]) * w;
                    let sign = if self.rng.random_bool(0.5) { 1.0 } else { -1.0 };
                    let axis = self.axis() * sign;
                    Ray::new(p - axis * 30.0, axis)
                }
                _ => self.ray(objects),
            })
            .collect()
    }

    /// `n` shadow rays for `objects`: from a primary ray's origin (or a point on a sphere)
    /// towards a light drawn in a box twice the scene's, bounded by the light's distance.
    pub fn shadow_rays(
        &mut self,
        kind: BvhSceneKind,
        objects: &[Shape],
        n: usize,
    ) -> Vec<ShadowRay> {
        let extent = self.constraints.extent.max(1.0) * 3.0;
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            let from = match objects.get(self.rng.random_range(0..objects.len().max(1))) {
                Some(Shape::Sphere { center, radius }) if self.rng.random_bool(0.4) => {
                    *center + self.unit() * *radius
                }
                _ => self.bvh_rays(kind, objects, 1)[0].origin,
            };
            let light = self.point(extent);
            let to = light - from;
            let d = to.length();
            if d > 1e-3 && d.is_finite() {
                out.push((Ray::new(from, to), d));
            }
        }
        out
    }
}

/// An octahedron of radius `r` at `c` (vertices at `±r` on each axis), outward winding.
fn octahedron(c: DVec3, r: f64) -> Vec<Shape> {
    let v = [
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ]
    .map(|d| c + d * r);
    let mut out = Vec::new();
    for (a, b) in [(0, 2), (2, 1), (1, 3), (3, 0)] {
        out.push(Shape::Triangle {
            p1: v[a],
            p2: v[b],
            p3: v[4],
        });
        out.push(Shape::Triangle {
            p1: v[b],
            p2: v[a],
            p3: v[5],
        });
    }
    out
}
