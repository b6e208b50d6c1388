//! The bounding volume hierarchy: its answers are the brute-force loop's for every ray
//! (nearest hit, tie rule, shadow rays' first hit below the light), its node array is
//! deterministic and well formed, and bad shapes are errors.

use glam::DVec3;
use modules::accel::{keep_nearest, BestHit};
use modules::bvh::{
    Bvh, BvhError, Node, TopologyNode, TraversalCounts, MAX_LEAF, NODE_BYTES, SAH_DEPTH,
};
use modules::datapath::{reference, REFERENCE_ALGORITHM};
use modules::geom::{Ray, Shape, ShapeTag};
use modules::Algorithm;

#[path = "support/rng.rs"]
mod rng;
use rng::Rng;

fn brute(shapes: &[Shape], ray: &Ray, alg: Algorithm) -> Option<BestHit> {
    let mut best = None;
    for (i, s) in shapes.iter().enumerate() {
        if let Some(hit) = reference(ray, s, alg) {
            keep_nearest(&mut best, i as u32, hit);
        }
    }
    best
}

/// Spheres of mixed sizes (some overlapping, some exact duplicates for the tie rule) and
/// 0 to 2 planes, in random order.
fn random_scene(rng: &mut Rng) -> Vec<Shape> {
    let n = 1 + rng.below(400) as usize;
    let mut shapes = Vec::with_capacity(n + 2);
    for _ in 0..n {
        let dup = !shapes.is_empty() && rng.unit() < 0.05;
        if dup {
            let k = rng.below(shapes.len() as u64) as usize;
            shapes.push(shapes[k]);
            continue;
        }
        let radius = if rng.unit() < 0.1 {
            rng.range(1e-3, 1e-2)
        } else {
            rng.range(0.05, 2.0)
        };
        shapes.push(Shape::Sphere {
            center: rng.vec(20.0),
            radius,
        });
    }
    for _ in 0..rng.below(3) {
        let at = rng.below(shapes.len() as u64 + 1) as usize;
        shapes.insert(
            at,
            Shape::Plane {
                normal: rng.dir(),
                distance: rng.range(-25.0, 25.0),
            },
        );
    }
    shapes
}

/// Random rays (from outside and inside the objects, some axis-aligned) and, from each
/// primary hit, a shadow ray toward a random light with the renderer's tolerance.
#[test]
fn traversal_gives_the_brute_force_answer_for_every_ray() {
    let mut tests = TraversalCounts::default();
    let mut brute_tests = 0u64;
    let mut primary_hits = 0;
    let mut shadow_blocked = 0;
    for seed in 0..24u64 {
        let seed = 0xB5B0_0000 + seed;
        let mut rng = Rng::new(seed);
        let shapes = random_scene(&mut rng);
        let bvh = Bvh::build(&shapes).unwrap();
        let alg = if seed % 2 == 0 {
            REFERENCE_ALGORITHM
        } else {
            Algorithm::Robust
        };
        for k in 0..1500 {
            let origin = match k % 3 {
                0 => rng.vec(40.0),
                1 => rng.vec(15.0),
                _ => match shapes[rng.below(shapes.len() as u64) as usize] {
                    Shape::Sphere { center, .. } => center,
                    Shape::Plane { .. } => rng.vec(5.0),
                    Shape::Triangle { p1, .. } => p1,
                },
            };
            let dir = if k % 17 == 0 {
                [DVec3::X, -DVec3::Y, DVec3::Z][k % 3]
            } else {
                rng.dir()
            };
            let ray = Ray::new(origin, dir);
            let mut c = TraversalCounts::default();
            let got = bvh.nearest(&ray, alg, &mut c);
            let want = brute(&shapes, &ray, alg);
            assert_eq!(got, want, "seed {seed:#x}, ray {k}: {ray:?}");
            assert_eq!(c.unbounded_tests, bvh.unbounded().len() as u64);
            tests += c;
            brute_tests += shapes.len() as u64;
            let Some(hit) = want else { continue };
            primary_hits += 1;
            // A shadow ray as the renderer sends it: 1e-3 along the light direction, blocked
            // by a hit nearer than the light less the tolerance.
            let light = rng.vec(30.0);
            let to_light = light - hit.hit.point;
            let distance = to_light.length();
            if distance <= 1e-3 {
                continue;
            }
            let l = to_light / distance;
            let shadow = Ray {
                origin: hit.hit.point + 1e-3 * l,
                dir: l,
            };
            let t_max = distance - 1e-3;
            let nearest = brute(&shapes, &shadow, alg);
            let blocked = nearest.is_some_and(|b| b.hit.t < t_max);
            let mut c = TraversalCounts::default();
            assert_eq!(bvh.nearest(&shadow, alg, &mut c), nearest, "seed {seed:#x}");
            let first = bvh.first_hit_below(&shadow, t_max, alg, &mut c);
            assert_eq!(first.is_some(), blocked, "seed {seed:#x}, shadow ray {k}");
            if let Some(f) = first {
                shadow_blocked += 1;
                assert!(f.hit.t < t_max);
                let again = reference(&shadow, &shapes[f.object as usize], alg);
                assert_eq!(again, Some(f.hit), "seed {seed:#x}");
            }
            tests += c;
        }
    }
    assert!(
        primary_hits > 10_000 && shadow_blocked > 1_000,
        "{primary_hits} {shadow_blocked}"
    );
    // The hierarchy does far fewer object tests than every ray against every object.
    assert!(
        tests.object_tests * 5 < brute_tests,
        "{tests:?} against {brute_tests}"
    );
}

