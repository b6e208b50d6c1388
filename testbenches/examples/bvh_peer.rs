//! The hierarchy builder against a peer's: the `obvhs` crate's BVH2 builder (PLOC with
//! reinsertion and leaf collapsing) over the same objects' boxes, its tree laid out and walked
//! by our traversal ([`Bvh::from_topology`]), so the counts compare the builders alone. Every
//! ray of the f64 render (primary and shadow rays) goes through both trees; their answers must
//! agree (the nearest hit; for a shadow ray, whether it is blocked). Prints a Markdown table of
//! ray-box plus ray-object tests per ray, one row per scene or model.
//!
//! ```sh
//! cargo run --release -p testbenches --example bvh_peer -- [--size WxH] SCENE_OR_MODEL...
//! ```
//!
//! `SCENE_OR_MODEL` is a `.pov` scene or an OBJ or PLY model (framed as `rtaccel render` frames
//! it). The peers are `obvhs` 0.4's `medium_build` and `slow_build` parameters (the latter's
//! spatial pre-splits do not apply to a build over boxes), each with leaves of at most
//! [`MAX_LEAF`] objects as ours.
#![forbid(unsafe_code)]

use std::path::Path;
use std::time::Duration;

use modules::bvh::{object_bounds, Bvh, TopologyNode, TraversalCounts, MAX_LEAF};
use modules::datapath::REFERENCE_ALGORITHM;
use modules::geom::{Camera, Ray, Shape};
use obvhs::aabb::Aabb;
use obvhs::BvhBuildParams;
use testbenches::mesh_file::Mesh;
use testbenches::numbers::group_digits as group;
use testbenches::render::{render, BestHit, Intersector, RenderOptions};
use testbenches::scene::{parse_file, Scene};

fn fail(msg: &str) -> ! {
    eprintln!("bvh_peer: {msg}");
    std::process::exit(2);
}

fn load(arg: &str, opts: &RenderOptions) -> Scene {
    let path = Path::new(arg);
    if testbenches::mesh_file::MeshFormat::of_path(path).is_some() {
        let mesh = Mesh::load(path).unwrap_or_else(|e| fail(&e.to_string()));
        mesh.scene(opts.width, opts.height)
            .unwrap_or_else(|e| fail(&e.to_string()))
            .0
    } else {
        parse_file(path).unwrap_or_else(|e| fail(&e.to_string()))
    }
}

/// The peer's tree over `shapes`, built with `params` (leaves of at most [`MAX_LEAF`]).
fn peer(shapes: &[Shape], params: BvhBuildParams) -> Bvh {
    // Our own build's boxes (f32, rounded outwards) of the bounded objects.
    let mut bounded = Vec::new();
    let mut boxes = Vec::new();
    for (k, s) in shapes.iter().enumerate() {
        if let Some(b) = object_bounds(s).unwrap_or_else(|e| fail(&e.to_string())) {
            bounded.push(k as u32);
            boxes.push(Aabb {
                min: b.min.map(|v| v as f32).into(),
                max: b.max.map(|v| v as f32).into(),
            });
        }
    }
    if boxes.is_empty() {
        return Bvh::from_topology(shapes, &[], 0).unwrap_or_else(|e| fail(&e.to_string()));
    }
    let params = BvhBuildParams {
        max_prims_per_leaf: MAX_LEAF as u32,
        ..params
    };
    let mut build_time = Duration::ZERO;
    let tree = obvhs::bvh2::builder::build_bvh2(&boxes, params, &mut build_time);
    let nodes: Vec<TopologyNode> = tree
        .nodes
        .iter()
        .map(|n| {
            if n.prim_count > 0 {
                let first = n.first_index as usize;
                let run = &tree.primitive_indices[first..first + n.prim_count as usize];
                TopologyNode::Leaf {
                    objects: run.iter().map(|&p| bounded[p as usize]).collect(),
                }
            } else {
                TopologyNode::Interior {
                    left: n.first_index,
                    right: n.first_index + 1,
                }
            }
        })
        .collect();
    Bvh::from_topology(shapes, &nodes, 0).unwrap_or_else(|e| fail(&format!("obvhs' tree: {e}")))
}

/// Every ray through each tree: the first tree's answers, checked against the others'.
struct Trees {
    trees: Vec<Bvh>,
    counts: Vec<TraversalCounts>,
    disagreements: u64,
}

