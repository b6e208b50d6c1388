//! [`Solid`]: a primitive or a CSG node with POV-Ray 3.7's object modifiers, and POV-Ray's
//! CSG rules (csg.cpp) and object-level tests (objects.cpp `Inside_Object`, `Point_In_Clip`,
//! `Ray_In_Bound`, `Find_Intersection`).
//!
//! - union: every child's hits; merge: a child's hits that are inside no other child;
//!   intersection: a child's hits inside every other child; difference: the intersection of
//!   the first child with the later ones inverted.
//! - `inverse` on a CSG node inverts its children and turns a union or merge into an
//!   intersection and an intersection into a merge, as POV-Ray's `Invert` and `Morph` do
//!   (De Morgan); inversions compose by parity here.
//! - `clipped_by`: only hits inside every clipping solid are kept; a clipped solid's inside is
//!   also limited to its clipping solids. The clipping and bounding solids live in the frame
//!   the node itself lives in (after its own transform), and [`Solid::transformed`]
//!   transforms them with the node, as POV-Ray's `Transform_Object` does.
//! - `bounded_by`: when the ray neither hits the bounding solid (at `t >= MIN_ISECT_DEPTH`)
//!   nor starts inside it, the node has no hits.

use super::primitive::GeometryError;
use super::{Aabb, Intersection, Primitive, Ray, Shape, ShapeTests, Transform, MIN_ISECT_DEPTH};
use glam::DVec3;
use std::cell::RefCell;
use std::sync::OnceLock;

/// What a [`Solid`] is.
#[derive(Clone, Debug)]
pub enum SolidKind {
    /// One prepared primitive.
    Primitive(Box<Shape>),
    /// `union { }`.
    Union(Vec<Solid>),
    /// `merge { }`.
    Merge(Vec<Solid>),
    /// `intersection { }`.
    Intersection(Vec<Solid>),
    /// `difference { }`: the first child less the others.
    Difference(Vec<Solid>),
}

/// A primitive or CSG object with its modifiers.
///
/// The boxes used to skip subtrees are computed on first use and kept; the builder methods
/// keep them right, and after changing fields directly call [`Solid::refresh_bounds`].
#[derive(Clone, Debug)]
pub struct Solid {
    /// The shape or CSG operation.
    pub kind: SolidKind,
    /// The object's transform (all its transforms composed in order), `None` for identity.
    pub transform: Option<Transform>,
    /// POV-Ray's `inverse`.
    pub inverse: bool,
    /// `clipped_by { }` solids, in the frame the node lives in.
    pub clipped_by: Vec<Solid>,
    /// `bounded_by { }` solid, in the frame the node lives in.
    pub bounded_by: Option<Box<Solid>>,
    /// A texture index, handed to hits of this node's primitives that have none closer.
    pub texture: Option<u32>,
    /// POV-Ray's `no_shadow`.
    pub no_shadow: bool,
    bounds: OnceLock<NodeBounds>,
}

/// Boxes in the parent frame, indexed by the inversion applied from above (0: none, 1:
/// inverted): `hit` holds every hit point, `solid` every hit point and every inside point.
#[derive(Clone, Copy, Debug)]
struct NodeBounds {
    hit: [Aabb; 2],
    solid: [Aabb; 2],
}

/// A CSG node's operation once inversion is taken into account.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Op {
    Union,
    Merge,
    Intersection,
}

impl Solid {
    /// A node of `kind` with no modifiers.
    pub fn new(kind: SolidKind) -> Solid {
        Solid {
            kind,
            transform: None,
            inverse: false,
            clipped_by: Vec::new(),
            bounded_by: None,
            texture: None,
            no_shadow: false,
            bounds: OnceLock::new(),
        }
    }

    /// A primitive, prepared as POV-Ray's parser does (see [`Shape::new`]).
    pub fn primitive(primitive: Primitive) -> Result<Solid, GeometryError> {
        Ok(Solid::new(SolidKind::Primitive(Box::new(Shape::new(
            primitive,
        )?))))
    }