/// A random scene with triangles among its spheres: a closed octahedron and loose triangles
/// of mixed sizes. Triangles are bounded by their vertices' box; the traversal gives every
/// ray the brute-force answer with both triangle tests.
#[test]
fn triangles_are_bounded_and_traversed() {
    let mut hits = [0u32; 2];
    for seed in 0..8u64 {
        let seed = 0x7A1A_0000 + seed;
        let mut rng = Rng::new(seed);
        let mut shapes = random_scene(&mut rng);
        let (c, r) = (rng.vec(10.0), rng.range(0.5, 3.0));
        let v = [
            DVec3::X,
            -DVec3::X,
            DVec3::Y,
            -DVec3::Y,
            DVec3::Z,
            -DVec3::Z,
        ]
        .map(|d| c + d * r);
        for (a, b) in [(0, 2), (2, 1), (1, 3), (3, 0)] {
            for z in [4, 5] {
                shapes.push(Shape::Triangle {
                    p1: v[a],
                    p2: v[b],
                    p3: v[z],
                });
            }
        }
        for _ in 0..rng.below(60) {
            let p = rng.vec(20.0);
            let s = if rng.unit() < 0.2 { 1e-2 } else { 2.0 };
            shapes.push(Shape::Triangle {
                p1: p,
                p2: p + rng.vec(s),
                p3: p + rng.vec(s),
            });
        }
        let bvh = Bvh::build(&shapes).unwrap();
        for (i, alg) in [REFERENCE_ALGORITHM, Algorithm::Robust]
            .into_iter()
            .enumerate()
        {
            for k in 0..400 {
                let origin = if k % 2 == 0 {
                    rng.vec(30.0)
                } else {
                    c + rng.vec(r * 0.3)
                };
                let ray = Ray::new(origin, rng.dir());
                let mut n = TraversalCounts::default();
                let want = brute(&shapes, &ray, alg);
                assert_eq!(
                    bvh.nearest(&ray, alg, &mut n),
                    want,
                    "seed {seed:#x}, {alg}, ray {k}: {ray:?}"
                );
                hits[i] += u32::from(want.is_some_and(|h| h.hit.shape == ShapeTag::Triangle));
            }
        }
    }
    assert!(hits.iter().all(|&h| h > 500), "{hits:?}");
}

