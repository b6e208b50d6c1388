//! A directed traversal: two spheres close together and a third far from them make a
//! two-level tree (the root, a leaf of the pair, a leaf of the third); one ray toward the
//! third. Its walk, step by step on `top.accel.trav.slot0`
//! (setup, the plane list, the root, both children, the leaf), the node cache's first
//! misses, the memory queue and the ray's slice are the snapshot; the VCD too.
//!
//! Cycle figures (bvh, q16.16, 200 MHz): the reciprocals' divider takes 36 cycles and
//! issues one a cycle; a node read that misses waits for the DDR2 model (90 ns to the first
//! beat, 10 ns a 32-byte burst: 22 cycles for a 64-byte line, and one to write it), and so
//! does the leaf's object record (through the same cache); a slab test takes 10 cycles; the
//! sphere's test takes its stages' least cycles.

use glam::DVec3;
use modules::accel::Design;
use modules::geom::{Ray, Shape};
use testbenches::testbench::{Testbench, TraceQuery};
use tlm::trace::Value;

#[test]
fn one_ray_through_a_two_level_tree() {
    let shapes = [
        Shape::Sphere {
            center: DVec3::new(-10.0, 0.0, 20.0),
            radius: 1.0,
        },
        Shape::Sphere {
            center: DVec3::new(-7.5, 0.0, 20.0),
            radius: 1.0,
        },
        Shape::Sphere {
            center: DVec3::new(10.0, 0.0, 20.0),
            radius: 1.0,
        },
        Shape::Plane {
            normal: DVec3::Y,
            distance: -5.0,
        },
    ];
    let mut tb = Testbench::builder(Design::preset("bvh").unwrap())
        .objects(&shapes)
        .check_device(false)
        .build()
        .unwrap();
    let dir = (DVec3::new(10.0, 0.0, 20.0) - DVec3::ZERO).normalize();
    let r = tb.drive_ray(Ray::new(DVec3::ZERO, dir)).unwrap();
    r.assert_hit(2);
    let s = tb.stats();
    // The root's box, then both children's; one sphere and the plane tested.
    assert_eq!(
        (s.box_tests, s.node_fetches, s.intersection_tests),
        (3, 3, 2)
    );
    let t = s.traversal.unwrap();
    // Node 0 (the root) and node 1 share line 0; node 2 is on line 1; the leaf's record is
    // on a line of its own.
    assert_eq!((t.node_cache_misses, t.node_cache_hits), (3, 1));
    assert_eq!(
        t.max_stack, 0,
        "the far child's box is missed: nothing pushed"
    );
    let trace = tb.trace();
    let states: Vec<String> = trace
        .values("top.accel.trav.slot0.state")
        .iter()
        .map(|(_, v)| match v {
            Value::Str(s) => s.clone(),
            other => format!("{other:?}"),
        })
        .collect();
    assert_eq!(
        states,
        ["setup", "planes", "node", "node", "leaf", "idle"],
        "{states:?}"
    );
    testbenches::assert_trace_snapshot!("testbenches_traversal_one_ray", tb);
}