    /// `union { children }`.
    pub fn union(children: Vec<Solid>) -> Solid {
        Solid::new(SolidKind::Union(children))
    }

    /// `merge { children }`.
    pub fn merge(children: Vec<Solid>) -> Solid {
        Solid::new(SolidKind::Merge(children))
    }

    /// `intersection { children }`.
    pub fn intersection(children: Vec<Solid>) -> Solid {
        Solid::new(SolidKind::Intersection(children))
    }

    /// `difference { children }`.
    pub fn difference(children: Vec<Solid>) -> Solid {
        Solid::new(SolidKind::Difference(children))
    }

    /// Applies `t` after the transforms already there (POV-Ray's `Transform_Object`: a later
    /// `translate` moves the already rotated object), to the clipping and bounding solids too.
    pub fn transformed(mut self, t: &Transform) -> Solid {
        self.transform = Some(match &self.transform {
            Some(a) => a.then(t),
            None => *t,
        });
        self.clipped_by = std::mem::take(&mut self.clipped_by)
            .into_iter()
            .map(|c| c.transformed(t))
            .collect();
        self.bounded_by = self.bounded_by.take().map(|b| Box::new(b.transformed(t)));
        self.refresh_bounds();
        self
    }

    /// POV-Ray's `inverse`.
    pub fn inverted(mut self) -> Solid {
        self.inverse = !self.inverse;
        self.refresh_bounds();
        self
    }

    /// Adds a `clipped_by` solid (given in the frame this node lives in).
    pub fn clipped_by(mut self, clip: Solid) -> Solid {
        self.clipped_by.push(clip);
        self.refresh_bounds();
        self
    }

    /// Sets the `bounded_by` solid (given in the frame this node lives in).
    pub fn bounded_by(mut self, bound: Solid) -> Solid {
        self.bounded_by = Some(Box::new(bound));
        self
    }

    /// Sets the texture index.
    pub fn with_texture(mut self, texture: u32) -> Solid {
        self.texture = Some(texture);
        self
    }

    /// Sets `no_shadow`.
    pub fn with_no_shadow(mut self) -> Solid {
        self.no_shadow = true;
        self
    }

    /// Forgets the kept boxes of this node (not its children's) after a direct change of
    /// its fields.
    pub fn refresh_bounds(&mut self) {
        self.bounds = OnceLock::new();
    }

    /// The shape, for a primitive node.
    pub fn shape(&self) -> Option<&Shape> {
        match &self.kind {
            SolidKind::Primitive(s) => Some(s),
            _ => None,
        }
    }

    /// A box holding every point a ray can hit, in the frame the node lives in (infinite for
    /// planes, quadrics and what contains them).
    pub fn bounds(&self) -> Aabb {
        self.node_bounds().hit[0]
    }

    /// A box holding every hit point and every point [`Solid::inside`] accepts.
    pub fn inside_bounds(&self) -> Aabb {
        self.node_bounds().solid[0]
    }

    /// Every intersection of `ray` with the solid, in no particular order, each beyond its
    /// primitive's own minimum depth (POV-Ray's per-shape `DEPTH_TOLERANCE`); appended to
    /// `out`. `counts` gets one test per primitive tested.
    pub fn all_intersections(
        &self,
        ray: &Ray,
        out: &mut Vec<Intersection>,
        counts: &mut ShapeTests,
    ) {
        let start = out.len();
        self.collect(ray, false, out, counts);
        for h in &mut out[start..] {
            h.point = ray.at(h.t);
            h.normal = h.normal.normalize();
        }
    }