/// Every bounded object in exactly one leaf, leaves of 1..=MAX_LEAF, boxes nested and holding
/// their spheres, the layout's bytes round-trip, and the same shapes give the same bytes.
#[test]
fn node_array_is_well_formed_and_deterministic() {
    for seed in [1u64, 2, 3, 0xDEC0DE] {
        let mut rng = Rng::new(seed);
        let shapes = random_scene(&mut rng);
        let bvh = Bvh::build(&shapes).unwrap();
        let again = Bvh::build(&shapes.clone()).unwrap();
        assert_eq!(bvh.node_bytes(), again.node_bytes(), "seed {seed}");
        assert_eq!(bvh.object_bytes(), again.object_bytes(), "seed {seed}");
        let bytes = bvh.node_bytes();
        assert_eq!(bytes.len(), bvh.nodes().len() * NODE_BYTES);
        for (k, n) in bvh.nodes().iter().enumerate() {
            let chunk: &[u8; NODE_BYTES] =
                bytes[k * NODE_BYTES..][..NODE_BYTES].try_into().unwrap();
            assert_eq!(&Node::from_bytes(chunk), n);
        }
        let mut seen = vec![0u32; shapes.len()];
        let mut stack = vec![(0usize, 0usize)];
        let mut max_depth = 0;
        while let Some((k, depth)) = stack.pop() {
            max_depth = max_depth.max(depth);
            let n = bvh.nodes()[k];
            let inside = |child: &Node| {
                (0..3).all(|a| {
                    n.bounds.min[a] <= child.bounds.min[a] && child.bounds.max[a] <= n.bounds.max[a]
                })
            };
            if n.is_leaf() {
                assert!(n.count as usize <= MAX_LEAF);
                for &o in &bvh.objects()[n.index as usize..][..n.count as usize] {
                    seen[o as usize] += 1;
                    let Shape::Sphere { center, radius } = shapes[o as usize] else {
                        panic!("seed {seed}: a plane in a leaf");
                    };
                    for a in 0..3 {
                        assert!(n.bounds.min[a] < center[a] - radius);
                        assert!(n.bounds.max[a] > center[a] + radius);
                    }
                }
            } else {
                assert!(n.axis < 3);
                let (a, b) = (k + 1, n.index as usize);
                assert!(b > a && b < bvh.nodes().len());
                assert!(inside(&bvh.nodes()[a]) && inside(&bvh.nodes()[b]));
                stack.push((a, depth + 1));
                stack.push((b, depth + 1));
            }
        }
        assert_eq!(max_depth, bvh.depth());
        for (o, s) in shapes.iter().enumerate() {
            let want = u32::from(matches!(s, Shape::Sphere { .. }));
            assert_eq!(seen[o], want, "seed {seed}: object {o}");
        }
        let planes: Vec<u32> = (0..shapes.len() as u32)
            .filter(|&o| matches!(shapes[o as usize], Shape::Plane { .. }))
            .collect();
        assert_eq!(bvh.unbounded(), planes.as_slice());
    }
}

/// A pair is one leaf (splitting it costs two box tests and saves at most one object test);
/// a far third sphere is split off: a root and two leaves, the bytes of the layout.
#[test]
fn a_pair_is_a_leaf_and_a_far_third_sphere_makes_a_root_and_two_leaves() {
    let s = |x: f64| Shape::Sphere {
        center: DVec3::new(x, 0.0, 0.0),
        radius: 1.0,
    };
    let pair = Bvh::build(&[s(10.0), s(0.0)]).unwrap();
    assert_eq!(pair.nodes().len(), 1);
    assert_eq!((pair.nodes()[0].count, pair.objects()), (2, &[0u32, 1][..]));
    let bvh = Bvh::build(&[s(100.0), s(0.0), s(2.5)]).unwrap();
    let n = bvh.nodes();
    assert_eq!(n.len(), 3);
    assert_eq!((n[0].count, n[0].index, n[0].axis), (0, 2, 0));
    // Centroid order: the spheres at x = 0 and 2.5 (objects 1, 2) go left, in object order.
    let objects = |k: usize| &bvh.objects()[n[k].index as usize..][..n[k].count as usize];
    assert_eq!(objects(1), &[1, 2]);
    assert_eq!(objects(2), &[0]);
    let below = |v: f32| f32::from_bits(v.to_bits() + 1); // one step away from zero
    let b = bvh.node_bytes();
    assert_eq!(&b[0..4], &below(-1.0).to_le_bytes());
    assert_eq!(&b[12..16], &below(101.0).to_le_bytes());
    assert_eq!(&b[24..32], &[2, 0, 0, 0, 0, 0, 0, 0]);
}