impl Trees {
    fn nearest(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        rays.iter()
            .map(|r| {
                let answers: Vec<Option<BestHit>> = self
                    .trees
                    .iter()
                    .zip(&mut self.counts)
                    .map(|(t, c)| t.nearest(r, REFERENCE_ALGORITHM, c))
                    .collect();
                if answers.iter().any(|a| *a != answers[0]) {
                    self.disagreements += 1;
                }
                answers[0]
            })
            .collect()
    }
}

impl Intersector for Trees {
    fn load(&mut self, shapes: &[Shape]) -> Result<(), String> {
        if self.trees.iter().all(|t| t.shapes() == shapes) {
            Ok(())
        } else {
            Err("the trees were built over other shapes".into())
        }
    }

    fn find_intersections(&mut self, rays: &[Ray]) -> Vec<Option<BestHit>> {
        self.nearest(rays)
    }

    fn find_primary_intersections(
        &mut self,
        _camera: &Camera,
        _row: u32,
        rays: &[Ray],
    ) -> Vec<Option<BestHit>> {
        self.nearest(rays)
    }

    fn find_shadow_intersections(&mut self, rays: &[Ray], t_max: &[f64]) -> Vec<Option<BestHit>> {
        rays.iter()
            .zip(t_max)
            .map(|(r, &t)| {
                let answers: Vec<Option<BestHit>> = self
                    .trees
                    .iter()
                    .zip(&mut self.counts)
                    .map(|(tree, c)| tree.first_hit_below(r, t, REFERENCE_ALGORITHM, c))
                    .collect();
                if answers.iter().any(|a| a.is_some() != answers[0].is_some()) {
                    self.disagreements += 1;
                }
                answers[0]
            })
            .collect()
    }
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    let mut opts = RenderOptions {
        width: 320,
        height: 240,
    };
    let mut scenes = Vec::new();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--size" => {
                let v = args.next().unwrap_or_else(|| fail("--size needs WxH"));
                let (w, h) = v
                    .split_once('x')
                    .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
                    .filter(|&(w, h): &(u32, u32)| w > 0 && h > 0)
                    .unwrap_or_else(|| fail(&format!("--size {v}: expected WxH, e.g. 320x240")));
                opts = RenderOptions {
                    width: w,
                    height: h,
                };
            }
            _ if a.starts_with("--") => fail(&format!("unknown option {a}")),
            _ => scenes.push(a),
        }
    }
    if scenes.is_empty() {
        fail("usage: bvh_peer [--size WxH] SCENE_OR_MODEL...");
    }
    println!(
        "| scene | objects | rays | ours: nodes | ours: box + object tests / ray | obvhs medium_build | vs ours | obvhs slow_build | vs ours |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for name in scenes {
        let scene = load(&name, &opts);
        let shapes = scene.shapes();
        let ours = Bvh::build(&shapes).unwrap_or_else(|e| fail(&format!("{name}: {e}")));
        let nodes = ours.nodes().len();
        let trees = vec![
            ours,
            peer(&shapes, BvhBuildParams::medium_build()),
            peer(&shapes, BvhBuildParams::slow_build()),
        ];
        let mut both = Trees {
            counts: vec![TraversalCounts::default(); trees.len()],
            trees,
            disagreements: 0,
        };
        render(&scene, &mut both, &opts, &mut |_, _| {})
            .unwrap_or_else(|e| fail(&format!("{name}: {e}")));
        if both.disagreements > 0 {
            fail(&format!(
                "{name}: the trees disagree on {} rays",
                both.disagreements
            ));
        }
        let per_ray: Vec<f64> = both
            .counts
            .iter()
            .map(|c| (c.box_tests + c.object_tests) as f64 / c.rays.max(1) as f64)
            .collect();
        let vs = |k: usize| 100.0 * (per_ray[k] - per_ray[0]) / per_ray[0];
        let short = Path::new(&name)
            .file_name()
            .map_or(name.clone(), |f| f.to_string_lossy().into_owned());
        println!(
            "| `{short}` | {} | {} | {} | {:.2} | {:.2} | {:+.1}% | {:.2} | {:+.1}% |",
            group(shapes.len() as u64),
            group(both.counts[0].rays),
            group(nodes as u64),
            per_ray[0],
            per_ray[1],
            vs(1),
            per_ray[2],
            vs(2)
        );
    }
}