    /// The nearest intersection with `t_min <= t < t_max` (POV-Ray takes
    /// `t_min = MIN_ISECT_DEPTH`); on equal depths the one POV-Ray's depth stack gives first.
    pub fn nearest(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        counts: &mut ShapeTests,
    ) -> Option<Intersection> {
        thread_local! {
            static SCRATCH: RefCell<Vec<Intersection>> = const { RefCell::new(Vec::new()) };
        }
        SCRATCH.with(|cell| match cell.try_borrow_mut() {
            Ok(mut scratch) => self.nearest_with(ray, t_min, t_max, counts, &mut scratch),
            Err(_) => self.nearest_with(ray, t_min, t_max, counts, &mut Vec::new()),
        })
    }

    /// [`Solid::nearest`] with a caller's scratch vector (cleared first).
    pub fn nearest_with(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        counts: &mut ShapeTests,
        scratch: &mut Vec<Intersection>,
    ) -> Option<Intersection> {
        scratch.clear();
        self.collect(ray, false, scratch, counts);
        // POV-Ray pops its depth stack (last pushed first) and keeps a strictly closer hit.
        let mut best: Option<Intersection> = None;
        for h in scratch.iter().rev() {
            let closer = match &best {
                None => true,
                Some(b) => h.t < b.t,
            };
            if h.t >= t_min && h.t < t_max && closer {
                best = Some(*h);
            }
        }
        scratch.clear();
        best.map(|mut h| {
            h.point = ray.at(h.t);
            h.normal = h.normal.normalize();
            h
        })
    }

    /// POV-Ray's `Inside_Object` for a point in the frame the node lives in: inside every
    /// clipping solid and inside the node (its `inverse` included).
    pub fn inside(&self, p: DVec3) -> bool {
        self.inside_flipped(p, false)
    }

    fn node_bounds(&self) -> &NodeBounds {
        self.bounds.get_or_init(|| self.compute_bounds())
    }

    /// The operation and, per child, whether it is inverted, given this node's effective
    /// inversion.
    fn op(&self, inv: bool) -> Option<(Op, &[Solid], bool, bool)> {
        // (op, children, flip of the first child, flip of the others)
        match &self.kind {
            SolidKind::Primitive(_) => None,
            SolidKind::Union(c) => Some(if inv {
                (Op::Intersection, c, true, true)
            } else {
                (Op::Union, c, false, false)
            }),
            SolidKind::Merge(c) => Some(if inv {
                (Op::Intersection, c, true, true)
            } else {
                (Op::Merge, c, false, false)
            }),
            SolidKind::Intersection(c) => Some(if inv {
                (Op::Merge, c, true, true)
            } else {
                (Op::Intersection, c, false, false)
            }),
            SolidKind::Difference(c) => Some(if inv {
                (Op::Merge, c, true, false)
            } else {
                (Op::Intersection, c, false, true)
            }),
        }
    }

    fn compute_bounds(&self) -> NodeBounds {
        let mut nb = NodeBounds {
            hit: [Aabb::EMPTY; 2],
            solid: [Aabb::EMPTY; 2],
        };
        let clip = self.clipped_by.iter().fold(Aabb::INFINITE, |acc, c| {
            acc.intersection(&c.node_bounds().solid[0])
        });
        for f in 0..2 {
            let inv = self.inverse ^ (f == 1);
            let (hit, solid) = match &self.kind {
                SolidKind::Primitive(s) => (s.surface_bounds(), s.inside_bounds(inv).padded()),
                _ => {
                    let (op, children, first, rest) = self.op(inv).expect("CSG node");
                    let child = |i: usize| {
                        let b = children[i].node_bounds();
                        let k = usize::from(if i == 0 { first } else { rest });
                        (b.hit[k], b.solid[k])
                    };
                    let hits =
                        (0..children.len()).fold(Aabb::EMPTY, |acc, i| acc.union(&child(i).0));
                    match op {
                        Op::Union | Op::Merge => (
                            hits,
                            (0..children.len()).fold(Aabb::EMPTY, |acc, i| acc.union(&child(i).1)),
                        ),
                        Op::Intersection => {
                            let s = (0..children.len())
                                .fold(Aabb::INFINITE, |acc, i| acc.intersection(&child(i).1));
                            (s.intersection(&hits), s)
                        }
                    }
                }
            };
            let (hit, solid) = match &self.transform {
                Some(t) => (hit.transformed(t).padded(), solid.transformed(t).padded()),
                None => (hit, solid),
            };
            nb.hit[f] = hit.intersection(&clip);
            nb.solid[f] = solid.intersection(&clip);
        }
        nb
    }