/// Coincident spheres (no plane separates them) and exponentially spaced ones (a lopsided
/// SAH tree): depth stays within the stack, and ties go to the lowest index.
#[test]
fn degenerate_inputs_stay_within_the_stack_and_keep_the_tie_rule() {
    let same: Vec<Shape> = (0..1000)
        .map(|_| Shape::Sphere {
            center: DVec3::new(1.0, 2.0, 3.0),
            radius: 0.5,
        })
        .collect();
    let bvh = Bvh::build(&same).unwrap();
    assert!(bvh.depth() <= 10, "{}", bvh.depth());
    let mut c = TraversalCounts::default();
    let ray = Ray::new(DVec3::new(1.0, 2.0, -10.0), DVec3::Z);
    let hit = bvh.nearest(&ray, REFERENCE_ALGORITHM, &mut c).unwrap();
    assert_eq!((hit.object, hit.hit.t), (0, 12.5));
    assert_eq!(c.object_tests, 1000, "every coincident sphere is tested");

    let lopsided: Vec<Shape> = (0..300)
        .map(|k| Shape::Sphere {
            center: DVec3::new(1.08f64.powi(k), 0.0, 0.0),
            radius: 0.25 * 1.08f64.powi(k) * 0.05,
        })
        .collect();
    let bvh = Bvh::build(&lopsided).unwrap();
    assert!(bvh.depth() <= SAH_DEPTH + 30, "{}", bvh.depth());
    let mut rng = Rng::new(0x10B5);
    for k in 0..3000 {
        let ray = Ray::new(rng.vec(2.0) * 1e3 + DVec3::new(-5.0, 0.0, 0.0), rng.dir());
        let ray = if k % 2 == 0 {
            Ray::new(
                DVec3::new(-1.0, 0.0, 0.0),
                DVec3::new(1.0, rng.range(-1e-3, 1e-3), 0.0),
            )
        } else {
            ray
        };
        let mut c = TraversalCounts::default();
        assert_eq!(
            bvh.nearest(&ray, REFERENCE_ALGORITHM, &mut c),
            brute(&lopsided, &ray, REFERENCE_ALGORITHM),
            "seed {:#x}, ray {k}",
            rng.seed()
        );
    }
}

#[test]
fn only_planes_and_bad_shapes() {
    let planes = [Shape::Plane {
        normal: DVec3::Y,
        distance: -1.0,
    }];
    let bvh = Bvh::build(&planes).unwrap();
    assert!(bvh.nodes().is_empty() && bvh.node_bytes().is_empty());
    let mut c = TraversalCounts::default();
    let ray = Ray::new(DVec3::ZERO, -DVec3::Y);
    assert_eq!(
        bvh.nearest(&ray, REFERENCE_ALGORITHM, &mut c)
            .map(|b| b.hit.t),
        Some(1.0)
    );
    assert!(bvh
        .first_hit_below(&ray, 0.5, REFERENCE_ALGORITHM, &mut c)
        .is_none());
    assert_eq!(
        c,
        TraversalCounts {
            rays: 2,
            box_tests: 0,
            object_tests: 2,
            unbounded_tests: 2
        }
    );

    let nan = Shape::Sphere {
        center: DVec3::new(f64::NAN, 0.0, 0.0),
        radius: 1.0,
    };
    let flat = Shape::Sphere {
        center: DVec3::ZERO,
        radius: 0.0,
    };
    let far = Shape::Plane {
        normal: DVec3::Y,
        distance: f64::INFINITY,
    };
    assert_eq!(
        Bvh::build(&[planes[0], nan]),
        Err(BvhError::NonFinite { object: 1 })
    );
    let err = Bvh::build(&[flat]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "object 0 is a sphere of radius 0; the radius must be > 0"
    );
    assert_eq!(Bvh::build(&[far]), Err(BvhError::NonFinite { object: 0 }));
}

