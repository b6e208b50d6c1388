//! `testbenches`: the host side (scene parser, camera, shading, render loop), the testbench API
//! and the `rtaccel` CLI.
//!
//! - [`scene`]: the POV-Ray 3.7 subset (`scenes/README.md`), parsed into a validated [`scene::Scene`].
//! - [`mesh_file`]: OBJ and PLY models read into one mesh (vertices once, triangles as
//!   indices), framed as a scene, written as a POV-Ray `mesh2` include.
//! - [`render`]: POV-Ray's camera and shading; every ray goes through a [`render::Intersector`].
//! - [`testbench`]: the testbench API (drive rays and scenes into the accelerator, check
//!   answers, times and cycles, capture and snapshot the trace); [`waves`]: VCD, GTKWave save
//!   file and Perfetto export of a run for a range of rays.
//! - [`job`]: one render job through the accelerator model and the f64 path, with the
//!   `--stats` figures (what `rtaccel render` and `rtaccel report` run).
//! - [`report`]: the design-space sweep and its files (tables, CSV, plots); it parses no
//!   arguments and prints nothing.
//! - [`cli`]: `rtaccel` itself, one file per command, over all of the above.
//! - [`output`]: atomic output files; [`numbers`]: number formatting of the text outputs;
//!   [`scenes`]: generated scenes.
//!
//! ```
//! use testbenches::render::{compare, render, DatapathIntersector, RenderOptions, SoftwareIntersector};
//! use testbenches::scene::parse_str;
//! use modules::datapath::Datapath;
//!
//! let scene = parse_str("s.pov", "camera { location <0,1,-4> look_at 0 }
//!     light_source { <3,5,-4> color rgb 1 }
//!     sphere { 0, 1 pigment { color rgb <1,0.5,0> } } plane { y, -1 pigment { color rgb 0.7 } }").unwrap();
//! let opts = RenderOptions { width: 40, height: 30 };
//! let f64_path = render(&scene, &mut SoftwareIntersector::new(), &opts, &mut |_, _| {}).unwrap();
//! let q = Datapath::new("q16.16".parse().unwrap(), modules::Algorithm::Robust);
//! let fixed = render(&scene, &mut DatapathIntersector::new(q), &opts, &mut |_, _| {}).unwrap();
//! let (cmp, _error_map) = compare(&fixed, &f64_path).unwrap();
//! assert_eq!(fixed.counts.primary_rays, f64_path.counts.primary_rays);
//! assert!(cmp.psnr_db.filter(|db| *db <= 30.0).is_none(), "{cmp:?}");
//! ```
#![forbid(unsafe_code)]

pub mod cli;
pub mod geometry;
pub mod job;
pub mod mesh_file;
pub mod numbers;
pub mod output;
pub mod pattern;
pub mod render;
pub mod report;
pub mod scene;
pub mod scenes;
pub mod testbench;
pub mod tune;
pub mod verify;
pub mod waves;