    /// Appends the hits (t and a normal in the parent frame, not yet unit) of the node seen
    /// with `flip` inversions from above, for `ray` in the parent frame.
    fn collect(&self, ray: &Ray, flip: bool, out: &mut Vec<Intersection>, counts: &mut ShapeTests) {
        let nb = self.node_bounds();
        if !nb.hit[usize::from(flip)].hit_by(ray, 0.0, f64::INFINITY) {
            return;
        }
        if let Some(bound) = &self.bounded_by {
            if !ray_in_bound(bound, ray, out, counts) {
                return;
            }
        }
        let inv = self.inverse ^ flip;
        let local = match &self.transform {
            Some(t) => ray.to_local(t),
            None => *ray,
        };
        let start = out.len();
        match &self.kind {
            SolidKind::Primitive(shape) => {
                let kind = shape.kind();
                shape.intersect(&local, inv, counts, &mut |t, normal| {
                    out.push(Intersection {
                        t,
                        point: DVec3::ZERO,
                        normal,
                        texture: None,
                        shape: kind,
                        no_shadow: false,
                    })
                });
            }
            _ => {
                let (op, children, first, rest) = self.op(inv).expect("CSG node");
                let flip_of = |i: usize| if i == 0 { first } else { rest };
                for (i, child) in children.iter().enumerate() {
                    let from = out.len();
                    child.collect(&local, flip_of(i), out, counts);
                    if op == Op::Union || out.len() == from {
                        continue;
                    }
                    retain_from(out, from, |h| {
                        let p = local.at(h.t);
                        let mut others = children.iter().enumerate().filter(|(j, _)| *j != i);
                        match op {
                            Op::Intersection => {
                                others.all(|(j, c)| c.inside_flipped(p, flip_of(j)))
                            }
                            _ => !others.any(|(j, c)| c.inside_flipped(p, flip_of(j))),
                        }
                    });
                }
            }
        }
        if !self.clipped_by.is_empty() && out.len() > start {
            retain_from(out, start, |h| {
                let p = ray.at(h.t);
                self.clipped_by.iter().all(|c| c.inside(p))
            });
        }
        for h in &mut out[start..] {
            if let Some(t) = &self.transform {
                h.normal = t.transform_normal(h.normal);
            }
            if h.texture.is_none() {
                h.texture = self.texture;
            }
            h.no_shadow |= self.no_shadow;
        }
    }

    fn inside_flipped(&self, p: DVec3, flip: bool) -> bool {
        let nb = self.node_bounds();
        if !nb.solid[usize::from(flip)].contains(p) {
            return false;
        }
        if !self.clipped_by.iter().all(|c| c.inside(p)) {
            return false;
        }
        let inv = self.inverse ^ flip;
        let q = match &self.transform {
            Some(t) => t.inverse_transform_point(p),
            None => p,
        };
        match &self.kind {
            SolidKind::Primitive(s) => s.inside(q, inv),
            _ => {
                let (op, children, first, rest) = self.op(inv).expect("CSG node");
                let flip_of = |i: usize| if i == 0 { first } else { rest };
                let mut each = children.iter().enumerate();
                match op {
                    // A merge's inside is its union's (csg.cpp: CSGMerge inherits it).
                    Op::Union | Op::Merge => each.any(|(i, c)| c.inside_flipped(q, flip_of(i))),
                    Op::Intersection => each.all(|(i, c)| c.inside_flipped(q, flip_of(i))),
                }
            }
        }
    }
}

