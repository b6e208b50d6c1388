//! Writes a generated triangle mesh to stdout as a binary (little-endian) PLY: a bumpy sphere,
//! the model `benches/mesh.sh` renders. `COLUMNS` vertices around each of `RINGS` rings of
//! latitude, a vertex at each pole: `2 * COLUMNS * RINGS` triangles (quads between rings, split
//! along one diagonal, and a fan at each pole). Without arguments, 800 columns and 200 rings:
//! 320,000 triangles and 160,002 vertices.
//!
//! The radius in direction `d` (a unit vector) is `1 + 0.08 s(3, d) + 0.03 s(11, d) +
//! 0.01 s(37, d)`, where `s(k, d) = sin(k d.x + 1) sin(k d.y + 2) sin(k d.z + 3)`: lumps of three
//! sizes, so the hierarchy sees the surface at several scales. Coordinates are written as `f32`
//! (the nearest to the `f64` value); the output depends only on the arguments.
//!
//! ```sh
//! cargo run --release -p testbenches --example gen_mesh > bumpy.ply
//! cargo run --release -p testbenches --example gen_mesh -- 80 20 > small.ply
//! ```
#![forbid(unsafe_code)]

use std::f64::consts::PI;
use std::io::Write;

/// Columns and rings of the default model (320,000 triangles).
const DEFAULT: (u32, u32) = (800, 200);

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (columns, rings) = match args.as_slice() {
        [] => DEFAULT,
        [c, r] => match (c.parse::<u32>(), r.parse::<u32>()) {
            (Ok(c), Ok(r)) if c >= 3 && r >= 1 && u64::from(c) * u64::from(r) < 1 << 30 => (c, r),
            _ => usage(&format!("bad COLUMNS RINGS `{c} {r}`")),
        },
        _ => usage("expected no argument or COLUMNS RINGS"),
    };
    let bytes = bumpy_sphere_ply(columns, rings);
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(&bytes).and_then(|()| out.flush()) {
        eprintln!("gen_mesh: writing the model: {e}");
        std::process::exit(1);
    }
}

fn usage(problem: &str) -> ! {
    eprintln!(
        "gen_mesh: {problem}\nusage: gen_mesh [COLUMNS RINGS]  (COLUMNS >= 3, RINGS >= 1; \
         default {} {}: {} triangles)",
        DEFAULT.0,
        DEFAULT.1,
        2 * DEFAULT.0 * DEFAULT.1
    );
    std::process::exit(2);
}

/// `sin(k x + 1) sin(k y + 2) sin(k z + 3)`.
fn lump(k: f64, d: [f64; 3]) -> f64 {
    (k * d[0] + 1.0).sin() * (k * d[1] + 2.0).sin() * (k * d[2] + 3.0).sin()
}

/// The surface point in unit direction `d`.
fn point(d: [f64; 3]) -> [f32; 3] {
    let r = 1.0 + 0.08 * lump(3.0, d) + 0.03 * lump(11.0, d) + 0.01 * lump(37.0, d);
    [(r * d[0]) as f32, (r * d[1]) as f32, (r * d[2]) as f32]
}

/// The PLY file of the model.
fn bumpy_sphere_ply(columns: u32, rings: u32) -> Vec<u8> {
    let mut vertices = vec![point([0.0, 1.0, 0.0])];
    for ring in 1..=rings {
        let theta = PI * f64::from(ring) / f64::from(rings + 1);
        for col in 0..columns {
            let phi = 2.0 * PI * f64::from(col) / f64::from(columns);
            let d = [
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ];
            vertices.push(point(d));
        }
    }
    let south = vertices.len() as u32;
    vertices.push(point([0.0, -1.0, 0.0]));
    let at = |ring: u32, col: u32| 1 + (ring - 1) * columns + col % columns;
    let mut faces: Vec<[u32; 3]> = Vec::new();
    for col in 0..columns {
        faces.push([0, at(1, col + 1), at(1, col)]);
    }
    for ring in 1..rings {
        for col in 0..columns {
            let (a, b) = (at(ring, col), at(ring, col + 1));
            let (c, d) = (at(ring + 1, col + 1), at(ring + 1, col));
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    for col in 0..columns {
        faces.push([south, at(rings, col), at(rings, col + 1)]);
    }
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment gen_mesh {columns} {rings}: a bumpy \
         sphere\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        vertices.len(),
        faces.len()
    );
    let mut out = Vec::with_capacity(header.len() + vertices.len() * 12 + faces.len() * 13);
    out.extend_from_slice(header.as_bytes());
    for v in &vertices {
        for x in v {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    for f in &faces {
        out.push(3);
        for i in f {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    out
}