/// The tree of a built hierarchy as a topology (node `i`'s children: `i + 1` and `index`).
fn topology_of(bvh: &Bvh) -> Vec<TopologyNode> {
    bvh.nodes()
        .iter()
        .enumerate()
        .map(|(i, n)| {
            if n.is_leaf() {
                let first = n.index as usize;
                TopologyNode::Leaf {
                    objects: bvh.objects()[first..first + n.count as usize].to_vec(),
                }
            } else {
                TopologyNode::Interior {
                    left: i as u32 + 1,
                    right: n.index,
                }
            }
        })
        .collect()
}

/// A random tree over `objects`: random splits of a shuffled list, leaves of 1 to 6 objects,
/// the nodes in a shuffled order (the root's index returned).
fn random_topology(rng: &mut Rng, objects: &[u32]) -> (Vec<TopologyNode>, u32) {
    let mut list = objects.to_vec();
    for i in (1..list.len()).rev() {
        list.swap(i, rng.below(i as u64 + 1) as usize);
    }
    let mut nodes = Vec::new();
    fn split(rng: &mut Rng, list: &[u32], nodes: &mut Vec<TopologyNode>, depth: usize) -> u32 {
        let at = nodes.len() as u32;
        if list.len() <= 1 + rng.below(6) as usize || depth > 40 {
            nodes.push(TopologyNode::Leaf {
                objects: list.to_vec(),
            });
            return at;
        }
        nodes.push(TopologyNode::Leaf { objects: vec![] });
        let mid = 1 + rng.below(list.len() as u64 - 1) as usize;
        let left = split(rng, &list[..mid], nodes, depth + 1);
        let right = split(rng, &list[mid..], nodes, depth + 1);
        nodes[at as usize] = TopologyNode::Interior { left, right };
        at
    }
    let root = split(rng, &list, &mut nodes, 0);
    // Shuffle the node array, renumbering the children.
    let n = nodes.len();
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, rng.below(i as u64 + 1) as usize);
    }
    let mut place = vec![0u32; n];
    for (new, &old) in order.iter().enumerate() {
        place[old] = new as u32;
    }
    let shuffled = order
        .iter()
        .map(|&old| match &nodes[old] {
            TopologyNode::Interior { left, right } => TopologyNode::Interior {
                left: place[*left as usize],
                right: place[*right as usize],
            },
            leaf => leaf.clone(),
        })
        .collect();
    (shuffled, place[root as usize])
}