/// POV-Ray's `Ray_In_Bound` for one bounding solid: the ray hits it at
/// `t >= MIN_ISECT_DEPTH`, or starts inside it. `scratch` is used above its current length
/// and left as it was.
fn ray_in_bound(
    bound: &Solid,
    ray: &Ray,
    scratch: &mut Vec<Intersection>,
    counts: &mut ShapeTests,
) -> bool {
    let mark = scratch.len();
    bound.collect(ray, false, scratch, counts);
    let hit = scratch[mark..].iter().any(|h| h.t >= MIN_ISECT_DEPTH);
    scratch.truncate(mark);
    hit || bound.inside(ray.origin)
}

/// Keeps, in `v[from..]`, the entries `keep` accepts (order not kept).
fn retain_from(
    v: &mut Vec<Intersection>,
    from: usize,
    mut keep: impl FnMut(&Intersection) -> bool,
) {
    let mut w = from;
    for r in from..v.len() {
        if keep(&v[r]) {
            v.swap(w, r);
            w += 1;
        }
    }
    v.truncate(w);
}

#[cfg(test)]
mod tests {
    use super::super::primitive::test_util::{close, hits_of, near};
    use super::super::ShapeKind;
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    fn sphere(c: DVec3, r: f64) -> Solid {
        Solid::primitive(Primitive::Sphere {
            center: c,
            radius: r,
        })
        .unwrap()
    }

    fn cube(h: f64) -> Solid {
        Solid::primitive(Primitive::Box {
            corner1: DVec3::splat(-h),
            corner2: DVec3::splat(h),
        })
        .unwrap()
    }

    fn ray(o: DVec3, d: DVec3) -> Ray {
        Ray::new(o, d)
    }

    #[test]
    fn box_minus_sphere() {
        let d = Solid::difference(vec![
            cube(1.0).with_texture(1),
            sphere(DVec3::ZERO, 0.5).with_texture(2),
        ]);
        let h = hits_of(&d, &ray(DVec3::new(0.0, 0.0, -5.0), DVec3::Z));
        let ts: Vec<f64> = h.iter().map(|h| h.t).collect();
        assert_eq!(ts.len(), 4, "{ts:?}");
        for (t, want) in ts.iter().zip([4.0, 4.5, 5.5, 6.0]) {
            near(*t, want);
        }
        close(h[0].normal, -DVec3::Z);
        // The cavity's wall: the sphere's own (outward) normal, as POV-Ray gives it.
        close(h[1].normal, -DVec3::Z);
        assert_eq!(h[1].shape, ShapeKind::Sphere);
        assert_eq!(h[1].texture, Some(2));
        assert_eq!(h[0].texture, Some(1));
        assert!(d.inside(DVec3::new(0.0, 0.0, 0.75)));
        assert!(!d.inside(DVec3::ZERO));
        // Off the sphere, only the box.
        assert_eq!(
            hits_of(&d, &ray(DVec3::new(0.8, 0.8, -5.0), DVec3::Z)).len(),
            2
        );
    }

    #[test]
    fn union_merge_intersection() {
        let a = sphere(DVec3::new(-0.5, 0.0, 0.0), 1.0);
        let b = sphere(DVec3::new(0.5, 0.0, 0.0), 1.0);
        let r = ray(DVec3::new(-5.0, 0.0, 0.0), DVec3::X);
        let u = Solid::union(vec![a.clone(), b.clone()]);
        let m = Solid::merge(vec![a.clone(), b.clone()]);
        let i = Solid::intersection(vec![a.clone(), b.clone()]);
        let t = |s: &Solid| hits_of(s, &r).iter().map(|h| h.t).collect::<Vec<_>>();
        assert_eq!(t(&u).len(), 4);
        let tm = t(&m);
        assert_eq!(tm.len(), 2);
        near(tm[0], 3.5);
        near(tm[1], 6.5);
        let ti = t(&i);
        assert_eq!(ti.len(), 2);
        near(ti[0], 4.5);
        near(ti[1], 5.5);
        assert!(u.inside(DVec3::new(1.2, 0.0, 0.0)) && m.inside(DVec3::new(1.2, 0.0, 0.0)));
        assert!(!i.inside(DVec3::new(1.2, 0.0, 0.0)) && i.inside(DVec3::ZERO));
        // An inverted union is the intersection of the inverted children: only the outer
        // surface remains.
        let iu = u.clone().inverted();
        assert_eq!(t(&iu).len(), 2);
        assert!(!iu.inside(DVec3::ZERO) && iu.inside(DVec3::new(3.0, 0.0, 0.0)));
        let ni = Solid::intersection(vec![a, b]).inverted();
        assert!(ni.inside(DVec3::new(1.2, 0.0, 0.0)));
    }

    #[test]
    fn rotate_and_scale_a_box() {
        // A 2x1x1 box along x, rotated 90 degrees about y, lies along z (POV-Ray's +x -> -z).
        let b = Solid::primitive(Primitive::Box {
            corner1: DVec3::new(0.0, -0.5, -0.5),
            corner2: DVec3::new(2.0, 0.5, 0.5),
        })
        .unwrap()
        .transformed(&Transform::rotate(DVec3::new(0.0, 90.0, 0.0)));
        assert!(b.inside(DVec3::new(0.0, 0.0, -1.5)));
        assert!(!b.inside(DVec3::new(0.0, 0.0, 1.5)));
        let h = hits_of(&b, &ray(DVec3::new(0.0, 0.0, -5.0), DVec3::Z));
        near(h[0].t, 3.0);
        close(h[0].normal, -DVec3::Z);
        close(h[0].point, DVec3::new(0.0, 0.0, -2.0));
        let bb = b.bounds();
        assert!(bb.min.z < -1.99 && bb.max.z > -0.01 && bb.max.z < 0.01);
    }

    #[test]
    fn non_uniformly_scaled_sphere_normal() {
        // Unit sphere scaled <2, 1, 1>: the ellipse x²/4 + y² = 1; at (sqrt2, sqrt(1/2)) the
        // normal is along (x/4, y) = (sqrt2/4, sqrt(1/2)).
        let s = sphere(DVec3::ZERO, 1.0).transformed(&Transform::scale(DVec3::new(2.0, 1.0, 1.0)));
        let p = DVec3::new(2f64.sqrt(), 0.5f64.sqrt(), 0.0);
        let h = hits_of(&s, &ray(p - DVec3::Y * 3.0 + DVec3::Z * 0.0, DVec3::Y));
        let top = h.iter().find(|h| h.point.y > 0.0).unwrap();
        close(top.point, p);
        close(
            top.normal,
            DVec3::new(2f64.sqrt() / 4.0, 0.5f64.sqrt(), 0.0).normalize(),
        );
        let h = hits_of(&s, &ray(DVec3::new(-5.0, 0.0, 0.0), DVec3::X));
        near(h[0].t, 3.0);
        near(h[1].t, 7.0);
        assert!(s.inside(DVec3::new(1.9, 0.0, 0.0)) && !s.inside(DVec3::new(0.0, 1.1, 0.0)));
    }

    #[test]
    fn later_translate_applies_after_rotate() {
        let s = sphere(DVec3::new(1.0, 0.0, 0.0), 0.25)
            .transformed(&Transform::rotate(DVec3::new(0.0, 0.0, 90.0)))
            .transformed(&Transform::translate(DVec3::new(0.0, 0.0, 3.0)));
        assert!(s.inside(DVec3::new(0.0, 1.0, 3.0)));
        let t = Solid::union(vec![sphere(DVec3::new(1.0, 0.0, 0.0), 0.25)])
            .transformed(&Transform::translate(DVec3::new(0.0, 0.0, 3.0)))
            .transformed(&Transform::rotate(DVec3::new(0.0, 0.0, 90.0)));
        assert!(t.inside(DVec3::new(0.0, 1.0, 3.0)));
    }