/// `Bvh::from_topology` with the build's own tree gives the build's nodes (all but the axis);
/// with random trees (leaves beyond `MAX_LEAF`, nodes in any order) the traversal still gives
/// the brute-force answers; trees that are not a hierarchy over the objects are errors.
#[test]
fn another_builders_tree_is_laid_out_and_walked_as_ours() {
    for seed in 0..12u64 {
        let seed = 0x70B0_0000 + seed;
        let mut rng = Rng::new(seed);
        let shapes = random_scene(&mut rng);
        let bvh = Bvh::build(&shapes).unwrap();
        let same = Bvh::from_topology(&shapes, &topology_of(&bvh), 0).unwrap();
        // The same nodes but for the axis byte (the build's is the axis it split on).
        assert_eq!(same.nodes().len(), bvh.nodes().len(), "seed {seed:#x}");
        for (k, (a, b)) in same.nodes().iter().zip(bvh.nodes()).enumerate() {
            let a = Node { axis: b.axis, ..*a };
            assert!(a == *b, "seed {seed:#x}, node {k}: {a:?} against {b:?}");
        }
        assert_eq!(same.object_bytes(), bvh.object_bytes(), "seed {seed:#x}");
        assert_eq!(same.unbounded(), bvh.unbounded(), "seed {seed:#x}");
        assert_eq!(same.depth(), bvh.depth(), "seed {seed:#x}");
        let bounded: Vec<u32> = (0..shapes.len() as u32)
            .filter(|&o| !matches!(shapes[o as usize], Shape::Plane { .. }))
            .collect();
        let (tree, root) = random_topology(&mut rng, &bounded);
        let peer = Bvh::from_topology(&shapes, &tree, root).unwrap();
        for k in 0..400 {
            let ray = Ray::new(rng.vec(30.0), rng.dir());
            let mut c = TraversalCounts::default();
            let want = brute(&shapes, &ray, REFERENCE_ALGORITHM);
            let got = peer.nearest(&ray, REFERENCE_ALGORITHM, &mut c);
            assert_eq!(got, want, "seed {seed:#x}, ray {k}: {ray:?}");
            let t_max = want.map_or(1e9, |b| b.hit.t * 1.5);
            let first = peer.first_hit_below(&ray, t_max, REFERENCE_ALGORITHM, &mut c);
            assert_eq!(first.is_some(), want.is_some(), "seed {seed:#x}, ray {k}");
        }
    }
    let sphere = |x: f64| Shape::Sphere {
        center: DVec3::new(x, 0.0, 0.0),
        radius: 1.0,
    };
    let plane = Shape::Plane {
        normal: DVec3::Y,
        distance: -1.0,
    };
    let shapes = [sphere(0.0), sphere(3.0), plane];
    let leaf = |objects: Vec<u32>| TopologyNode::Leaf { objects };
    let pair = |left, right| TopologyNode::Interior { left, right };
    let err = |nodes: &[TopologyNode], root| match Bvh::from_topology(&shapes, nodes, root)
        .unwrap_err()
    {
        BvhError::Topology { reason } => reason,
        e => panic!("{e}"),
    };
    assert_eq!(
        err(&[leaf(vec![0])], 0),
        "object 1 is in no leaf (1 of 2 bounded objects placed)"
    );
    assert_eq!(
        err(&[leaf(vec![0, 1, 1])], 0),
        "object 1 is in the tree twice"
    );
    assert_eq!(
        err(&[leaf(vec![0, 1, 2])], 0),
        "leaf 0: object 2 is unbounded (a plane)"
    );
    assert_eq!(
        err(&[leaf(vec![0, 7])], 0),
        "leaf 0: object 7 does not exist"
    );
    assert_eq!(
        err(&[pair(1, 2), leaf(vec![0, 1]), leaf(vec![])], 0),
        "leaf 2 is empty"
    );
    assert_eq!(
        err(&[pair(1, 1), leaf(vec![0, 1])], 0),
        "node 1 is reached twice"
    );
    assert_eq!(
        err(&[pair(0, 1), leaf(vec![0, 1])], 0),
        "node 0 is reached twice"
    );
    assert_eq!(
        err(&[leaf(vec![0, 1])], 3),
        "node 3 does not exist (1 nodes)"
    );
    // A chain deeper than the stack: node k's children are node k + 1 and a leaf of its own.
    let depth = 70u32;
    let mut chain: Vec<TopologyNode> = (0..depth).map(|k| pair(k + 1, depth + 1 + k)).collect();
    chain.push(leaf(vec![0]));
    chain.push(leaf(vec![1]));
    chain.extend((1..depth).map(|_| leaf(vec![])));
    assert_eq!(
        err(&chain, 0),
        "node 64 is at depth 64; the traversal's stack holds 64"
    );
    let only_planes = [plane];
    assert!(Bvh::from_topology(&only_planes, &[], 0)
        .unwrap()
        .nodes()
        .is_empty());
    assert!(matches!(
        Bvh::from_topology(&only_planes, &[leaf(vec![0])], 0),
        Err(BvhError::Topology { .. })
    ));
}