    #[test]
    fn clipped_and_bounded() {
        // A sphere clipped by the half-space y <= 0 is a bowl.
        let plane = Solid::primitive(Primitive::Plane {
            normal: DVec3::Y,
            distance: 0.0,
        })
        .unwrap();
        let bowl = sphere(DVec3::ZERO, 1.0).clipped_by(plane.clone());
        let h = hits_of(&bowl, &ray(DVec3::new(0.0, 5.0, 0.0), -DVec3::Y));
        assert_eq!(h.len(), 1);
        near(h[0].t, 6.0);
        assert!(!bowl.inside(DVec3::new(0.0, 0.5, 0.0)));
        assert!(bowl.inside(DVec3::new(0.0, -0.5, 0.0)));
        // Transforming the clipped object moves the clip with it.
        let moved = bowl.transformed(&Transform::translate(DVec3::new(0.0, 10.0, 0.0)));
        let h = hits_of(&moved, &ray(DVec3::new(0.0, 15.0, 0.0), -DVec3::Y));
        assert_eq!(h.len(), 1);
        near(h[0].t, 6.0);
        // A bound the ray misses hides the object; one the ray starts in doesn't.
        let bounded = sphere(DVec3::ZERO, 1.0)
            .bounded_by(cube(0.5).transformed(&Transform::translate(DVec3::X * 3.0)));
        let mut counts = ShapeTests::default();
        let mut out = Vec::new();
        bounded.all_intersections(
            &ray(DVec3::new(0.0, 0.0, -5.0), DVec3::Z),
            &mut out,
            &mut counts,
        );
        assert!(out.is_empty());
        // The bound's own box already rejects that ray: nothing is tested.
        assert_eq!(counts.total(), 0);
        bounded.all_intersections(
            &ray(DVec3::new(3.0, 0.0, 0.0), -DVec3::X),
            &mut out,
            &mut counts,
        );
        assert_eq!(out.len(), 2);
        assert_eq!(counts.get(ShapeKind::Sphere), 1);
        assert_eq!(counts.get(ShapeKind::Box), 1);
    }

    #[test]
    fn nearest_and_flags() {
        let u = Solid::union(vec![
            sphere(DVec3::new(0.0, 0.0, 5.0), 1.0),
            cube(1.0).with_texture(7).with_no_shadow(),
        ])
        .with_texture(3);
        let mut c = ShapeTests::default();
        let n = u
            .nearest(
                &ray(DVec3::new(0.0, 0.0, -5.0), DVec3::Z),
                MIN_ISECT_DEPTH,
                f64::INFINITY,
                &mut c,
            )
            .unwrap();
        near(n.t, 4.0);
        assert_eq!(n.texture, Some(7));
        assert!(n.no_shadow);
        let n = u
            .nearest(
                &ray(DVec3::new(0.0, 0.0, 2.0), DVec3::Z),
                MIN_ISECT_DEPTH,
                f64::INFINITY,
                &mut c,
            )
            .unwrap();
        near(n.t, 2.0);
        assert_eq!(n.texture, Some(3));
        assert!(!n.no_shadow);
        assert!(u
            .nearest(
                &ray(DVec3::new(0.0, 0.0, 2.0), DVec3::Z),
                MIN_ISECT_DEPTH,
                1.5,
                &mut c
            )
            .is_none());
        // Culled by the boxes: a ray far away tests nothing.
        let before = c.total();
        assert!(u
            .nearest(
                &ray(DVec3::new(50.0, 0.0, 0.0), DVec3::Y),
                0.0,
                f64::INFINITY,
                &mut c
            )
            .is_none());
        assert_eq!(c.total(), before);
    }

    fn no_culling(s: &mut Solid) {
        s.bounds = OnceLock::new();
        let all = NodeBounds {
            hit: [Aabb::INFINITE; 2],
            solid: [Aabb::INFINITE; 2],
        };
        let _ = s.bounds.set(all);
        match &mut s.kind {
            SolidKind::Primitive(_) => {}
            SolidKind::Union(c)
            | SolidKind::Merge(c)
            | SolidKind::Intersection(c)
            | SolidKind::Difference(c) => c.iter_mut().for_each(no_culling),
        }
    }

    /// Random closed CSG objects: along each ray, every hit is where the solid's inside
    /// changes, and bounding-box culling loses no hit.
    #[test]
    fn hits_are_where_the_inside_changes() {
        let seed = 0x5eed_0001_u64;
        let mut rng = Pcg64::seed_from_u64(seed);
        let v = |rng: &mut Pcg64, s: f64| {
            DVec3::new(
                rng.random_range(-s..s),
                rng.random_range(-s..s),
                rng.random_range(-s..s),
            )
        };
        for case in 0..40 {
            let mut parts = Vec::new();
            for _ in 0..3 {
                let c = v(&mut rng, 0.6);
                let p = match rng.random_range(0..4) {
                    0 => Primitive::Sphere {
                        center: c,
                        radius: rng.random_range(0.3..0.9),
                    },
                    1 => Primitive::Box {
                        corner1: c - DVec3::splat(0.5),
                        corner2: c + v(&mut rng, 0.6).abs() + DVec3::splat(0.1),
                    },
                    2 => Primitive::Cylinder {
                        base: c,
                        cap: c + v(&mut rng, 1.0) + DVec3::splat(0.2),
                        radius: 0.4,
                        open: false,
                    },
                    _ => Primitive::Torus {
                        major: 0.6,
                        minor: 0.25,
                        sturm: false,
                    },
                };
                let rot = Transform::rotate(v(&mut rng, 90.0))
                    .then(&Transform::scale(DVec3::new(1.0, 1.3, 0.8)));
                parts.push(Solid::primitive(p).unwrap().transformed(&rot));
            }
            let solid = match case % 3 {
                0 => Solid::merge(parts),
                1 => Solid::intersection(parts),
                _ => Solid::difference(parts),
            };
            for _ in 0..30 {
                let o = v(&mut rng, 1.0).normalize() * 4.0;
                let target = v(&mut rng, 0.5);
                let r = ray(o, (target - o).normalize());
                let h = hits_of(&solid, &r);
                for hit in &h {
                    let before = solid.inside(r.at(hit.t - 1e-5));
                    let after = solid.inside(r.at(hit.t + 1e-5));
                    assert!(
                        before != after,
                        "seed {seed:#x} case {case}: hit at {} is not a boundary ({hit:?})",
                        hit.t
                    );
                    assert!((hit.normal.length() - 1.0).abs() < 1e-9);
                    // The normal is across the boundary; for merges and intersections it points
                    // out of the solid (a difference's cut faces keep the removed shape's own
                    // outward normal, which points into the solid, as in POV-Ray).
                    let behind = solid.inside(hit.point - hit.normal * 1e-5);
                    let ahead = solid.inside(hit.point + hit.normal * 1e-5);
                    assert!(
                        behind != ahead,
                        "seed {seed:#x} case {case}: normal along the surface at {hit:?}"
                    );
                    if case % 3 != 2 {
                        assert!(
                            behind,
                            "seed {seed:#x} case {case}: normal not outward at {hit:?}"
                        );
                    }
                }
                // Without culling (infinite boxes everywhere) the same hits come back.
                let mut plain = solid.clone();
                no_culling(&mut plain);
                assert_eq!(
                    hits_of(&plain, &r).len(),
                    h.len(),
                    "seed {seed:#x} case {case}"
                );
            }
        }
    }
}
